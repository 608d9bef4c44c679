"""The kernel actor-critic loop, written once for every kernel controller.

:class:`BaseKernelActorCritic` is a Stable-Baselines3 ``BaseAlgorithm`` with a non-parametric
policy. It knows nothing of the policy's form: one iteration collects a batch (whole episodes, or
a fixed number of env steps that cross episode boundaries), computes returns-to-go or GAE(λ)
advantages, fits the critic on the Gram matrix the representation gives, asks the representation
for the policy-gradient direction, and picks a step: on the paper's grid, by importance sampling
on the batch, by fresh rollouts, fixed, or (for Gaussian policies) natural steps in a KL trust
region. The representation then applies the step and updates its exploration. The
representation hooks are the abstract methods below;
:class:`~sb3_rkhs.common.gaussian.GaussianKernelActorCritic` implements the ones every Gaussian
policy N(c + h(s), diag σ²) shares.

Like SB3's ``OnPolicyAlgorithm``, :meth:`BaseKernelActorCritic.learn` alternates
:meth:`~BaseKernelActorCritic.collect_rollouts` (env steps) and :meth:`~BaseKernelActorCritic.train`
(a pure update); the one other phase that steps the env, the rollout line search, is a step of
the loop between the two.
"""

import inspect
import io
import pathlib
import pickle
import sys
import time
import warnings
import zipfile
import zlib
from abc import abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any, ClassVar, TypeVar, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm, maybe_make_env
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import FloatSchedule, safe_mean
from threadpoolctl import threadpool_limits

from sb3_rkhs.common.constants import SEED_BOUND
from sb3_rkhs.common.critic import (
    BASELINES,
    CRITIC_METHODS,
    CompatibleFactors,
    CriticFit,
    KernelValueFunction,
    fit_critic,
    fit_value_function,
)
from sb3_rkhs.common.line_search import importance_sampled_returns, select_importance_step, step_size_grid
from sb3_rkhs.common.policies import BaseKernelPolicy, PolicyStateError, check_box_spaces
from sb3_rkhs.common.rollout import EpisodeBatch, discounted_returns, gae_advantages
from sb3_rkhs.common.schedules import SIGMA_MODES, as_schedule
from sb3_rkhs.common.validation import check_choice, check_int, check_memory, check_positive, check_real
from sb3_rkhs.kernels import row_chunks

SelfBaseKernelActorCritic = TypeVar("SelfBaseKernelActorCritic", bound="BaseKernelActorCritic")

STEP_SIZE_MODES = ("trust_region", "importance", "line_search")
ADVANTAGES = ("gae", "returns")

#: ``n_steps="auto"``: about min(AUTO_BATCH_MAX, max(AUTO_BATCH_MIN, budget // AUTO_UPDATES)) env steps per
#: batch, evened out so that the batches fill the budget
AUTO_BATCH_MAX = 1024
AUTO_BATCH_MIN = 256
AUTO_UPDATES = 40

#: square float64 matrices the critic fit holds at once: κ_S, the compatible Gram, their sum and its factor
CRITIC_GRAMS = 4
GRADIENTS = ("vanilla", "natural")

#: arguments of other SB3 algorithms that have no place here, with what plays their part; a
#: constructor given one of them raises a TypeError that says so
FOREIGN_ARGUMENTS: dict[str, str] = {
    "learning_rate": "the step size is step_size ('trust_region' with step_kl, a float, a schedule, 'importance', ...)",
    "batch_size": "a batch is n_steps env steps per env (or n_episodes whole episodes); each update uses all of it",
    "ent_coef": "exploration is σ: sigma_init in policy_kwargs, and the sigma_* options",
    "use_sde": "exploration is σ: sigma_init in policy_kwargs, and the sigma_* options",
    "action_noise": "exploration is σ: sigma_init in policy_kwargs, and the sigma_* options",
    "vf_coef": "the value function is fitted on its own (value_centres, value_ridge)",
    "max_grad_norm": "each natural step's size is set by its KL (step_kl), not by a gradient norm",
    "net_arch": "the policy is a kernel expansion: its options (kernel, bandwidth, ...) go in policy_kwargs",
    "buffer_size": "the algorithm is on-policy: there is no replay buffer",
    "learning_starts": "the algorithm is on-policy: there is no replay buffer",
    "train_freq": "the algorithm is on-policy: one update per batch",
    "gradient_steps": "the algorithm is on-policy: up to n_epochs natural steps per batch",
}


@dataclass
class GradientEstimate:
    """What one batch says about the policy gradient: the critic's fit and the step direction.

    :param fit: the baseline and compatible critic fitted on the batch
    :param direction: the policy-gradient direction in the representation's space
    :param scale: change of the policy per unit step along ``direction``, in the representation's
        step unit (the grid's and a fixed step's unit); steps are ``η / scale``
    """

    fit: CriticFit
    direction: Any
    scale: float

    @property
    def usable(self) -> bool:
        """Whether the direction moves the policy at all (a zero or non-finite scale is no step)."""
        return bool(self.scale > 0 and np.isfinite(self.scale))


class BaseKernelActorCritic(BaseAlgorithm):
    """Compatible actor-critic with a non-parametric policy (paper Algorithm 1).

    Step sizes are in the representation's unit: the gradient direction is normalised so that
    one unit step changes the policy by one unit over the batch's states (for the Gaussian
    policies, the largest change of the mean is one action half-range), and η is the step in
    those units. This makes one grid serve every task.

    :param policy: the policy class or its registered name
    :param env: the environment (a Gymnasium env, a VecEnv or a registered id)
    :param gamma: discount factor γ in (0, 1]
    :param n_steps: env steps per env per iteration, as PPO collects them: episodes cross batch
        boundaries, and a cut episode is bootstrapped with V; ``"auto"``: batches of
        about min(1024, max(256, budget // 40)) steps over all envs for a learn() call of ``budget``
        steps, evened out to fill the budget, unless ``n_episodes`` is given (None: batches of whole episodes)
    :param n_episodes: whole episodes collected per iteration, rounded up to a multiple of the number
        of envs (the paper's batches; None when ``n_steps`` is given)
    :param advantage: ``"gae"`` (GAE(λ) from a kernel value function fitted on its own, see
        ``value_centres``) or ``"returns"`` (the paper's: discounted returns-to-go, regressed jointly
        by the kernel baseline and the compatible critic)
    :param gae_lambda: λ of GAE
    :param normalize_advantage: scale the advantages to zero mean and unit variance over the batch
        before the trust-region steps
    :param value_centres: the GAE value function is kernel ridge regression on this many of the
        batch's states (subset of regressors) plus a linear part
    :param value_ridge: its ridge, relative to the standardised targets
    :param step_size: ``"trust_region"`` (up to ``n_epochs`` natural steps on the batch, each of KL
        ``step_kl``, on the clipped importance-weighted objective, stopped once the KL from the
        batch's policy exceeds ``target_kl``), ``"importance"`` (per-decision self-normalised
        importance sampling of the line-search grid on the current batch, no extra env steps),
        ``"line_search"`` (each candidate is scored on fresh episodes; those env steps count in
        ``num_timesteps``), or a fixed step: a float, an SB3 schedule or a ``"lin_X"`` string
    :param n_epochs: the most natural steps per batch with ``step_size="trust_region"``
    :param step_kl: the KL of each natural step (the mean over the batch's states of the KL between
        the policies before and after it)
    :param target_kl: the trust region: the steps stop before the KL from the batch's policy exceeds it
    :param clip_range: the steps' objective ignores the samples whose importance weight left
        [1 − clip_range, 1 + clip_range] in the direction of their advantage (PPO's clipping); a
        float, or a schedule of the remaining progress as PPO takes it
    :param grad_ridge: ridge of the natural-gradient regression, relative to its features' scale
    :param n_step_candidates: size of the line-search grid η_k = 0.01 (1.1^k − 1) + 1e-7
    :param line_search_episodes: episodes per candidate with ``step_size="line_search"``
    :param line_search_deterministic: score rollout candidates with their mean action (True) or by sampling
    :param min_ess_fraction: the importance line search considers candidates only until the
        effective sample size of the episode weights falls below this fraction of the episodes
    :param sigma_mode: how the exploration scale (σ, or RKHS1's temperature) changes:
        ``"natural"`` (a natural-gradient step on log σ of the same objective as the mean's, inside
        each trust-region step; after the update with the other step rules), ``"decay"``
        (σ ← max(σ_min, σ·decay) after each update), ``"schedule"`` (σ follows ``sigma_schedule``)
        or ``"gradient"`` (a likelihood-ratio step on log σ after each update)
    :param sigma_schedule: with ``sigma_mode="schedule"``, σ as a fraction of each action
        half-range after each update: a float, an SB3 schedule of the remaining progress, or
        ``"lin_X"``; the first batch is collected with the policy's initial σ (``sigma_init`` in
        ``policy_kwargs``), so give it the schedule's starting value
    :param sigma_decay: multiplicative σ decay per iteration, in (0, 1]
    :param sigma_min: floor of σ as a fraction of the half-range
    :param sigma_lr: step on log σ in ``"gradient"`` mode
    :param baseline: ``"kernel"`` (V fitted jointly with the critic on K_V + K_h), ``"constant"`` or ``"none"``
    :param critic: ``"ridge"`` or ``"kmp"`` (kernel matching pursuit) fit of the compatible critic
    :param critic_ridge: ridge of the critic fit, in units of the return variance
    :param critic_max_centres: budget of points of the KMP critic
    :param critic_max_points: the critic is fitted on at most this many of the batch's steps (drawn
        without replacement when the batch has more), so that its Gram matrices stay bounded
        (M² float64 each); the advantages of all steps come from that fit
    :param gradient: ``"vanilla"`` (paper eq. 12, coefficients Â(z_t)∇ log π(a_t|s_t)) or
        ``"natural"`` (the compatible critic's weights, the natural gradient; Kakade 2001)
    :param bootstrap_truncated: bootstrap returns with V where an episode is truncated, not terminated
    :param n_threads: BLAS threads used during ``learn`` (None: the library default). The default, 1,
        is deliberate: the linear algebra here is small to medium sized, and several BLAS threads
        competing with other processes on few cores (parallel runs, a sweep with one process per
        core) are many times slower than one (measured on a 2-core machine: a 200×200 Cholesky
        took 0.7 s with two threads under load and 2 ms with one)
    :param policy_kwargs: keyword arguments of the policy: what the policy *is* (its kernel,
        bandwidth, centres, initial σ, ...); how it learns is this constructor's
    :param stats_window_size: window of episodes for ``rollout/ep_rew_mean``
    :param tensorboard_log: TensorBoard log folder
    :param seed: random seed
    :param verbose: 0 none, 1 training information, 2 debug
    :param device: torch device (the numerics are numpy; torch is used only by the save format)
    :param _init_setup_model: whether to build the policy at construction
    """

    policy_aliases: ClassVar[dict[str, type]] = {}
    policy: BaseKernelPolicy  # type: ignore[assignment]  # SB3 types it as a torch BasePolicy; this one is numpy

    def __new__(cls, *args: Any, **kwargs: Any) -> "BaseKernelActorCritic":
        """Refuse unknown keyword arguments with a hint: another SB3 algorithm's argument says what
        plays its part here, and a policy option says it belongs in ``policy_kwargs``."""
        accepted = set(inspect.signature(cls).parameters)  # the subclass's __init__: it comes before __new__ in the MRO
        unknown = [name for name in kwargs if name not in accepted]
        if unknown:
            hints = []
            policy_options = {
                name for policy in cls.policy_aliases.values() for name in inspect.signature(policy).parameters
            }
            for name in unknown:
                if name in FOREIGN_ARGUMENTS:
                    hints.append(f"{name}: {FOREIGN_ARGUMENTS[name]}")
                elif name in policy_options - {"self", "observation_space", "action_space", "seed"}:
                    hints.append(f"{name} is a policy option: pass policy_kwargs=dict({name}=...)")
                else:
                    hints.append(f"{name} is not an argument of {cls.__name__}")
            raise TypeError(
                f"{cls.__name__} got unexpected keyword argument(s) {unknown} ({'; '.join(hints)}); "
                f"see help({cls.__name__}) for its arguments"
            )
        return super().__new__(cls)

    def __init__(
        self,
        policy: str | type[BaseKernelPolicy],
        env: GymEnv | str | None,
        gamma: float = 0.99,
        n_steps: int | str | None = None,
        n_episodes: int | None = 10,
        advantage: str = "returns",
        gae_lambda: float = 0.95,
        normalize_advantage: bool = True,
        value_centres: int = 300,
        value_ridge: float = 1e-3,
        step_size: str | float | Schedule = "importance",
        n_epochs: int = 10,
        step_kl: float = 0.01,
        target_kl: float = 0.05,
        clip_range: float | Schedule = 0.2,
        grad_ridge: float = 1e-3,
        n_step_candidates: int = 50,
        line_search_episodes: int = 1,
        line_search_deterministic: bool = True,
        min_ess_fraction: float = 0.3,
        sigma_mode: str = "decay",
        sigma_schedule: float | str | Schedule | None = None,
        sigma_decay: float = 0.93,
        sigma_min: float = 0.02,
        sigma_lr: float = 0.1,
        baseline: str = "kernel",
        critic: str = "ridge",
        critic_ridge: float = 0.1,
        critic_max_centres: int = 200,
        critic_max_points: int = 4000,
        gradient: str = "vanilla",
        bootstrap_truncated: bool = True,
        n_threads: int | None = 1,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        seed: int | None = None,
        verbose: int = 0,
        device: th.device | str = "cpu",
        _init_setup_model: bool = True,
    ) -> None:
        if env is not None:
            env = maybe_make_env(env, verbose)
            check_box_spaces(env.observation_space, env.action_space)
        if not (isinstance(device, str) and device in ("cpu", "auto")) and th.device(device).type != "cpu":
            warnings.warn(
                f"{type(self).__name__} computes with numpy on the CPU; device={device!r} is ignored",
                UserWarning,
                stacklevel=2,
            )
        super().__init__(
            policy,  # type: ignore[arg-type]  # a numpy policy, not SB3's torch BasePolicy
            env,
            learning_rate=0.0,  # unused: the step size is `step_size`
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device="cpu",
            support_multi_env=True,
            seed=seed,
            supported_action_spaces=(spaces.Box,),
        )
        self.gamma = gamma
        self.n_steps = n_steps
        self.n_episodes = n_episodes
        self.advantage = advantage
        self.gae_lambda = gae_lambda
        self.normalize_advantage = normalize_advantage
        self.value_centres = value_centres
        self.value_ridge = value_ridge
        self.step_size = step_size
        self.n_epochs = n_epochs
        self.step_kl = step_kl
        self.target_kl = target_kl
        self.clip_range = clip_range
        self.grad_ridge = grad_ridge
        self.n_step_candidates = n_step_candidates
        self.line_search_episodes = line_search_episodes
        self.line_search_deterministic = line_search_deterministic
        self.min_ess_fraction = min_ess_fraction
        self.sigma_mode = sigma_mode
        self.sigma_schedule = sigma_schedule
        self.sigma_decay = sigma_decay
        self.sigma_min = sigma_min
        self.sigma_lr = sigma_lr
        self.baseline = baseline
        self.critic = critic
        self.critic_ridge = critic_ridge
        self.critic_max_centres = critic_max_centres
        self.critic_max_points = critic_max_points
        self.gradient = gradient
        self.bootstrap_truncated = bootstrap_truncated
        self.n_threads = n_threads

        self._rng: np.random.Generator | None = None
        self._value_centres: np.ndarray | None = None
        self._value_weights: np.ndarray | None = None
        self._value_mean = 0.0
        self._value_function: KernelValueFunction | None = None
        self._n_iterations = 0
        self._line_search_timesteps = 0
        self._steps_per_env = 0
        if _init_setup_model:
            self._setup_model()

    # ================================================================= setup and persistence
    def _validate_hyperparameters(self) -> None:
        """Validate the loop's hyperparameters (a ValueError naming the problem).

        Called once by ``_setup_model``, so that values given to the constructor and values changed
        on ``load`` (``load(path, step_size=0.1)``, rl-zoo's ``-i`` with ``-params``) are both
        checked. Subclasses extend it with their own hyperparameters.
        """
        check_choice("sigma_mode", self.sigma_mode, SIGMA_MODES)
        check_choice("baseline", self.baseline, BASELINES)
        check_choice("critic", self.critic, CRITIC_METHODS)
        check_choice("gradient", self.gradient, GRADIENTS)
        check_real("gamma", self.gamma, 0.0, 1.0, low_open=True)
        if self.n_steps == "auto" and self.n_episodes is not None:  # "auto", the default, gives way to n_episodes
            self.n_steps = None
        if (self.n_steps is None) == (self.n_episodes is None):
            raise ValueError(
                f"give either n_steps (env steps per env per batch) or n_episodes (whole episodes per batch), "
                f"got n_steps={self.n_steps!r} and n_episodes={self.n_episodes!r}"
            )
        if self.n_steps is None:
            check_int("n_episodes", self.n_episodes, 1)
        elif self.n_steps != "auto":
            check_int("n_steps", self.n_steps, 1)
        check_choice("advantage", self.advantage, ADVANTAGES)
        check_real("gae_lambda", self.gae_lambda, 0.0, 1.0)
        check_int("value_centres", self.value_centres, 1)
        check_positive("value_ridge", self.value_ridge)
        check_int("n_epochs", self.n_epochs, 1)
        check_positive("step_kl", self.step_kl)
        check_positive("target_kl", self.target_kl)
        check_positive("grad_ridge", self.grad_ridge)
        if self.step_size == "trust_region" and self.gradient != "natural":
            raise ValueError("step_size='trust_region' takes natural steps: it needs gradient='natural'")
        check_int("n_step_candidates", self.n_step_candidates, 1)
        check_int("line_search_episodes", self.line_search_episodes, 1)
        check_int("critic_max_centres", self.critic_max_centres, 1)
        check_int("critic_max_points", self.critic_max_points, 1)
        check_memory("critic_max_points", self.critic_max_points, CRITIC_GRAMS, self.critic_max_points)
        check_real("min_ess_fraction", self.min_ess_fraction, 0.0, 1.0)
        check_real("sigma_decay", self.sigma_decay, 0.0, 1.0, low_open=True)
        check_positive("sigma_min", self.sigma_min, "a positive fraction of the action half-range")
        check_real("sigma_lr", self.sigma_lr, 0.0, expected="non-negative and finite")
        check_positive("critic_ridge", self.critic_ridge)
        if self.n_threads is not None:
            check_int("n_threads", self.n_threads, 1)
        for name in ("line_search_deterministic", "bootstrap_truncated", "normalize_advantage"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if (self.sigma_schedule is None) == (self.sigma_mode == "schedule"):
            raise ValueError(
                "sigma_schedule is the σ schedule of sigma_mode='schedule' and is used only there: "
                f"got sigma_mode={self.sigma_mode!r} with sigma_schedule={self.sigma_schedule!r}"
            )
        if not (isinstance(self.step_size, str) and self.step_size in STEP_SIZE_MODES):
            try:
                as_schedule(self.step_size, "step_size")
            except ValueError as exc:
                raise ValueError(
                    f"step_size must be one of {STEP_SIZE_MODES}, a float, a schedule or 'lin_X'; got "
                    f"{self.step_size!r}"
                ) from exc

    def _build_schedules(self) -> None:
        """The step-size and σ schedules (None where the mode needs none); checks their values at the start."""
        self.step_size_schedule: FloatSchedule | None = None
        if not (isinstance(self.step_size, str) and self.step_size in STEP_SIZE_MODES):
            self.step_size_schedule = as_schedule(self.step_size, "step_size")
            if not self.step_size_schedule(1.0) >= 0:
                raise ValueError(f"step_size must be non-negative, got {self.step_size!r}")
        self.clip_range_schedule = as_schedule(self.clip_range, "clip_range")
        if not self.clip_range_schedule(1.0) >= 0:  # 0 is accepted: rl_zoo3's enjoy loads models with clip_range 0
            raise ValueError(f"clip_range must be non-negative, got {self.clip_range!r}")
        self.sigma_schedule_fn: FloatSchedule | None = None
        if self.sigma_schedule is not None:
            self.sigma_schedule_fn = as_schedule(self.sigma_schedule, "sigma_schedule")
            if not self.sigma_schedule_fn(1.0) > 0:
                raise ValueError(f"sigma_schedule must start positive, got {self.sigma_schedule_fn(1.0)}")

    def _setup_model(self) -> None:
        """Validate the hyperparameters, build the schedules, seed the generator and build the policy."""
        allowed = tuple(self.policy_aliases.values()) or (BaseKernelPolicy,)
        if not (isinstance(self.policy_class, type) and issubclass(self.policy_class, allowed)):
            raise ValueError(
                f"{type(self).__name__} needs a policy of type {[c.__name__ for c in allowed]}, got "
                f"{self.policy_class!r}; "
                "was this model saved by another algorithm?"
            )
        self._validate_hyperparameters()
        self._build_schedules()
        self._warn_about_the_env()
        if self._rng is None:  # a fresh model (load restores the saved generator instead)
            self.set_random_seed(self.seed)
        policy_class = cast(type[BaseKernelPolicy], self.policy_class)
        action_space = self.action_space
        assert isinstance(action_space, spaces.Box)
        self.policy = policy_class(
            self._policy_observation_space(), action_space, seed=self.seed, **self._policy_constructor_kwargs()
        )

    def _normalizes_observations(self) -> bool:
        """Whether the training env is a ``VecNormalize`` that normalises the observations."""
        vec_normalize = self.get_vec_normalize_env() if self.env is not None else None
        return vec_normalize is not None and bool(vec_normalize.norm_obs)

    def _policy_observation_space(self) -> spaces.Box:
        """The observation space the policy is built on.

        A ``VecNormalize`` env keeps the raw observation bounds in its space, but the policy sees
        normalised observations, so bounds-based options (``bandwidth="range"``, grid or Latin
        hypercube centres) would be computed on the wrong scale. The policy then gets the same
        space with unbounded dimensions, so that those options resolve from the first
        (normalised) batch: the median heuristic for the bandwidth, centres drawn from the batch.
        """
        space = self.observation_space
        assert isinstance(space, spaces.Box)
        if not self._normalizes_observations():
            return space
        return spaces.Box(-np.inf, np.inf, shape=space.shape, dtype=space.dtype)

    def _warn_about_the_env(self) -> None:
        """Say what the env changes: episodes rounded up to a multiple of the envs, normalised observations."""
        if self.env is None:
            return
        n_envs = self.env.num_envs
        if self.n_episodes is not None and (
            n_episodes_rounded := (-(-self.n_episodes // n_envs) * n_envs) - self.n_episodes
        ):
            warnings.warn(
                f"n_episodes={self.n_episodes} with {n_envs} envs: each env completes the same number of episodes, so "
                f"an iteration collects {self.n_episodes + n_episodes_rounded} ({n_episodes_rounded} more)",
                UserWarning,
                stacklevel=4,
            )
        if self._normalizes_observations():
            warnings.warn(
                "the env normalises observations (VecNormalize) but its observation space keeps the raw bounds: the "
                "policy is built on an unbounded space, so bandwidth='range' and grid or LHS centres resolve from the "
                "first (normalised) batch instead (the median heuristic, centres drawn from the batch)",
                UserWarning,
                stacklevel=4,
            )

    def _policy_constructor_kwargs(self) -> dict[str, Any]:
        """The policy's constructor arguments: ``policy_kwargs`` (subclasses may add defaults that
        depend on how they learn, without changing the saved ``policy_kwargs``)."""
        return dict(self.policy_kwargs)

    def set_random_seed(self, seed: int | None = None) -> None:
        """Seed SB3's generators, the env, and this algorithm's own numpy generator.

        :param seed: the seed (None draws fresh entropy for the numpy generator)
        """
        super().set_random_seed(seed)
        self._rng = np.random.default_rng(seed)

    @classmethod
    def load(
        cls: type[SelfBaseKernelActorCritic],
        path: str | pathlib.Path | io.BufferedIOBase,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        **kwargs: Any,
    ) -> SelfBaseKernelActorCritic:
        """Load a model saved by this algorithm (see ``BaseAlgorithm.load``).

        A file that is truncated, corrupt or saved by another algorithm raises a ValueError that
        says so. The policy's tensors are read with ``weights_only=True``; SB3's ``data`` section is
        cloudpickled, so only load files from trusted sources.

        :param path: path or file-like of the saved zip
        :param env: env to attach (None: predict only)
        :param device: unused by the numerics (kept for API parity)
        :param custom_objects: objects replacing saved ones on load, as in SB3
        :param print_system_info: print the saved and current system info
        :param force_reset: reset the env before the next learn()
        :param kwargs: attributes to override on the loaded model
        """
        try:
            return super().load(
                path,
                env=env,
                device=device,
                custom_objects=custom_objects,
                print_system_info=print_system_info,
                force_reset=force_reset,
                **kwargs,
            )
        except PolicyStateError as exc:
            raise ValueError(f"the policy arrays saved in {path!r} do not fit {cls.__name__}'s policy: {exc}") from exc
        except (
            zipfile.BadZipFile,
            EOFError,
            zlib.error,
            pickle.UnpicklingError,
            RuntimeError,
            KeyError,
            AssertionError,
            TypeError,
        ) as exc:
            raise ValueError(
                f"could not load a {cls.__name__} model from {path!r}: the file is truncated, corrupt or was not "
                f"saved by {cls.__name__} ({type(exc).__name__}: {exc})"
            ) from exc

    def set_parameters(
        self,
        load_path_or_dict: str | dict[str, Any],
        exact_match: bool = True,
        device: th.device | str = "auto",
    ) -> None:
        """Load the policy's arrays from a saved zip or a ``{"policy": state_dict}`` mapping.

        Unlike SB3's default, a mismatch is reported as such, not as ``KeyError: 'policy.optimizer'``.

        :param load_path_or_dict: a path or file-like of a saved model, or a parameter mapping
        :param exact_match: require exactly the policy's keys
        :param device: unused (the arrays live on the CPU as numpy)
        """
        if isinstance(load_path_or_dict, dict):
            params = load_path_or_dict
        else:
            _, params, _ = load_from_zip_file(load_path_or_dict, device="cpu", load_data=False)
        if params is None or set(params) != {"policy"}:
            found = sorted(params) if params else []
            raise PolicyStateError(
                f"{type(self).__name__} expects saved parameters ['policy'], the file holds {found}; "
                "was it saved by another algorithm?"
            )
        self.policy.load_state_dict(params["policy"], strict=exact_match)

    # ================================================================= policy representation hooks
    def _prepare_policy(self, batch: EpisodeBatch) -> None:
        """Resolve anything the representation takes from the first batch (a bandwidth, centres)."""
        self.policy.initialize(batch.observations, self._rng)

    def _state_gram(self, observations: np.ndarray, other: np.ndarray | None = None) -> np.ndarray:
        """The scalar state kernel κ(X, Y) of the baseline V (the policy's state kernel)."""
        return self.policy.state_gram(observations, other)

    @abstractmethod
    def _compatible_factors(self, batch: EpisodeBatch) -> CompatibleFactors:
        """What the critic's compatible Gram matrix on this batch is built from (see
        :class:`~sb3_rkhs.common.critic.CompatibleFactors`), computed once per batch.

        :param batch: the iteration's episodes
        """

    @abstractmethod
    def _gradient_direction(self, batch: EpisodeBatch, weights: np.ndarray) -> Any:
        """The policy-gradient direction in the representation's space.

        :param batch: the iteration's episodes
        :param weights: (N,) per-step weights: Â(z_t)/N for the vanilla gradient (paper eq. 12,
            Σ_t weights_t ∇ log π(a_t|s_t)), or the critic's dual weights β_t for the natural gradient
            (Σ_t weights_t φ(z_t), with φ the compatible features of the critic)
        """

    @abstractmethod
    def _step_scale(self, direction: Any, batch: EpisodeBatch) -> float:
        """Change of the policy over the batch's states per unit step along ``direction``, in step units."""

    @abstractmethod
    def _stepped_policy(self, direction: Any, step: float) -> BaseKernelPolicy:
        """A policy moved by ``step`` along ``direction`` (not sparsified), for the line searches."""

    @abstractmethod
    def _apply_step(self, direction: Any, step: float, batch: EpisodeBatch) -> None:
        """Move ``self.policy`` by ``step`` along ``direction`` (and re-sparsify it, where it is sparse)."""

    @abstractmethod
    def _update_exploration(self, batch: EpisodeBatch, fit: CriticFit) -> None:
        """Step 8: update the exploration scale after a step (``sigma_mode``) and log it."""

    @abstractmethod
    def _log_update(self, direction: Any) -> None:
        """Record the representation's ``train/*`` values (norms of the direction and of the policy, ...)."""

    def _trust_region_update(self, batch: EpisodeBatch, advantages: np.ndarray) -> Any:
        """Up to ``n_epochs`` natural steps on the batch inside the KL trust region (``step_size="trust_region"``).

        Representations that support it implement it (the Gaussian layer); the others refuse the
        setting when their hyperparameters are validated.

        :param batch: the iteration's batch
        :param advantages: (N,) the advantages of its steps
        :return: the total step taken, as a direction (for the logs)
        """
        raise NotImplementedError(f"{type(self).__name__} has no trust-region update")

    def _candidate_log_ratios(self, batch: EpisodeBatch, direction: Any, steps: np.ndarray) -> np.ndarray:
        """(K, N) log π_k(a_t|s_t) − log π(a_t|s_t) for the policies moved by each step.

        This default evaluates every stepped policy on the batch; representations whose
        log-probability is cheap to update along a direction override it.
        """
        return self._log_ratios_by_evaluation(batch, direction, steps)

    def _log_ratios_by_evaluation(self, batch: EpisodeBatch, direction: Any, steps: np.ndarray) -> np.ndarray:
        """(K, N) log-ratios computed by evaluating each stepped policy's ``log_prob`` on the batch."""
        obs, actions = batch.observations, batch.actions
        current = self.policy.log_prob(obs, actions)
        return (
            np.stack([self._stepped_policy(direction, float(step)).log_prob(obs, actions) for step in steps]) - current
        )

    # ================================================================= rollouts
    def _step_env(
        self, callback: BaseCallback, actions: np.ndarray, learning: bool = True
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict]] | None:
        """One step of every sub-env with the (unclipped) actions, shared by both batch modes.

        Counts the steps in ``num_timesteps`` (and in the line-search count when ``learning`` is
        False), calls the callback with SB3's locals (``actions``, ``clipped_actions``, ``new_obs``,
        ``rewards``, ``dones``, ``infos``), refuses a non-finite observation or reward, feeds the
        ``rollout/*`` statistics, and records the new observation as ``_last_obs``.

        :param callback: the learn() callback
        :param actions: (n_envs, m) unclipped actions
        :param learning: whether the step feeds ``rollout/*`` statistics (False for line search)
        :return: (new_obs as float64, rewards as float64, dones, infos), or None if the callback
            asked to stop
        """
        assert self.env is not None
        n_envs = self.env.num_envs
        action_space = self.action_space
        assert isinstance(action_space, spaces.Box)
        clipped_actions = np.clip(actions, action_space.low, action_space.high)
        new_obs, rewards, dones, infos = self.env.step(clipped_actions)
        self.num_timesteps += n_envs
        if not learning:
            self._line_search_timesteps += n_envs
        callback.update_locals(locals())
        if not callback.on_step():
            return None
        if not (np.all(np.isfinite(np.asarray(new_obs))) and np.all(np.isfinite(rewards))):
            self._last_episode_starts = np.zeros(n_envs, dtype=bool)
            raise ValueError(
                f"the environment returned a non-finite observation or reward at env step {self.num_timesteps} "
                f"(rewards={rewards}); training stopped and the policy was left as it was before this batch"
            )
        if learning:
            self._update_info_buffer(infos, dones)
        new_obs = np.asarray(new_obs, dtype=np.float64)
        self._last_obs = new_obs
        self._last_episode_starts = dones
        return new_obs, np.asarray(rewards, dtype=np.float64), dones, infos

    def _collect_episodes(
        self,
        callback: BaseCallback,
        n_episodes: int,
        act: Callable[[np.ndarray], np.ndarray],
        learning: bool = True,
        seed: int | None = None,
    ) -> EpisodeBatch | None:
        """Run the env until every sub-env has completed its share of whole episodes.

        Every call starts from ``env.reset()`` with the env seeded from this algorithm's generator,
        so the episodes (env noise included) are a function of the saved generator state: resuming
        from a saved model reproduces an uninterrupted run. Each sub-env records its first
        ⌈n_episodes / n_envs⌉ episodes; steps it takes while waiting for the others are real
        interactions (counted) but not recorded. Every step updates ``num_timesteps`` and calls the
        callback, as SB3's ``collect_rollouts`` does.

        :param callback: the learn() callback
        :param n_episodes: episodes to collect
        :param act: maps an (n_envs, d) float64 observation batch to unclipped (n_envs, m) actions
        :param learning: whether these episodes feed ``rollout/*`` statistics (False for line search)
        :param seed: env seed for this call (None draws one from the algorithm's generator); the
            rollout line search gives every candidate the same seed (common random numbers)
        :return: the episodes, or None if the callback asked to stop
        """
        assert self.env is not None and self._rng is not None
        env = self.env
        n_envs = env.num_envs
        quota = -(-n_episodes // n_envs)
        env.seed(int(self._rng.integers(SEED_BOUND)) if seed is None else seed)
        last_obs = np.asarray(env.reset(), dtype=np.float64)
        self._last_obs = last_obs
        self._last_episode_starts = np.ones(n_envs, dtype=bool)
        if not np.all(np.isfinite(last_obs)):
            raise ValueError(
                f"the environment returned a non-finite observation from reset() at env step {self.num_timesteps}; "
                "training stopped and the policy was left as it was before this batch"
            )
        done_count = np.zeros(n_envs, dtype=int)
        t_in_episode = np.zeros(n_envs, dtype=int)
        record_obs, record_act, record_rew, record_mask, record_ep, record_t = [], [], [], [], [], []
        obs_space, action_space = self.observation_space, self.action_space
        assert isinstance(obs_space, spaces.Box) and isinstance(action_space, spaces.Box)
        final_obs = np.zeros((n_envs, quota, obs_space.shape[0]))
        terminated = np.zeros((n_envs, quota), dtype=bool)
        while np.any(done_count < quota):
            obs = last_obs
            actions = act(obs)
            stepped = self._step_env(callback, actions, learning)
            if stepped is None:
                self._last_episode_starts = np.zeros(n_envs, dtype=bool)
                return None
            new_obs, rewards, dones, infos = stepped
            recording = done_count < quota
            record_obs.append(obs)
            record_act.append(actions)
            record_rew.append(rewards)
            record_mask.append(recording)
            record_ep.append(done_count.copy())
            record_t.append(t_in_episode.copy())
            t_in_episode += 1
            for e in np.flatnonzero(dones):
                if recording[e]:
                    final_obs[e, done_count[e]] = infos[e]["terminal_observation"]
                    terminated[e, done_count[e]] = not infos[e].get("TimeLimit.truncated", False)
                done_count[e] += 1
                t_in_episode[e] = 0
            last_obs = new_obs
        # (T, n_envs, ...) -> env-major, time-minor order, so that each episode is contiguous
        mask = np.stack(record_mask, axis=1)
        episode = (np.arange(n_envs)[:, None] * quota + np.stack(record_ep, axis=1))[mask]
        return EpisodeBatch(
            observations=np.stack(record_obs, axis=1)[mask],
            actions=np.stack(record_act, axis=1)[mask],
            rewards=np.stack(record_rew, axis=1)[mask],
            episode_ids=episode,
            timesteps=np.stack(record_t, axis=1)[mask],
            terminated=terminated.reshape(-1),
            final_observations=final_obs.reshape(n_envs * quota, -1),
        )

    def _collect_steps(self, callback: BaseCallback, n_steps: int) -> EpisodeBatch | None:
        """Run ``n_steps`` steps on every sub-env, continuing its current episode, as SB3's
        ``collect_rollouts`` does.

        The batch holds each sub-env's episode segments: one per episode that ended in it, and one
        for the episode still running at its end (not terminated, so the critic bootstraps it
        with V at the next observation, where the next batch continues it). Every step updates
        ``num_timesteps`` and calls the callback.

        :param callback: the learn() callback
        :param n_steps: steps per sub-env
        :return: the segments, or None if the callback asked to stop
        """
        assert self.env is not None and self._rng is not None and self._last_obs is not None
        env, rng = self.env, self._rng
        n_envs = env.num_envs
        obs_space, action_space = self.observation_space, self.action_space
        assert isinstance(obs_space, spaces.Box) and isinstance(action_space, spaces.Box)
        d = obs_space.shape[0]
        observations = np.zeros((n_steps, n_envs, d))
        actions = np.zeros((n_steps, n_envs, action_space.shape[0]))
        rewards = np.zeros((n_steps, n_envs))
        ends = np.zeros((n_steps, n_envs), dtype=bool)
        ended_terminal = np.zeros((n_steps, n_envs), dtype=bool)
        final_obs = np.zeros((n_steps, n_envs, d))
        last_obs = np.asarray(self._last_obs, dtype=np.float64)
        for t in range(n_steps):
            observations[t] = last_obs
            actions[t] = self.policy.sample(last_obs, rng)
            stepped = self._step_env(callback, actions[t])
            if stepped is None:
                return None
            new_obs, rewards[t], dones, infos = stepped
            ends[t] = dones
            for e in np.flatnonzero(dones):
                final_obs[t, e] = infos[e]["terminal_observation"]
                # a time limit is bootstrapped with V unless bootstrap_truncated is False
                ended_terminal[t, e] = not (infos[e].get("TimeLimit.truncated", False) and self.bootstrap_truncated)
            last_obs = new_obs
        # the running episodes end their segments at the batch's end, cut (not terminated)
        cut = ~ends[-1]
        ends[-1] = True
        final_obs[-1, cut] = last_obs[cut]
        # (T, n_envs) -> env-major, time-minor order; a segment ends at each end flag
        flat_ends = ends.T.reshape(-1)
        segment = np.concatenate([[0], np.cumsum(flat_ends)[:-1]])
        starts = np.flatnonzero(np.concatenate([[True], flat_ends[:-1]]))
        timesteps = np.arange(flat_ends.size) - np.repeat(starts, np.diff(np.append(starts, flat_ends.size)))
        return EpisodeBatch(
            observations=observations.transpose(1, 0, 2).reshape(-1, d),
            actions=actions.transpose(1, 0, 2).reshape(n_envs * n_steps, -1),
            rewards=rewards.T.reshape(-1),
            episode_ids=segment,
            timesteps=timesteps,
            terminated=ended_terminal.T.reshape(-1)[flat_ends],
            final_observations=final_obs.transpose(1, 0, 2).reshape(-1, d)[flat_ends],
        )

    def collect_rollouts(self, callback: BaseCallback) -> EpisodeBatch | None:
        """Collect the iteration's batch with the current stochastic policy: ``n_steps`` env steps
        per env (episodes cross batches), or ``n_episodes`` whole episodes.

        :param callback: the learn() callback
        :return: the batch, or None if the callback asked to stop
        """
        callback.on_rollout_start()
        rng = self._rng
        assert rng is not None
        if self.n_steps is not None:
            batch = self._collect_steps(callback, self._steps_per_env)
        else:
            assert self.n_episodes is not None
            batch = self._collect_episodes(callback, self.n_episodes, lambda obs: self.policy.sample(obs, rng))
        callback.on_rollout_end()
        return batch

    # ================================================================= one iteration
    def _values(self, observations: np.ndarray) -> np.ndarray:
        """The last fitted baseline V at ``observations`` (0 before the first fit)."""
        if self._value_centres is None or self._value_weights is None or self._value_centres.shape[0] == 0:
            return np.full(observations.shape[0], self._value_mean)
        return self._value_mean + self._state_gram(observations, self._value_centres) @ self._value_weights

    def _store_value_function(self, observations: np.ndarray, fit: CriticFit) -> None:
        """Keep the fitted baseline for bootstrapping the next iteration's truncated episodes."""
        self._value_mean = fit.value_mean
        keep = np.flatnonzero(fit.weights) if self.baseline == "kernel" else np.zeros(0, dtype=int)
        self._value_centres = observations[keep].copy()
        self._value_weights = fit.weights[keep].copy()

    def _fit_critic(self, state_gram: np.ndarray, compat_gram: np.ndarray, returns: np.ndarray) -> CriticFit:
        """The joint baseline and compatible critic fit on one set of points (see :func:`fit_critic`)."""
        return fit_critic(
            state_gram,
            compat_gram,
            returns,
            baseline=self.baseline,
            method=self.critic,
            ridge=self.critic_ridge,
            max_atoms=self.critic_max_centres,
            rng=self._rng,
        )

    def _critic_points(self, n_steps: int) -> np.ndarray | None:
        """The batch points the critic is fitted on: all of them (None) up to ``critic_max_points``,
        else that many drawn without replacement (sorted), so that its Gram matrices stay bounded."""
        if n_steps <= self.critic_max_points:
            return None
        assert self._rng is not None
        return np.sort(self._rng.choice(n_steps, self.critic_max_points, replace=False))

    def _fit_critic_on_points(
        self, batch: EpisodeBatch, factors: CompatibleFactors, returns: np.ndarray, points: np.ndarray
    ) -> CriticFit:
        """The critic fitted on a subset of the batch and evaluated on all of it, in row chunks.

        The fit is the kernel regression on ``points`` (M × M Gram matrices); the advantages and
        values at every batch step come from its weights, through N × M blocks formed
        :data:`~sb3_rkhs.kernels.CHUNK_ENTRIES` entries at a time. The weights of the
        other steps are zero, so the natural gradient and the stored baseline live on ``points``.
        """
        obs = batch.observations
        at_points = obs[points]
        state_gram = self._state_gram(at_points)
        sub = self._fit_critic(state_gram, factors.gram(points, points, state_gram), returns[points])
        n = batch.n_steps
        advantages, values = np.empty(n), np.full(n, sub.value_mean)
        for chunk in row_chunks(n, points.size):
            rows = np.arange(n)[chunk]
            block = self._state_gram(obs[rows], at_points)
            advantages[rows] = factors.gram(rows, points, block) @ sub.weights
            if self.baseline == "kernel":
                values[rows] += block @ sub.weights
        weights = np.zeros(n)
        weights[points] = sub.weights
        return CriticFit(advantages, values, weights, sub.value_mean, sub.r2, sub.n_atoms)

    def _returns_critic(self, batch: EpisodeBatch) -> CriticFit:
        """The paper's critic: discounted returns-to-go regressed jointly by the kernel baseline V and
        the compatible critic Â (steps 2–3 of Algorithm 1)."""
        obs = batch.observations
        bootstrap = self._values(batch.final_observations) if self.bootstrap_truncated else None
        returns = discounted_returns(batch, self.gamma, bootstrap)
        factors = self._compatible_factors(batch)
        fit_points = self._critic_points(batch.n_steps)
        if fit_points is None:
            state_gram = self._state_gram(obs)
            fit = self._fit_critic(state_gram, factors.gram(None, None, state_gram), returns)
        else:
            fit = self._fit_critic_on_points(batch, factors, returns, fit_points)
        self._store_value_function(obs, fit)
        return fit

    def _gae_critic(self, batch: EpisodeBatch) -> CriticFit:
        """GAE(λ) advantages from the value function fitted on the previous batch, then V refitted on
        this batch's λ-returns (:func:`~sb3_rkhs.common.critic.fit_value_function`)."""
        assert self._rng is not None
        obs, value = batch.observations, self._value_function
        values = np.zeros(batch.n_steps) if value is None else value(obs)
        bootstrap = np.zeros(batch.n_episodes) if value is None else value(batch.final_observations)
        if self.n_steps is None and not self.bootstrap_truncated:  # whole episodes: their time limit is the end
            bootstrap = np.zeros(batch.n_episodes)
        advantages, targets = gae_advantages(batch, values, bootstrap, self.gamma, self.gae_lambda)
        kernel = self.policy.resolved_state_kernel()
        self._value_function, r2 = fit_value_function(
            kernel, obs, targets, self.value_centres, self.value_ridge, self._rng
        )
        n_atoms = self._value_function.centres.shape[0]
        return CriticFit(advantages, values, np.zeros(batch.n_steps), float(np.mean(targets)), r2, n_atoms)

    def _compatible_weights(self, batch: EpisodeBatch, advantages: np.ndarray) -> np.ndarray:
        """The compatible critic's dual weights β on given advantages (the natural gradient's
        coefficients), fitted on at most ``critic_max_points`` steps (zero elsewhere)."""
        factors = self._compatible_factors(batch)
        points = self._critic_points(batch.n_steps)
        obs = batch.observations if points is None else batch.observations[points]
        state_gram = self._state_gram(obs)
        targets = advantages if points is None else advantages[points]
        fit = fit_critic(
            state_gram, factors.gram(points, points, state_gram), targets, baseline="none", method=self.critic,
            ridge=self.critic_ridge, max_atoms=self.critic_max_centres, rng=self._rng,
        )  # fmt: skip
        if points is None:
            return fit.weights
        weights = np.zeros(batch.n_steps)
        weights[points] = fit.weights
        return weights

    def estimate_gradient(self, batch: EpisodeBatch) -> GradientEstimate:
        """Steps 2–5 of Algorithm 1 on a batch: the advantages and the policy-gradient direction.

        The advantages are GAE(λ) from the value function (``advantage="gae"``) or the paper's
        joint critic on the returns-to-go (``"returns"``). With ``step_size="trust_region"`` the
        direction is left to :meth:`train`, which takes several natural steps on the batch.

        :param batch: the iteration's batch
        """
        self._prepare_policy(batch)
        fit = self._gae_critic(batch) if self.advantage == "gae" else self._returns_critic(batch)
        if self.step_size == "trust_region":
            return GradientEstimate(fit, None, 1.0)
        if self.gradient != "natural":
            weights = fit.advantages / batch.n_steps
        elif self.advantage == "returns":
            weights = fit.weights
        else:
            weights = self._compatible_weights(batch, fit.advantages)
        direction = self._gradient_direction(batch, weights)
        return GradientEstimate(fit, direction, self._step_scale(direction, batch))

    def select_step(self, batch: EpisodeBatch, estimate: GradientEstimate, callback: BaseCallback) -> float | None:
        """Step 6 of Algorithm 1: the step along the direction (in direction units, ``η / scale``).

        A fixed step reads its schedule, the importance line search scores the grid on the batch,
        and the rollout line search runs fresh episodes per candidate (real env steps, counted).

        :param batch: the iteration's episodes
        :param estimate: the batch's gradient estimate
        :param callback: the learn() callback (the rollout line search steps the env)
        :return: the step, or None if the callback stopped training during the line search
        """
        if self.step_size == "trust_region":
            return 1.0  # the trust region sets its steps in train()
        if not estimate.usable:
            return 0.0
        if self.step_size_schedule is not None:
            return float(self.step_size_schedule(self._current_progress_remaining) / estimate.scale)
        steps = step_size_grid(self.n_step_candidates) / estimate.scale
        if self.step_size == "importance":
            log_ratios = self._candidate_log_ratios(batch, estimate.direction, steps)
            estimates, ess = importance_sampled_returns(batch, log_ratios, self.gamma)
            best = select_importance_step(estimates, ess, self.min_ess_fraction * batch.n_episodes)
            self.logger.record("train/ess", float(ess[best]))
            return float(steps[best])
        return self._rollout_line_search(estimate.direction, steps, callback)

    def _rollout_line_search(self, direction: Any, steps: np.ndarray, callback: BaseCallback) -> float | None:
        """The step among ``steps`` whose policy scores best on fresh episodes (common random numbers)."""
        assert self._rng is not None
        scores = np.empty(steps.size)
        seed = int(self._rng.integers(SEED_BOUND))
        for k, step in enumerate(steps):
            candidate = self._stepped_policy(direction, float(step))
            act = (
                candidate.deterministic_action
                if self.line_search_deterministic
                else partial(candidate.sample, rng=self._rng)
            )
            episodes = self._collect_episodes(callback, self.line_search_episodes, act, learning=False, seed=seed)
            if episodes is None:
                return None
            scores[k] = float(np.mean(episodes.episode_returns(self.gamma)))
        return float(steps[int(np.argmax(scores))])

    def train(self, batch: EpisodeBatch, estimate: GradientEstimate, step: float) -> None:
        """Steps 7–8 of Algorithm 1, a pure update: move the policy, update its exploration, log.

        :param batch: the iteration's episodes
        :param estimate: the batch's gradient estimate
        :param step: the step chosen by :meth:`select_step`
        """
        if self.step_size == "trust_region":
            direction = self._trust_region_update(batch, estimate.fit.advantages)
        else:
            direction = estimate.direction
            if estimate.usable:
                self._apply_step(direction, step, batch)
            self.logger.record("train/step_size", step * estimate.scale if estimate.usable else 0.0)
        if not (self.sigma_mode == "natural" and self.step_size == "trust_region"):  # there σ steps inside
            self._update_exploration(batch, estimate.fit)
        self._n_iterations += 1

        fit = estimate.fit
        self.logger.record("train/n_centres", self.policy.n_centres)
        self.logger.record("train/critic_r2", fit.r2)
        self.logger.record("train/critic_atoms", fit.n_atoms)
        self.logger.record("train/batch_return", float(np.mean(batch.episode_returns(1.0))))
        self.logger.record("train/line_search_timesteps", self._line_search_timesteps)
        self.logger.record("train/n_updates", self._n_iterations, exclude="tensorboard")
        self._log_update(direction)

    # ================================================================= learn
    def learn(
        self: SelfBaseKernelActorCritic,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 1,
        tb_log_name: str | None = None,
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfBaseKernelActorCritic:
        """Train for at least ``total_timesteps`` env steps (whole iterations; line-search steps count).

        :param total_timesteps: env steps to train for
        :param callback: callback(s) called at every env step
        :param log_interval: iterations between two log dumps
        :param tb_log_name: name of the TensorBoard run (None: the algorithm's class name)
        :param reset_num_timesteps: whether to restart the step counter (False continues a run)
        :param progress_bar: show SB3's progress bar (tqdm and rich)
        :return: the trained model
        """
        with threadpool_limits(limits=self.n_threads):
            return self._learn(total_timesteps, callback, log_interval, tb_log_name, reset_num_timesteps, progress_bar)

    def _learn(
        self: SelfBaseKernelActorCritic,
        total_timesteps: int,
        callback: MaybeCallback,
        log_interval: int,
        tb_log_name: str | None,
        reset_num_timesteps: bool,
        progress_bar: bool,
    ) -> SelfBaseKernelActorCritic:
        """The training loop of :meth:`learn`, which sets the BLAS thread limit around it."""
        iteration = 0
        tb_log_name = type(self).__name__ if tb_log_name is None else tb_log_name
        total_timesteps, callback = self._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar
        )
        self._steps_per_env = self._batch_steps_per_env(total_timesteps - self.num_timesteps)
        callback.on_training_start(locals(), globals())
        while self.num_timesteps < total_timesteps:
            batch = self.collect_rollouts(callback)
            if batch is None:
                break
            iteration += 1
            self._update_current_progress_remaining(self.num_timesteps, total_timesteps)
            estimate = self.estimate_gradient(batch)
            step = self.select_step(batch, estimate, callback)
            if step is not None:
                self.train(batch, estimate, step)
            if log_interval is not None and log_interval > 0 and iteration % log_interval == 0:
                self.dump_logs(iteration)
            if step is None:
                break
        callback.on_training_end()
        return self

    def _batch_steps_per_env(self, budget: int) -> int:
        """Env steps per env of each batch of a learn() call with ``budget`` steps (``n_steps`` mode).

        ``n_steps="auto"`` aims at batches of b = min(1024, max(256, budget // 40)) steps over all
        envs, so that a short run still makes about 40 updates (1024-step batches suit budgets
        from about 41k steps on; on a 10k-step run they would allow only 10 updates), then evens
        them out: k = ⌈budget / b⌉ batches of ⌈budget / k⌉ steps, so that learn() ends within k
        steps of the budget (a fixed b could overshoot by almost a whole batch: 512 steps for a
        budget of 300). An integer ``n_steps`` is taken as it is, as in SB3's PPO.

        :param budget: env steps this learn() call trains for
        """
        if self.n_steps is None or self.env is None:
            return 0
        n_envs = self.env.num_envs
        if self.n_steps == "auto":
            budget = max(1, budget)
            aim = min(AUTO_BATCH_MAX, max(AUTO_BATCH_MIN, budget // AUTO_UPDATES))
            n_batches = -(-budget // aim)
            return max(1, -(-budget // (n_batches * n_envs)))
        return int(self.n_steps)

    def dump_logs(self, iteration: int = 0) -> None:
        """Write the log, as SB3's on-policy algorithms do.

        :param iteration: the current iteration of this learn() call
        """
        assert self.ep_info_buffer is not None
        time_elapsed = max((time.time_ns() - self.start_time) / 1e9, sys.float_info.epsilon)
        fps = int((self.num_timesteps - self._num_timesteps_at_start) / time_elapsed)
        if iteration > 0:
            self.logger.record("time/iterations", iteration, exclude="tensorboard")
        if len(self.ep_info_buffer) > 0:
            self.logger.record("rollout/ep_rew_mean", safe_mean([info["r"] for info in self.ep_info_buffer]))
            self.logger.record("rollout/ep_len_mean", safe_mean([info["l"] for info in self.ep_info_buffer]))
        if self.ep_success_buffer is not None and len(self.ep_success_buffer) > 0:
            self.logger.record("rollout/success_rate", safe_mean(self.ep_success_buffer))
        self.logger.record("time/fps", fps)
        self.logger.record("time/time_elapsed", int(time_elapsed), exclude="tensorboard")
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.dump(step=self.num_timesteps)

"""RKHSActorCritic: the paper's compatible RKHS actor-critic ("RKHS2") as a Stable-Baselines3 algorithm."""

from typing import Any, ClassVar

import numpy as np
import torch as th
from stable_baselines3.common.logger import Image, TensorBoardOutputFormat
from stable_baselines3.common.type_aliases import GymEnv, Schedule

from sb3_rkhs.common import plotting
from sb3_rkhs.common.gaussian import GaussianKernelActorCritic
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.sparsification import KernelSparsification
from sb3_rkhs.common.validation import check_int
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.rkhs_ac.policies import RKHSPolicy


class RKHSActorCritic(KernelSparsification, GaussianKernelActorCritic):
    """Compatible RKHS actor-critic (Lever & Stafford, AISTATS 2015, Algorithm 1).

    The policy is N(c + h(s), diag σ²) with h in the vector-valued RKHS of K(s, s') = κ(s, s') B.
    Each iteration estimates the functional gradient (paper eq. 12) with a compatible kernel
    critic, sparsifies it by vector-valued kernel matching pursuit, takes a step chosen on the
    line-search grid, and sparsifies the policy back to ``max_centres`` centres.

    What the policy *is* goes in ``policy_kwargs`` (see :class:`~sb3_rkhs.rkhs_ac.policies.RKHSPolicy`):
    ``kernel``, ``bandwidth``, ``bandwidth_scale``, ``B`` and the initial ``sigma_init``. How it
    learns is this constructor's.

    KMP tolerances are relative: matching pursuit stops once the best remaining atom would lower
    the squared approximation error by less than ``tolerance`` times the target's squared norm on
    the fitting points (0 keeps adding atoms up to the budget).

    :param policy: ``"RKHSPolicy"`` or the class
    :param env: the environment (Box observations and a bounded Box action space)
    :param gamma: discount factor γ in (0, 1]
    :param n_episodes: whole episodes collected per iteration (rounded up to a multiple of the number of envs)
    :param step_size: ``"importance"`` (per-decision self-normalised importance sampling of the
        line-search grid on the current batch, no extra env steps), ``"line_search"`` (each
        candidate is scored on fresh episodes; those env steps count in ``num_timesteps``), or a
        fixed step in action half-ranges: a float, an SB3 schedule or a ``"lin_X"`` string
    :param n_step_candidates: size of the line-search grid η_k = 0.01 (1.1^k − 1) + 1e-7
    :param line_search_episodes: episodes per candidate with ``step_size="line_search"``
    :param line_search_deterministic: score rollout candidates with their mean action (True) or by sampling
    :param min_ess_fraction: the importance line search considers candidates only until the
        effective sample size of the episode weights falls below this fraction of the episodes
    :param sigma_mode: ``"decay"`` (σ ← max(σ_min, σ·decay) per iteration), ``"schedule"``
        (``sigma_schedule``) or ``"gradient"`` (a likelihood-ratio step on log σ)
    :param sigma_schedule: with ``sigma_mode="schedule"``, σ as a fraction of each action
        half-range after each update (a float, a schedule or ``"lin_X"``); the first batch uses
        the policy's ``sigma_init``
    :param sigma_decay: multiplicative σ decay per iteration, in (0, 1]
    :param sigma_min: floor of σ as a fraction of the half-range
    :param sigma_lr: step on log σ in ``"gradient"`` mode
    :param baseline: ``"kernel"`` (V fitted jointly with the critic on K_V + K_h), ``"constant"`` or ``"none"``
    :param critic: ``"ridge"`` or ``"kmp"`` (kernel matching pursuit) fit of the compatible critic
    :param critic_ridge: ridge of the critic fit, in units of the return variance
    :param critic_max_centres: budget of points of the KMP critic
    :param critic_max_points: the critic is fitted on at most this many of the batch's steps (a subset
        drawn without replacement beyond it), so that its Gram matrices stay bounded
    :param gradient: ``"vanilla"`` (paper eq. 12, coefficients Â(z_t)Σ⁻¹(a_t − h(s_t))) or
        ``"natural"`` (the compatible critic's weights, the natural gradient; Kakade 2001)
    :param bootstrap_truncated: bootstrap returns with V where an episode is truncated, not terminated
    :param max_centres: centre budget of the policy's mean
    :param tolerance: relative KMP tolerance δ of the policy sparsification
    :param grad_max_centres: centre budget of the sparsified gradient (None: half of ``max_centres``,
        the paper found sparsifying the gradient harder than the policy works best)
    :param grad_tolerance: relative KMP tolerance of the gradient sparsification
    :param kmp_max_points: fitting points of each KMP call are subsampled to at most this many
    :param kmp_max_candidates: candidate centres of each KMP call are subsampled to at most this many
    :param plot_interval: when a TensorBoard output is configured, log the image of the mean function
        (``policy/mean_function``, drawn by :func:`~sb3_rkhs.common.plotting.policy_mean_image`;
        more than two state dimensions are sliced through the start state of the latest batch) and
        the histogram of the coefficient norms ‖α_i‖ (``policy/coef_norms``) at iterations 1, 1 + N,
        1 + 2N, ...; None or 0 disables both
    :param n_threads: BLAS threads used during ``learn`` (None: the library default; 1 by default,
        see :class:`~sb3_rkhs.common.base.BaseKernelActorCritic`)
    :param policy_kwargs: keyword arguments of :class:`~sb3_rkhs.rkhs_ac.policies.RKHSPolicy`
    :param stats_window_size: window of episodes for ``rollout/ep_rew_mean``
    :param tensorboard_log: TensorBoard log folder
    :param seed: random seed
    :param verbose: 0 none, 1 training information, 2 debug
    :param device: torch device (the numerics are numpy; torch is used only by the save format)
    :param _init_setup_model: whether to build the policy at construction
    """

    policy_aliases: ClassVar[dict[str, type]] = {"RKHSPolicy": RKHSPolicy}
    policy: RKHSPolicy

    def __init__(
        self,
        policy: str | type[RKHSPolicy],
        env: GymEnv | str | None,
        gamma: float = 0.99,
        n_episodes: int = 10,
        step_size: str | float | Schedule = "importance",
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
        max_centres: int = 100,
        tolerance: float = 1e-4,
        grad_max_centres: int | None = None,
        grad_tolerance: float = 1e-3,
        kmp_max_points: int = 2000,
        kmp_max_candidates: int = 1000,
        plot_interval: int | None = 10,
        n_threads: int | None = 1,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        seed: int | None = None,
        verbose: int = 0,
        device: th.device | str = "cpu",
        _init_setup_model: bool = True,
    ) -> None:
        super().__init__(
            policy,
            env,
            gamma=gamma,
            n_episodes=n_episodes,
            step_size=step_size,
            n_step_candidates=n_step_candidates,
            line_search_episodes=line_search_episodes,
            line_search_deterministic=line_search_deterministic,
            min_ess_fraction=min_ess_fraction,
            sigma_mode=sigma_mode,
            sigma_schedule=sigma_schedule,
            sigma_decay=sigma_decay,
            sigma_min=sigma_min,
            sigma_lr=sigma_lr,
            baseline=baseline,
            critic=critic,
            critic_ridge=critic_ridge,
            critic_max_centres=critic_max_centres,
            critic_max_points=critic_max_points,
            gradient=gradient,
            bootstrap_truncated=bootstrap_truncated,
            n_threads=n_threads,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            seed=seed,
            verbose=verbose,
            device=device,
            _init_setup_model=False,
        )
        self.max_centres = max_centres
        self.tolerance = tolerance
        self.grad_max_centres = grad_max_centres
        self.grad_tolerance = grad_tolerance
        self.kmp_max_points = kmp_max_points
        self.kmp_max_candidates = kmp_max_candidates
        self.plot_interval = plot_interval
        self._start_state: np.ndarray | None = None
        if _init_setup_model:
            self._setup_model()

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        self._validate_sparsification()
        if self.plot_interval is not None:
            check_int("plot_interval", self.plot_interval, 0)

    # ----------------------------------------------------------------- representation hooks
    def _prepare_policy(self, batch: EpisodeBatch) -> None:
        super()._prepare_policy(batch)
        self._start_state = batch.observations[0].copy()  # every collection starts from env.reset()

    def _action_correlation(self) -> np.ndarray | None:
        return self.policy.function.kernel.B

    def _gradient_direction(self, batch: EpisodeBatch, weights: np.ndarray) -> KernelExpansion:
        """Eq. 12 (Σ_t weights_t ∇_h log π(a_t|s_t), paper eq. 9) or the natural gradient (the critic's
        weights on the compatible features) as an expansion on the visited states, sparsified to
        ``grad_max_centres`` by KMP."""
        obs = batch.observations
        if self.gradient == "natural":
            gradient = KernelExpansion(self.policy.function.kernel, obs, self._score_coefficients(batch, weights))
        else:
            gradient = self.policy.log_prob_gradient(obs, batch.actions, weights)
        return self._sparse_gradient(self.policy.function.kernel, obs, lambda keep: gradient(obs[keep]))

    def _direction_values(self, direction: KernelExpansion, observations: np.ndarray) -> np.ndarray:
        return direction(observations)

    def _stepped_policy(self, direction: KernelExpansion, step: float) -> RKHSPolicy:
        return self.policy.with_mean(self.policy.function + step * direction)

    def _apply_step(self, direction: KernelExpansion, step: float, batch: EpisodeBatch) -> None:
        """h ← h + η ĝ, then KMP back to ``max_centres`` on the old centres, the new ones and the batch's states."""
        self.policy.expansion = self._sparse_step(self.policy.function, direction, step, batch.observations)

    def _log_update(self, direction: KernelExpansion) -> None:
        self.logger.record("train/grad_rkhs_norm", direction.norm())
        self.logger.record("train/h_rkhs_norm", self.policy.function.norm())
        if not (self.plot_interval and (self._n_iterations - 1) % int(self.plot_interval) == 0):
            return
        if not any(isinstance(output, TensorBoardOutputFormat) for output in self.logger.output_formats):
            return
        tensorboard_only = ("stdout", "log", "json", "csv")
        if self.policy.n_centres > 0:
            norms = plotting.coefficient_norms(self.policy.function.coefs)
            self.logger.record("policy/coef_norms", th.as_tensor(norms), exclude=tensorboard_only)
        if plotting.matplotlib_available():
            image = plotting.policy_mean_image(self.policy, self._start_state)
            self.logger.record("policy/mean_function", Image(image, "HWC"), exclude=tensorboard_only)

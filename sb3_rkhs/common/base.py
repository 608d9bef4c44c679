"""The loop every kernel learner runs, over parts that each do one job.

:class:`BaseKernelActorCritic` is a Stable-Baselines3 ``BaseAlgorithm`` with a non-parametric (numpy)
policy. Like SB3's ``OnPolicyAlgorithm``, :meth:`~BaseKernelActorCritic.learn` alternates
:meth:`~BaseKernelActorCritic.collect_rollouts` (env steps, by the learner's collector) and an update
on the batch (:meth:`~BaseKernelActorCritic._update`, which a learner implements from its parts: an
advantage estimator, a step rule, an exploration rule). The base owns what every learner shares:
the constructor made from the learner's declared hyperparameters
(:mod:`sb3_rkhs.common.hyperparameters`), the env step protocol, the logs, and save and load.
"""

import inspect
import sys
import textwrap
import time
import warnings
from abc import abstractmethod
from typing import Any, ClassVar, TypeVar, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm, maybe_make_env
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback
from stable_baselines3.common.utils import safe_mean
from threadpoolctl import threadpool_limits

from sb3_rkhs.common.critic import CriticFit
from sb3_rkhs.common.hyperparameters import (
    FOREIGN_ARGUMENTS,
    SB3_TAIL,
    Hyperparameter,
    learner_signature,
    parameter_docs,
    unused_settings,
)
from sb3_rkhs.common.persistence import KernelPersistence
from sb3_rkhs.common.policies import BaseKernelPolicy, check_box_spaces
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.validation import check_int

SelfBaseKernelActorCritic = TypeVar("SelfBaseKernelActorCritic", bound="BaseKernelActorCritic")

#: every learner class made so far, by name (to say which learner an argument belongs to)
LEARNERS: dict[str, type["BaseKernelActorCritic"]] = {}


class BaseKernelActorCritic(KernelPersistence, BaseAlgorithm):
    """A kernel learner: collect a batch, update the policy on it, log; repeat.

    A subclass declares :attr:`hyperparameters`; its constructor (signature and ``:param:``
    documentation) is made from them, with SB3's arguments after them. It builds its parts in
    :meth:`_build_parts` and updates the policy on a batch in :meth:`_update`.
    """

    #: the learner's constructor arguments after ``policy`` and ``env``, before SB3's
    hyperparameters: ClassVar[tuple[Hyperparameter, ...]] = ()
    policy_aliases: ClassVar[dict[str, type]] = {}
    policy: BaseKernelPolicy  # type: ignore[assignment]  # SB3 types it as a torch BasePolicy; this one is numpy
    _collector: Any  # the learner's collector (an EpisodeCollector or a StepCollector), built by _build_parts

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Make the subclass's constructor from its :attr:`hyperparameters` (signature and docs).

        A subclass that defines its own ``__init__`` keeps it (as with any SB3 algorithm); it passes
        the learner's arguments on to ``super().__init__``.
        """
        super().__init_subclass__(**kwargs)
        if not cls.hyperparameters or "__init__" in cls.__dict__:
            return  # nothing to build, or a subclass's own constructor (which passes the arguments on)

        def __init__(self: BaseKernelActorCritic, policy: Any, env: GymEnv | str | None, **kwargs: Any) -> None:
            self._construct(policy, env, kwargs)

        policy_type = next(iter(cls.policy_aliases.values()), BaseKernelPolicy)
        docs = parameter_docs(cls.hyperparameters)
        signature = learner_signature(type[policy_type], cls.hyperparameters)
        __init__.__signature__ = signature  # type: ignore[attr-defined]
        cls.__signature__ = signature.replace(parameters=list(signature.parameters.values())[1:])  # type: ignore[attr-defined]
        __init__.__doc__ = f"Build {cls.__name__} (see the class docstring).\n\n{docs}"
        __init__.__qualname__ = f"{cls.__qualname__}.__init__"
        cls.__init__ = __init__  # type: ignore[method-assign,assignment]
        own_doc = cls.__dict__.get("__doc__")
        if own_doc and ":param" not in own_doc:
            cls.__doc__ = own_doc.rstrip() + "\n\n" + textwrap.indent(docs, "    ")
        LEARNERS[cls.__name__] = cls

    def __new__(cls, *args: Any, **kwargs: Any) -> "BaseKernelActorCritic":
        """Refuse unknown keyword arguments with a hint: another SB3 algorithm's argument says what
        plays its part here, another kernel learner's says which, and a policy option says it
        belongs in ``policy_kwargs``."""
        own = inspect.signature(cls.__init__).parameters
        accepted = set(own)
        if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in own.values()):  # a subclass's own **kwargs
            accepted |= set(inspect.signature(cls).parameters)  # the learner's, which it passes on
        unknown = [name for name in kwargs if name not in accepted]
        if unknown:
            raise TypeError(
                f"{cls.__name__} got unexpected keyword argument(s) {unknown} ({'; '.join(map(cls._hint, unknown))}); "
                f"see help({cls.__name__}) for its arguments"
            )
        return super().__new__(cls)

    @classmethod
    def _hint(cls, name: str) -> str:
        """What an argument that this learner does not take is, or where it belongs."""
        policy_options = {
            option for policy in cls.policy_aliases.values() for option in inspect.signature(policy).parameters
        }
        owners = [learner for learner, other in LEARNERS.items() if any(h.name == name for h in other.hyperparameters)]
        if name in FOREIGN_ARGUMENTS:
            return f"{name}: {FOREIGN_ARGUMENTS[name]}"
        if name in policy_options - {"self", "observation_space", "action_space", "seed"}:
            return f"{name} is a policy option: pass policy_kwargs=dict({name}=...)"
        if owners:
            return f"{name} is an argument of {', '.join(owners)}, not of {cls.__name__}"
        return f"{name} is not an argument of {cls.__name__}"

    def _construct(self, policy: Any, env: GymEnv | str | None, kwargs: dict[str, Any]) -> None:
        """The constructor of every learner: its hyperparameters (or their defaults), then SB3's."""
        values = {h.name: kwargs.pop(h.name, h.default) for h in self.hyperparameters}
        sb3 = {p.name: kwargs.pop(p.name, p.default) for p in SB3_TAIL}
        if kwargs:
            raise TypeError(f"{type(self).__name__} got unexpected keyword argument(s) {sorted(kwargs)}")
        if env is not None:
            env = maybe_make_env(env, sb3["verbose"])
            check_box_spaces(env.observation_space, env.action_space)
        device = sb3["device"]
        if not (isinstance(device, str) and device in ("cpu", "auto")) and th.device(device).type != "cpu":
            warnings.warn(
                f"{type(self).__name__} computes with numpy on the CPU; device={device!r} is ignored",
                UserWarning,
                stacklevel=3,
            )
        super().__init__(
            policy,
            env,
            learning_rate=0.0,  # unused: each learner has its own step rule
            policy_kwargs=sb3["policy_kwargs"],
            stats_window_size=sb3["stats_window_size"],
            tensorboard_log=sb3["tensorboard_log"],
            verbose=sb3["verbose"],
            device="cpu",
            support_multi_env=True,
            seed=sb3["seed"],
            supported_action_spaces=(spaces.Box,),
        )
        for name, value in values.items():
            setattr(self, name, value)
        self._rng: np.random.Generator | None = None
        self._n_iterations = 0
        self._line_search_timesteps = 0
        self._steps_per_env = 0
        self._init_state()
        for message in unused_settings(values, self.hyperparameters):
            warnings.warn(message, UserWarning, stacklevel=3)
        if sb3["_init_setup_model"]:
            self._setup_model()

    def _init_state(self) -> None:
        """Create the learner's own state (before the model is set up; load restores it)."""

    # ================================================================= setup and persistence
    def _validate_hyperparameters(self) -> None:
        """Validate the hyperparameters the parts do not check themselves (a ValueError naming the problem).

        Called once by ``_setup_model``, so that values given to the constructor and values changed
        on ``load`` (``load(path, gamma=0.9)``, rl-zoo's ``-i`` with ``-params``) are both checked.
        """
        n_threads = getattr(self, "n_threads", None)
        if n_threads is not None:
            check_int("n_threads", n_threads, 1)

    @abstractmethod
    def _build_parts(self) -> None:
        """Build the learner's parts (collector, estimator, step and exploration rules) from its hyperparameters."""

    def _setup_model(self) -> None:
        """Validate the hyperparameters, build the parts, seed the generator and build the policy."""
        allowed = tuple(self.policy_aliases.values()) or (BaseKernelPolicy,)
        if not (isinstance(self.policy_class, type) and issubclass(self.policy_class, allowed)):
            raise ValueError(
                f"{type(self).__name__} needs a policy of type {[c.__name__ for c in allowed]}, got "
                f"{self.policy_class!r}; was this model saved by another algorithm?"
            )
        self._validate_hyperparameters()
        self._build_parts()
        self._warn_about_the_env()
        if self._rng is None:  # a fresh model (load restores the saved generator instead)
            self.set_random_seed(self.seed)
        policy_class = cast(type[BaseKernelPolicy], self.policy_class)
        action_space = self.action_space
        assert isinstance(action_space, spaces.Box)
        self.policy = policy_class(
            self._policy_observation_space(), action_space, seed=self.seed, **self._policy_constructor_kwargs()
        )
        self.policy.value_function = self._value_function_of_policy()

    def _value_function_of_policy(self) -> Any:
        """The state-value function that ``policy.predict_values`` evaluates (None: the learner has none yet)."""
        return None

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
        n_episodes = getattr(self, "n_episodes", None)
        if n_episodes is not None and (n_episodes_rounded := (-(-n_episodes // n_envs) * n_envs) - n_episodes):
            warnings.warn(
                f"n_episodes={n_episodes} with {n_envs} envs: each env completes the same number of episodes, so "
                f"an iteration collects {n_episodes + n_episodes_rounded} ({n_episodes_rounded} more)",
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

    # ================================================================= the loop
    def _prepare_policy(self, batch: EpisodeBatch) -> None:
        """Resolve anything the representation takes from the first batch (a bandwidth, centres)."""
        self.policy.initialize(batch.observations, self._rng)

    def step_env(
        self, callback: BaseCallback, actions: np.ndarray, learning: bool = True
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict]] | None:
        """One step of every sub-env with the (unclipped) actions, the protocol of every collector.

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

    def collect_rollouts(self, callback: BaseCallback) -> EpisodeBatch | None:
        """Collect the iteration's batch with the current stochastic policy, by the learner's collector.

        :param callback: the learn() callback
        :return: the batch, or None if the callback asked to stop
        """
        callback.on_rollout_start()
        batch = self._collector.collect(self, callback)
        callback.on_rollout_end()
        return batch

    @abstractmethod
    def _update(self, batch: EpisodeBatch, callback: BaseCallback) -> bool:
        """Update the policy on one batch (the learner's estimator, step rule and exploration rule).

        :param batch: the iteration's batch
        :param callback: the learn() callback (a step rule that steps the env calls it)
        :return: False if the callback stopped training during the update (the policy is then unchanged)
        """

    def _log_batch(self, batch: EpisodeBatch, fit: CriticFit) -> None:
        """Record the ``train/*`` values every learner reports after an update."""
        self.logger.record("train/n_centres", self.policy.n_centres)
        self.logger.record("train/critic_r2", fit.r2)
        self.logger.record("train/critic_atoms", fit.n_atoms)
        self.logger.record("train/batch_return", float(np.mean(batch.episode_returns(1.0))))
        self.logger.record("train/line_search_timesteps", self._line_search_timesteps)
        self.logger.record("train/n_updates", self._n_iterations, exclude="tensorboard")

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
        with threadpool_limits(limits=getattr(self, "n_threads", None)):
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
        assert self.env is not None
        self._steps_per_env = self._collector.plan(total_timesteps - self.num_timesteps, self.env.num_envs)
        callback.on_training_start(locals(), globals())
        while self.num_timesteps < total_timesteps:
            batch = self.collect_rollouts(callback)
            if batch is None:
                break
            iteration += 1
            self._update_current_progress_remaining(self.num_timesteps, total_timesteps)
            updated = self._update(batch, callback)
            if log_interval is not None and log_interval > 0 and iteration % log_interval == 0:
                self.dump_logs(iteration)
            if not updated:
                break
        callback.on_training_end()
        return self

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

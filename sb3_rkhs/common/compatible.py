"""The paper's learner (Algorithm 1): a compatible actor-critic over any policy representation.

One iteration collects whole episodes (:class:`~sb3_rkhs.common.collectors.EpisodeCollector`),
regresses the returns-to-go by the kernel baseline and the compatible critic
(:class:`~sb3_rkhs.common.advantages.ReturnsCritic`), asks the representation for the
policy-gradient direction (vanilla, paper eq. 12, or natural: the critic's weights), moves the
policy by the step rule's step (:mod:`sb3_rkhs.common.step_rules`) and updates the exploration
scale (:mod:`sb3_rkhs.common.exploration`). The options that pick a rule (``step_size``,
``sigma_mode``) are resolved into those parts once, in :meth:`CompatibleActorCritic._build_parts`.

A representation (the RKHS mean, the parametric mean, the exponential family) implements the
abstract hooks below.
"""

from abc import abstractmethod
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from sb3_rkhs.common.advantages import KernelBaseline, ReturnsCritic
from sb3_rkhs.common.base import BaseKernelActorCritic
from sb3_rkhs.common.collectors import EpisodeCollector
from sb3_rkhs.common.critic import BASELINES, CRITIC_METHODS, CompatibleFactors, CriticFit
from sb3_rkhs.common.exploration import SIGMA_MODES, make_exploration_rule
from sb3_rkhs.common.hyperparameters import COMPATIBLE_LOOP, N_THREADS
from sb3_rkhs.common.policies import BaseKernelPolicy
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.step_rules import GradientEstimate, make_step_rule
from sb3_rkhs.common.validation import check_choice, check_int, check_positive, check_real

GRADIENTS = ("vanilla", "natural")


class CompatibleActorCritic(BaseKernelActorCritic):
    """The paper's compatible actor-critic loop (Algorithm 1) over a policy representation."""

    hyperparameters = (*COMPATIBLE_LOOP, N_THREADS)

    gamma: float
    n_episodes: int
    step_size: Any
    n_step_candidates: int
    line_search_episodes: int
    line_search_deterministic: bool
    min_ess_fraction: float
    sigma_mode: str
    sigma_schedule: Any
    sigma_decay: float
    sigma_min: float
    sigma_lr: float
    baseline: str
    critic: str
    critic_ridge: float
    critic_max_centres: int
    critic_max_points: int
    gradient: str
    bootstrap_truncated: bool

    def _init_state(self) -> None:
        """The kernel baseline of the last fit (it bootstraps the next batch's truncated episodes)."""
        self._value_centres: np.ndarray | None = None
        self._value_weights: np.ndarray | None = None
        self._value_mean = 0.0

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        check_choice("sigma_mode", self.sigma_mode, SIGMA_MODES)
        check_choice("baseline", self.baseline, BASELINES)
        check_choice("critic", self.critic, CRITIC_METHODS)
        check_choice("gradient", self.gradient, GRADIENTS)
        check_real("gamma", self.gamma, 0.0, 1.0, low_open=True)
        check_int("n_step_candidates", self.n_step_candidates, 1)
        check_int("line_search_episodes", self.line_search_episodes, 1)
        check_real("min_ess_fraction", self.min_ess_fraction, 0.0, 1.0)
        check_real("sigma_decay", self.sigma_decay, 0.0, 1.0, low_open=True)
        check_positive("sigma_min", self.sigma_min, "a positive fraction of the action half-range")
        check_real("sigma_lr", self.sigma_lr, 0.0, expected="non-negative and finite")
        for name in ("line_search_deterministic", "bootstrap_truncated"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")

    def _build_parts(self) -> None:
        """The collector, the critic, the step rule and the exploration rule that the options name."""
        self._collector = EpisodeCollector(self.n_episodes)
        self._estimator = ReturnsCritic(
            self.gamma, self.baseline, self.critic, self.critic_ridge, self.critic_max_centres,
            self.critic_max_points, self.bootstrap_truncated,
        )  # fmt: skip
        self._step_rule = make_step_rule(
            self.step_size, self.n_step_candidates, self.min_ess_fraction, self.line_search_episodes,
            self.line_search_deterministic,
        )  # fmt: skip
        self._exploration = make_exploration_rule(self.sigma_mode, self.sigma_decay, self.sigma_schedule, self.sigma_lr)

    # ----------------------------------------------------------------- the baseline
    def _baseline(self) -> KernelBaseline:
        """The kernel baseline V of the last fit (the returns' mean alone before any)."""
        return KernelBaseline(self.policy.state_gram, self._value_centres, self._value_weights, self._value_mean)

    def _value_function_of_policy(self) -> KernelBaseline | None:
        return None if self._value_centres is None else self._baseline()

    def _values(self, observations: np.ndarray) -> np.ndarray:
        """The last fitted baseline V at ``observations`` (0 before the first fit)."""
        return self._baseline()(observations)

    # ----------------------------------------------------------------- one iteration
    def _update(self, batch: EpisodeBatch, callback: BaseCallback) -> bool:
        estimate = self.estimate_gradient(batch)
        step = self._step_rule.select(self, batch, estimate, callback)
        if step is None:
            return False
        self.train(batch, estimate, step)
        return True

    def estimate_gradient(self, batch: EpisodeBatch) -> GradientEstimate:
        """Steps 2–5 of Algorithm 1 on a batch: the critic's fit and the policy-gradient direction.

        :param batch: the iteration's episodes
        """
        self._prepare_policy(batch)
        assert self._rng is not None
        fit, baseline = self._estimator.fit(
            batch, self._compatible_factors(batch), self.policy.state_gram, self._baseline(), self._rng
        )
        self._value_centres, self._value_weights, self._value_mean = baseline.centres, baseline.weights, baseline.mean
        self.policy.value_function = baseline
        weights = fit.weights if self.gradient == "natural" else fit.advantages / batch.n_steps
        direction = self._gradient_direction(batch, weights)
        return GradientEstimate(fit, direction, self._step_scale(direction, batch))

    def train(self, batch: EpisodeBatch, estimate: GradientEstimate, step: float) -> None:
        """Steps 7–8 of Algorithm 1, a pure update: move the policy, update its exploration, log.

        :param batch: the iteration's episodes
        :param estimate: the batch's gradient estimate
        :param step: the step chosen by the step rule
        """
        if estimate.usable:
            self._apply_step(estimate.direction, step, batch)
        self.logger.record("train/step_size", step * estimate.scale if estimate.usable else 0.0)
        self._update_exploration(batch, estimate.fit)
        self._n_iterations += 1
        self._log_batch(batch, estimate.fit)
        self._log_update(estimate.direction)

    # ----------------------------------------------------------------- the representation's hooks
    @abstractmethod
    def _compatible_factors(self, batch: EpisodeBatch) -> CompatibleFactors:
        """What the critic's compatible Gram matrix on this batch is built from, computed once per batch."""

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
        """Step 8: the exploration rule's next scale, floored at ``sigma_min``, and its log."""

    @abstractmethod
    def _log_update(self, direction: Any) -> None:
        """Record the representation's ``train/*`` values (norms of the direction and of the policy, ...)."""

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

"""Step rules of the paper's loop: how far to move along the batch's policy-gradient direction.

- :class:`ImportanceLineSearch`: the paper's 50-step grid, each candidate scored on the current
  batch by per-decision self-normalised importance sampling (no extra env steps);
- :class:`RolloutLineSearch`: each candidate scored on fresh episodes (real env steps, counted);
- :class:`FixedStep`: a constant or scheduled step.

Steps are in the representation's unit: the direction is normalised so that one unit step changes
the policy by one unit over the batch's states (one action half-range of the largest change of a
Gaussian mean; one nat of the exponential family's logits), and a rule's step η becomes η / scale
along the direction. (The trust region, a rule of its own learner, is in
:mod:`sb3_rkhs.common.trust_region`.)
"""

from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.type_aliases import Schedule
from stable_baselines3.common.utils import FloatSchedule

from sb3_rkhs.common.collectors import collect_episodes
from sb3_rkhs.common.constants import SEED_BOUND
from sb3_rkhs.common.critic import CriticFit
from sb3_rkhs.common.hyperparameters import LINE_SEARCH
from sb3_rkhs.common.line_search import importance_sampled_returns, select_importance_step, step_size_grid
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.schedules import as_schedule
from sb3_rkhs.common.validation import check_int, check_real

if TYPE_CHECKING:
    from sb3_rkhs.common.compatible import CompatibleActorCritic


@dataclass
class GradientEstimate:
    """What one batch says about the policy gradient: the critic's fit and the step direction.

    :param fit: the baseline and compatible critic fitted on the batch
    :param direction: the policy-gradient direction in the representation's space
    :param scale: change of the policy per unit step along ``direction``, in the representation's
        step unit; steps are ``η / scale``
    """

    fit: CriticFit
    direction: Any
    scale: float

    @property
    def usable(self) -> bool:
        """Whether the direction moves the policy at all (a zero or non-finite scale is no step)."""
        return bool(self.scale > 0 and np.isfinite(self.scale))


class StepRule(Protocol):
    """Chooses the step along a batch's gradient direction."""

    def select(
        self, algo: "CompatibleActorCritic", batch: EpisodeBatch, estimate: GradientEstimate, callback: BaseCallback
    ) -> float | None:
        """The step along ``estimate.direction`` (η / scale), or None if the callback stopped training."""
        ...


class FixedStep:
    """A constant or scheduled step η (in the representation's unit).

    :param step_size: a float, an SB3 schedule of the remaining progress, or ``"lin_X"``
    """

    def __init__(self, step_size: float | str | Schedule) -> None:
        self.schedule: FloatSchedule = as_schedule(step_size, "step_size")
        if not self.schedule(1.0) >= 0:
            raise ValueError(f"step_size must be non-negative, got {step_size!r}")

    def select(
        self, algo: "CompatibleActorCritic", batch: EpisodeBatch, estimate: GradientEstimate, callback: BaseCallback
    ) -> float | None:
        """The schedule's value at the current progress, over the direction's scale."""
        if not estimate.usable:
            return 0.0
        return float(self.schedule(algo._current_progress_remaining) / estimate.scale)


class ImportanceLineSearch:
    """The best candidate of the grid by importance sampling on the batch, among those whose
    effective sample size stays above a fraction of the episodes.

    :param n_candidates: size of the grid η_k = 0.01 (1.1^k − 1) + 1e-7
    :param min_ess_fraction: the ESS floor, as a fraction of the batch's episodes
    """

    def __init__(self, n_candidates: int, min_ess_fraction: float) -> None:
        self.n_candidates = check_int("n_step_candidates", n_candidates, 1)
        self.min_ess_fraction = check_real("min_ess_fraction", min_ess_fraction, 0.0, 1.0)

    def select(
        self, algo: "CompatibleActorCritic", batch: EpisodeBatch, estimate: GradientEstimate, callback: BaseCallback
    ) -> float | None:
        """The grid's best step by its importance-sampled return on the batch (logged: ``train/ess``)."""
        if not estimate.usable:
            return 0.0
        steps = step_size_grid(self.n_candidates) / estimate.scale
        log_ratios = algo._candidate_log_ratios(batch, estimate.direction, steps)
        estimates, ess = importance_sampled_returns(batch, log_ratios, algo.gamma)
        best = select_importance_step(estimates, ess, self.min_ess_fraction * batch.n_episodes)
        algo.logger.record("train/ess", float(ess[best]))
        return float(steps[best])


class RolloutLineSearch:
    """The grid's step whose policy scores best on fresh episodes (common random numbers across candidates).

    :param n_candidates: size of the grid
    :param n_episodes: episodes per candidate (real env steps, counted in ``num_timesteps``)
    :param deterministic: score the candidates with their mean action (True) or by sampling
    """

    def __init__(self, n_candidates: int, n_episodes: int, deterministic: bool) -> None:
        self.n_candidates = check_int("n_step_candidates", n_candidates, 1)
        self.n_episodes = check_int("line_search_episodes", n_episodes, 1)
        self.deterministic = deterministic

    def select(
        self, algo: "CompatibleActorCritic", batch: EpisodeBatch, estimate: GradientEstimate, callback: BaseCallback
    ) -> float | None:
        """The best step of the grid on fresh episodes, or None if the callback stopped training."""
        if not estimate.usable:
            return 0.0
        assert algo._rng is not None
        rng = algo._rng
        steps = step_size_grid(self.n_candidates) / estimate.scale
        scores = np.empty(steps.size)
        seed = int(rng.integers(SEED_BOUND))
        for k, step in enumerate(steps):
            candidate = algo._stepped_policy(estimate.direction, float(step))
            act = candidate.deterministic_action if self.deterministic else partial(candidate.sample, rng=rng)
            episodes = collect_episodes(algo, callback, self.n_episodes, act, learning=False, seed=seed)
            if episodes is None:
                return None
            scores[k] = float(np.mean(episodes.episode_returns(algo.gamma)))
        return float(steps[int(np.argmax(scores))])


def make_step_rule(
    step_size: Any, n_step_candidates: int, min_ess_fraction: float, line_search_episodes: int, deterministic: bool
) -> StepRule:
    """The step rule that ``step_size`` names (a line search) or gives (a fixed step or schedule).

    :param step_size: ``"importance"``, ``"line_search"``, a float, an SB3 schedule or ``"lin_X"``
    :param n_step_candidates: size of the line searches' grid
    :param min_ess_fraction: ESS floor of the importance line search
    :param line_search_episodes: episodes per candidate of the rollout line search
    :param deterministic: the rollout line search scores the mean action
    """
    if step_size == "importance":
        return ImportanceLineSearch(n_step_candidates, min_ess_fraction)
    if step_size == "line_search":
        return RolloutLineSearch(n_step_candidates, line_search_episodes, deterministic)
    try:
        return FixedStep(step_size)
    except ValueError as exc:
        if "non-negative" in str(exc):
            raise
        raise ValueError(
            f"step_size must be one of {LINE_SEARCH}, a float, a schedule or 'lin_X'; got {step_size!r}"
        ) from exc

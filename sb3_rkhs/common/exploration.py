"""Exploration rules of the paper's loop: how the exploration scale changes after an update.

A Gaussian policy's σ and the exponential-family policy's temperature τ follow the same rules
(``sigma_mode``): decayed, scheduled, or moved by a likelihood-ratio step on its log. Each rule
gives the next value before the floor ``sigma_min``, which the representation applies. (The trust
region's natural step on log σ is part of its own step rule.)
"""

import numpy as np
from stable_baselines3.common.type_aliases import Schedule

from sb3_rkhs.common.constants import SCALE_EPS
from sb3_rkhs.common.critic import CriticFit
from sb3_rkhs.common.policies import BaseGaussianPolicy
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.schedules import as_schedule, log_sigma_gradient
from sb3_rkhs.common.validation import check_real

#: the gradient rules cap σ at this many action half-ranges (wider noise is clipped by the box anyway)
SIGMA_MAX_FRACTION = 2.0

#: the gradient rule caps the exponential family's temperature τ here (τ = 1 is where f starts)
TEMPERATURE_MAX = 2.0

SIGMA_MODES = ("decay", "schedule", "gradient", "natural")


class SigmaDecay:
    """σ ← σ · decay after each update.

    :param decay: the factor, in (0, 1]
    """

    def __init__(self, decay: float) -> None:
        self.decay = check_real("sigma_decay", decay, 0.0, 1.0, low_open=True)

    def reference(self, sigma_init: float) -> float:
        """σ₀, the σ that the temperature τ = 1 stands for: the policy's initial σ."""
        return sigma_init

    def next_sigma(
        self, policy: BaseGaussianPolicy, batch: EpisodeBatch, fit: CriticFit, progress: float
    ) -> np.ndarray:
        """The next σ (action units) of a Gaussian policy."""
        return policy.sigma * self.decay

    def next_temperature(
        self, temperature: float, score: np.ndarray | None, fit: CriticFit, progress: float, sigma0: float
    ) -> float:
        """The next temperature of an exponential-family policy."""
        return temperature * self.decay


class SigmaSchedule:
    """σ follows a schedule of the remaining progress, as a fraction of each action half-range.

    :param schedule: a float, an SB3 schedule or ``"lin_X"``
    """

    def __init__(self, schedule: float | str | Schedule) -> None:
        self.schedule = as_schedule(schedule, "sigma_schedule")
        if not self.schedule(1.0) > 0:
            raise ValueError(f"sigma_schedule must start positive, got {self.schedule(1.0)}")

    def reference(self, sigma_init: float) -> float:
        """σ₀: the schedule's starting value."""
        return float(self.schedule(1.0))

    def next_sigma(
        self, policy: BaseGaussianPolicy, batch: EpisodeBatch, fit: CriticFit, progress: float
    ) -> np.ndarray:
        """The schedule's value, in action units."""
        return self.schedule(progress) * policy.action_half_range

    def next_temperature(
        self, temperature: float, score: np.ndarray | None, fit: CriticFit, progress: float, sigma0: float
    ) -> float:
        """The schedule's value relative to its start."""
        return self.schedule(progress) / sigma0


class SigmaGradient:
    """A likelihood-ratio step on log σ of the batch's advantages, capped; ``natural`` divides it by
    log σ's Fisher information, 2.

    :param lr: the step on log σ
    :param natural: take the natural step
    """

    def __init__(self, lr: float, natural: bool) -> None:
        self.lr = check_real("sigma_lr", lr, 0.0, expected="non-negative and finite")
        self.natural = natural

    def reference(self, sigma_init: float) -> float:
        """σ₀, the σ that the temperature τ = 1 stands for: the policy's initial σ."""
        return sigma_init

    def next_sigma(
        self, policy: BaseGaussianPolicy, batch: EpisodeBatch, fit: CriticFit, progress: float
    ) -> np.ndarray:
        """exp(log σ + rate · ∂J/∂log σ), capped at ``SIGMA_MAX_FRACTION`` half-ranges."""
        noise = policy.standardized_noise(batch.observations, batch.actions)
        rate = self.lr / 2.0 if self.natural else self.lr
        sigma = np.exp(policy.log_sigma + rate * log_sigma_gradient(noise, fit.advantages))
        return np.minimum(sigma, SIGMA_MAX_FRACTION * policy.action_half_range)

    def next_temperature(
        self, temperature: float, score: np.ndarray | None, fit: CriticFit, progress: float, sigma0: float
    ) -> float:
        """τ · exp(lr · E[Â/std(Â) · ∂ log π/∂ log τ]), capped at ``TEMPERATURE_MAX``.

        :param score: (N,) ∂ log π(a_t|s_t)/∂ log τ
        """
        assert score is not None
        scale = float(np.std(fit.advantages))
        step = float(np.mean(fit.advantages / scale * score)) if scale > SCALE_EPS else 0.0
        return min(temperature * float(np.exp(self.lr * step)), TEMPERATURE_MAX)


ExplorationRule = SigmaDecay | SigmaSchedule | SigmaGradient


def make_exploration_rule(
    sigma_mode: str, sigma_decay: float, sigma_schedule: float | str | Schedule | None, sigma_lr: float
) -> ExplorationRule:
    """The rule that ``sigma_mode`` names, with its own hyperparameter.

    :param sigma_mode: ``"decay"``, ``"schedule"``, ``"gradient"`` or ``"natural"``
    :param sigma_decay: the decay factor
    :param sigma_schedule: the schedule (required by ``"schedule"`` and used only there)
    :param sigma_lr: the step on log σ of the gradient rules
    """
    if (sigma_schedule is None) == (sigma_mode == "schedule"):
        raise ValueError(
            "sigma_schedule is the σ schedule of sigma_mode='schedule' and is used only there: "
            f"got sigma_mode={sigma_mode!r} with sigma_schedule={sigma_schedule!r}"
        )
    if sigma_mode == "decay":
        return SigmaDecay(sigma_decay)
    if sigma_mode == "schedule":
        assert sigma_schedule is not None
        return SigmaSchedule(sigma_schedule)
    return SigmaGradient(sigma_lr, natural=sigma_mode == "natural")

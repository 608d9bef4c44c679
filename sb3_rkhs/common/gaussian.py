"""The paper's loop for Gaussian policies N(c + h(s), diag σ²), whatever represents the mean h.

Every Gaussian controller of the paper's loop (the RKHS mean of PaperRKHSActorCritic, the kernel
networks of Para, Nat and ParaC) shares how the compatible critic, the gradient coefficients, the
step unit, the importance-sampling log-ratios and the σ update follow from the Gaussian form. A
subclass says only how h is represented and moved (:meth:`~GaussianActorCritic._gradient_direction`,
``_direction_values``, ``_stepped_policy``, ``_apply_step``).
"""

from abc import abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from sb3_rkhs.common.compatible import CompatibleActorCritic
from sb3_rkhs.common.critic import CriticFit, compatible_gram
from sb3_rkhs.common.policies import BaseGaussianPolicy
from sb3_rkhs.common.rollout import EpisodeBatch


def _take(array: np.ndarray, index: np.ndarray | None) -> np.ndarray:
    return array if index is None else array[index]


@dataclass
class GaussianCompatibleFactors:
    """The compatible kernel of a Gaussian policy on a batch: (state factor) ∘ (Z B Zᵀ) (+ E Eᵀ).

    :param noise: (N, m) standardised noise Z = (a − mean)/σ
    :param B: (m, m) action-correlation matrix (None: identity)
    :param state_features: (N, p) features whose Gram is the state factor, or None for the state
        kernel's block passed to :meth:`gram`
    :param extra_features: (N, q) features whose Gram is added as it is, or None
    :param added_state_features: (N, r) features whose Gram is added to the state factor (an additive
        linear kernel's), or None
    """

    noise: np.ndarray
    B: np.ndarray | None
    state_features: np.ndarray | None = None
    extra_features: np.ndarray | None = None
    added_state_features: np.ndarray | None = None

    def gram(self, rows: np.ndarray | None, cols: np.ndarray | None, state_gram: np.ndarray) -> np.ndarray:
        """The rows × cols block of the compatible Gram matrix (the whole square one for None, None)."""
        if self.state_features is None:
            state_factor = state_gram
        else:
            state_factor = _take(self.state_features, rows) @ _take(self.state_features, cols).T
        if self.added_state_features is not None:
            added = self.added_state_features
            state_factor = state_factor + _take(added, rows) @ _take(added, cols).T
        square = rows is None and cols is None
        gram = compatible_gram(
            state_factor, _take(self.noise, rows), self.B, None if square else _take(self.noise, cols)
        )
        if self.extra_features is not None:
            gram = gram + _take(self.extra_features, rows) @ _take(self.extra_features, cols).T
        return gram


class GaussianActorCritic(CompatibleActorCritic):
    """The paper's compatible actor-critic loop specialised to Gaussian policies N(c + h(s), diag σ²).

    - compatible critic: the Gram matrix of the features K(s, ·) Σ^{-1/2}(a − h(s)), built from the
      standardised noise (see :mod:`sb3_rkhs.common.critic`);
    - gradient coefficients: Â_t Σ⁻¹(a_t − h(s_t))/N (vanilla, paper eq. 12) or β_t Σ^{-1/2}(a_t − h(s_t))
      (natural: the critic's weights);
    - step unit: one action half-range of the largest change of the mean over the batch's states;
    - importance-sampling log-ratios: the mean moves linearly along a direction, so one evaluation
      of the direction on the batch serves every candidate step;
    - σ: the exploration rule's next σ (``sigma_mode``), floored at ``sigma_min`` half-ranges.
    """

    policy: BaseGaussianPolicy  # type: ignore[assignment]

    # ----------------------------------------------------------------- representation of the mean
    @abstractmethod
    def _direction_values(self, direction: Any, observations: np.ndarray) -> np.ndarray:
        """(N, m) change of the policy mean per unit step along ``direction``."""

    def _action_correlation(self) -> np.ndarray | None:
        """The (m, m) matrix B of the compatible kernel's action factor (None: identity)."""
        return None

    def _compatible_state_features(self, observations: np.ndarray) -> np.ndarray | None:
        """Features Φ whose Gram Φ Φᵀ is the compatible kernel's state factor (a parametric mean's),
        or None for the state kernel κ itself (an RKHS mean).

        :param observations: the batch's states
        """
        return None

    def _compatible_added_state_features(self, observations: np.ndarray) -> np.ndarray | None:
        """Features whose Gram adds to the compatible kernel's state factor (an additive linear
        kernel's, in an RKHS mean with a linear part), or None.

        :param observations: the batch's states
        """
        return None

    def _compatible_extra_features(self, batch: EpisodeBatch, noise: np.ndarray) -> np.ndarray | None:
        """Further compatible features added to the Gram as they are (ParaC's centre parameters), or None.

        :param batch: the iteration's episodes
        :param noise: (N, m) the standardised noise (a − mean)/σ of the batch
        """
        return None

    # ----------------------------------------------------------------- the loop's hooks
    def _compatible_factors(self, batch: EpisodeBatch) -> "GaussianCompatibleFactors":
        """The compatible kernel's factors on the batch, from the standardised noise (a − mean)/σ."""
        noise = self.policy.standardized_noise(batch.observations, batch.actions)
        return GaussianCompatibleFactors(
            noise,
            self._action_correlation(),
            self._compatible_state_features(batch.observations),
            self._compatible_extra_features(batch, noise),
            self._compatible_added_state_features(batch.observations),
        )

    def _score_coefficients(self, batch: EpisodeBatch, weights: np.ndarray) -> np.ndarray:
        """(N, m) per-step coefficients of the direction: weights_t Σ⁻¹(a_t − h(s_t)) (vanilla), or
        weights_t (a_t − h(s_t))/σ, the critic's compatible features (natural gradient)."""
        obs, actions = batch.observations, batch.actions
        if self.gradient == "natural":
            return weights[:, None] * self.policy.standardized_noise(obs, actions)
        return weights[:, None] * self.policy.score(obs, actions)

    def _step_scale(self, direction: Any, batch: EpisodeBatch) -> float:
        """Largest change of the mean over the batch's states per unit step, in action half-ranges."""
        deltas = self._direction_values(direction, batch.observations)
        return float(np.max(np.abs(deltas) / self.policy.action_half_range)) if deltas.size else 0.0

    def _candidate_log_ratios(self, batch: EpisodeBatch, direction: Any, steps: np.ndarray) -> np.ndarray:
        """(K, N) log-ratios of the stepped policies: the mean moves linearly along the direction, so
        all candidates come from one evaluation of it on the batch."""
        policy = self.policy
        means = policy.mean(batch.observations)
        deltas = self._direction_values(direction, batch.observations)
        current = policy.log_prob_from_mean(means, batch.actions)
        candidates = policy.log_prob_from_mean(means[None] + steps[:, None, None] * deltas[None], batch.actions)
        return candidates - current[None]

    def _update_exploration(self, batch: EpisodeBatch, fit: CriticFit) -> None:
        """σ ← the exploration rule's next σ, floored at ``sigma_min`` half-ranges."""
        policy = self.policy
        half = policy.action_half_range
        sigma = self._exploration.next_sigma(policy, batch, fit, self._current_progress_remaining)
        policy.sigma = np.maximum(sigma, self.sigma_min * half)
        self.logger.record("train/sigma_fraction", float(np.mean(policy.sigma / half)))

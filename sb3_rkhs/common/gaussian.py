"""The loop's layer for Gaussian policies N(c + h(s), diag σ²), whatever represents the mean h.

Every Gaussian controller (the RKHS mean of RKHSActorCritic, the kernel networks of Para, Nat and
ParaC) shares how the compatible critic, the gradient coefficients, the step unit, the
importance-sampling log-ratios and the σ update follow from the Gaussian form, and the trust-region
step rule: the natural regression of the clipped surrogate's gradient (:class:`NaturalRegression`),
the KL step length (:func:`kl_step`), PPO's clipping (:func:`clipped_weights`) and the Gaussian KL
(:func:`gaussian_kl`). A subclass says only how h is represented and moved
(:meth:`~GaussianKernelActorCritic._gradient_direction`, ``_direction_values``, ``_stepped_policy``,
``_apply_step``).
"""

from abc import abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import cho_factor, cho_solve

from sb3_rkhs.common.base import BaseKernelActorCritic
from sb3_rkhs.common.constants import SCALE_EPS
from sb3_rkhs.common.critic import CriticFit, compatible_gram
from sb3_rkhs.common.policies import BaseGaussianPolicy, gaussian_log_density
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.schedules import log_sigma_gradient

#: ``sigma_mode="gradient"`` and ``"natural"`` cap σ at this many action half-ranges (wider noise is
#: clipped by the box anyway)
SIGMA_MAX_FRACTION = 2.0

#: added to the diagonal of the trust region's normal equations, relative to 1 (they are scaled to O(1))
JITTER = 1e-10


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


@dataclass
class IncrementBasis:
    """The finite basis in which the trust-region steps move the mean on a batch.

    :param features: (N, p) Φ: the change of the mean at the batch's states per unit coefficient
        (the same for every action dimension)
    :param penalty: (p, p) R: a step's squared norm in the representation's geometry is tr(βᵀ R β)
    :param context: what the representation needs to turn coefficients into a direction
    """

    features: np.ndarray
    penalty: np.ndarray
    context: Any = None


class NaturalRegression:
    """The natural gradient of a Gaussian mean μ(s) = Φ(s) β in a finite basis, as a ridge regression.

    The Fisher information of the mean's coefficients is E[φφᵀ] ⊗ Σ⁻¹ and the gradient of
    E[w log π(a|s)] is E[φ ⊗ Σ⁻¹ w (a − μ)], so the natural gradient, with the ridge
    ``ridge`` · R ⊗ Σ⁻¹ on the Fisher, is (Φᵀ Φ / N + ridge R)⁻¹ Φᵀ [w (a − μ)] / N: Σ cancels, and
    one Cholesky factor serves every step on the batch. (It is also the least-squares fit of
    w_t Σ⁻¹(a_t − μ_t) by the compatible features φ ⊗ Σ^{-1/2}(a − μ) with the expectation over
    actions taken exactly: the compatible critic's weights.)

    :param features: (N, p) Φ at the batch's states
    :param penalty: (p, p) R, the basis' squared norm
    :param ridge: the ridge
    """

    def __init__(self, features: np.ndarray, penalty: np.ndarray, ridge: float) -> None:
        self.features = features
        gram = features.T @ features / features.shape[0] + ridge * penalty
        self._factor = cho_factor(gram + JITTER * np.eye(gram.shape[0]), lower=True, check_finite=False)

    def coefficients(self, weights: np.ndarray, residuals: np.ndarray) -> np.ndarray:
        """(p, m) natural-gradient coefficients of E[w log π]: the regression of w_t (a_t − μ_t).

        :param weights: (N,) per-sample weights w_t
        :param residuals: (N, m) a_t − μ(s_t)
        """
        targets = self.features.T @ (weights[:, None] * residuals) / self.features.shape[0]
        return cho_solve(self._factor, targets, check_finite=False)


def kl_step(delta: np.ndarray, sigma: np.ndarray, step_kl: float) -> float | None:
    """The step η along a change of the mean Δ whose KL is ``step_kl``: ½ η² E‖Δ / σ‖² = step_kl
    (exact for Gaussians with a fixed σ); None when Δ is zero.

    :param delta: (N, m) change of the mean per unit step at the batch's states
    :param sigma: (m,) the standard deviations
    :param step_kl: the KL of the step
    """
    spread = float(np.mean(np.sum((delta / sigma) ** 2, axis=1)))
    return float(np.sqrt(2.0 * step_kl / spread)) if spread > 0 else None


def clipped_weights(ratio: np.ndarray, advantages: np.ndarray, clip: float) -> tuple[np.ndarray, np.ndarray]:
    """PPO's clipped objective E[min(ρ Â, clip(ρ, 1 ± ε) Â)] differentiated in the policy: the weights
    ρ_t Â_t of ∇ log π, 0 for the samples whose ratio left [1 − ε, 1 + ε] in the direction of Â_t.

    :param ratio: (N,) importance weights π/π_old
    :param advantages: (N,) advantages
    :param clip: ε
    :return: the (N,) weights and the (N,) mask of the clipped samples
    """
    clipped = ((ratio > 1.0 + clip) & (advantages > 0)) | ((ratio < 1.0 - clip) & (advantages < 0))
    return np.where(clipped, 0.0, ratio * advantages), clipped


def gaussian_kl(mean_p: np.ndarray, log_sigma_p: np.ndarray, mean_q: np.ndarray, log_sigma_q: np.ndarray) -> float:
    """Mean over rows of KL(N(mean_p, diag σ_p²) ‖ N(mean_q, diag σ_q²)).

    :param mean_p: (N, m) means of the first Gaussians
    :param log_sigma_p: (m,) their log standard deviations
    :param mean_q: (N, m) means of the second
    :param log_sigma_q: (m,) theirs
    """
    var_p, var_q = np.exp(2.0 * log_sigma_p), np.exp(2.0 * log_sigma_q)
    per_dim = log_sigma_q - log_sigma_p + (var_p + (mean_p - mean_q) ** 2) / (2.0 * var_q) - 0.5
    return float(np.mean(np.sum(per_dim, axis=1)))


class GaussianKernelActorCritic(BaseKernelActorCritic):
    """The compatible actor-critic loop specialised to Gaussian policies N(c + h(s), diag σ²).

    - compatible critic: the Gram matrix of the features K(s, ·) Σ^{-1/2}(a − h(s)), built from the
      standardised noise (see :mod:`sb3_rkhs.common.critic`);
    - gradient coefficients: Â_t Σ⁻¹(a_t − h(s_t))/N (vanilla, paper eq. 12) or β_t Σ^{-1/2}(a_t − h(s_t))
      (natural: the critic's weights);
    - step unit: one action half-range of the largest change of the mean over the batch's states;
    - importance-sampling log-ratios: the mean moves linearly along a direction, so one evaluation
      of the direction on the batch serves every candidate step;
    - σ: decayed, scheduled, or moved by a likelihood-ratio step on log σ (``sigma_mode``).

    The parameters are those of :class:`~sb3_rkhs.common.base.BaseKernelActorCritic`.
    """

    policy: BaseGaussianPolicy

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

    # ----------------------------------------------------------------- trust region
    def _increment_basis(self, batch: EpisodeBatch) -> IncrementBasis:
        """The basis of the trust-region steps on this batch (representations that support them override it)."""
        raise NotImplementedError(f"{type(self).__name__} has no trust-region basis")

    def _increment_direction(self, basis: IncrementBasis, coefficients: np.ndarray) -> Any:
        """The direction whose change of the mean on the batch is ``basis.features @ coefficients``.

        :param basis: the batch's basis
        :param coefficients: (p, m) coefficients
        """
        raise NotImplementedError(f"{type(self).__name__} has no trust-region basis")

    def _trust_region_update(self, batch: EpisodeBatch, advantages: np.ndarray) -> Any:
        """Up to ``n_epochs`` natural steps of the mean (and of log σ, with ``sigma_mode="natural"``)
        on the batch, each of KL ``step_kl``, stopped before the KL from the batch's policy exceeds
        ``target_kl``; then the total step is applied to the representation.

        Each step ascends the clipped importance-weighted objective of PPO,
        E[min(ρ_t Â_t, clip(ρ_t, 1 ± ε) Â_t)], whose gradient in the mean at step t is
        ρ_t Â_t Σ⁻¹(a_t − μ_t) where the weight is not clipped and 0 where it is. Its natural
        gradient in the basis Φ (the Fisher matrix of the mean is E[φφᵀ] ⊗ Σ⁻¹) is the ridge
        regression (Φᵀ Φ / N + ridge · R)⁻¹ Φᵀ Y / N of the targets Y_t = w_t (a_t − μ_t), Σ
        cancelling; this is the compatible critic's least-squares solution with the expectation
        over actions taken exactly (Kakade 2001; Peters & Schaal 2008). The step η makes the KL
        between the Gaussians before and after it equal ``step_kl``: ½ η² E‖Δμ / σ‖² = step_kl.
        log σ takes the natural step ``sigma_lr`` · E[w (z² − 1)] / 2 (its Fisher information is 2).

        :param batch: the iteration's batch
        :param advantages: (N,) the advantages of its steps
        :return: the total step, as a direction of the representation
        """
        policy = self.policy
        obs, actions = batch.observations, batch.actions
        scaled = advantages
        if self.normalize_advantage:
            std = float(np.std(advantages))
            scaled = (advantages - np.mean(advantages)) / (std if std > SCALE_EPS else 1.0)
        basis = self._increment_basis(batch)
        phi = basis.features
        regression = NaturalRegression(phi, basis.penalty, self.grad_ridge)
        mean_old, log_sigma_old = policy.mean(obs), policy.log_sigma.copy()
        mean, log_sigma = mean_old.copy(), log_sigma_old.copy()
        log_prob_old = policy.log_prob_from_mean(mean_old, actions)
        half = policy.action_half_range
        log_sigma_bounds = np.log(self.sigma_min * half), np.log(SIGMA_MAX_FRACTION * half)
        clip = self.clip_range_schedule(self._current_progress_remaining)
        total = np.zeros((phi.shape[1], policy.action_dim))
        kl, epochs, clipped_fraction = 0.0, 0, 0.0
        for epoch in range(self.n_epochs):
            sigma = np.exp(log_sigma)
            z = (actions - mean) / sigma
            log_ratio = gaussian_log_density(z, log_sigma) - log_prob_old
            weights, clipped = clipped_weights(np.exp(log_ratio), scaled, clip)
            coefficients = regression.coefficients(weights, actions - mean)
            delta = phi @ coefficients
            eta = kl_step(delta, sigma, self.step_kl)
            if eta is None:
                break
            new_mean = mean + eta * delta
            new_log_sigma = log_sigma
            if self.sigma_mode == "natural":
                step = self.sigma_lr * np.mean(weights[:, None] * (z * z - 1.0), axis=0) / 2.0
                new_log_sigma = np.clip(log_sigma + step, *log_sigma_bounds)
            new_kl = gaussian_kl(mean_old, log_sigma_old, new_mean, new_log_sigma)
            if new_kl > self.target_kl and epoch > 0:
                break
            mean, log_sigma, kl = new_mean, new_log_sigma, new_kl
            total += eta * coefficients
            epochs += 1
            clipped_fraction = float(np.mean(clipped))
        direction = self._increment_direction(basis, total)
        self._apply_step(direction, 1.0, batch)
        if self.sigma_mode == "natural":
            policy.log_sigma = log_sigma
            self.logger.record("train/sigma", float(np.mean(policy.sigma / half)))
        self.logger.record("train/n_epochs", epochs)
        self.logger.record("train/approx_kl", kl)
        self.logger.record("train/clip_fraction", clipped_fraction)
        return direction

    def _update_exploration(self, batch: EpisodeBatch, fit: CriticFit) -> None:
        """σ ← decay, schedule, or a likelihood-ratio step on log σ; floored at ``sigma_min``."""
        policy = self.policy
        half = policy.action_half_range
        if self.sigma_mode == "decay":
            sigma = policy.sigma * self.sigma_decay
        elif self.sigma_mode == "schedule":
            assert self.sigma_schedule_fn is not None
            sigma = self.sigma_schedule_fn(self._current_progress_remaining) * half
        else:  # "gradient", or "natural" after a line-search step: the log σ gradient, over its Fisher 2
            noise = policy.standardized_noise(batch.observations, batch.actions)
            rate = self.sigma_lr / 2.0 if self.sigma_mode == "natural" else self.sigma_lr
            sigma = np.exp(policy.log_sigma + rate * log_sigma_gradient(noise, fit.advantages))
            sigma = np.minimum(sigma, SIGMA_MAX_FRACTION * half)
        policy.sigma = np.maximum(sigma, self.sigma_min * half)
        self.logger.record("train/sigma", float(np.mean(policy.sigma / half)))

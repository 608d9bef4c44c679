"""The trust-region learner: PPO's recipe with natural functional steps, for Gaussian kernel policies.

One iteration collects a batch of env steps (or whole episodes), estimates GAE(λ) advantages from a
kernel value function (:class:`~sb3_rkhs.common.advantages.GAEEstimator`), and takes up to
``n_epochs`` natural steps of the mean and of log σ on PPO's clipped surrogate, each of KL
``step_kl``, stopped at ``target_kl``. The pieces of a step are pure functions: the natural
regression (:class:`NaturalRegression`), the KL step length (:func:`kl_step`), PPO's clipping
(:func:`clipped_weights`) and the Gaussian KL (:func:`gaussian_kl`). A representation says in
which finite basis the steps move the mean on a batch (:meth:`TrustRegionActorCritic._increment_basis`)
and how the total step is applied to it.
"""

from abc import abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.type_aliases import Schedule

from sb3_rkhs.common.advantages import GAEEstimator, ValueTargets
from sb3_rkhs.common.base import BaseKernelActorCritic
from sb3_rkhs.common.collectors import EpisodeCollector, StepCollector
from sb3_rkhs.common.constants import SCALE_EPS
from sb3_rkhs.common.critic import KernelValueFunction
from sb3_rkhs.common.exploration import SIGMA_MAX_FRACTION
from sb3_rkhs.common.hyperparameters import BOOTSTRAP_TRUNCATED, GAMMA, N_EPISODES, SIGMA_MIN, Hyperparameter
from sb3_rkhs.common.policies import BaseGaussianPolicy, gaussian_log_density
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.schedules import as_schedule
from sb3_rkhs.common.validation import check_choice, check_int, check_positive, check_real

#: what the advantages can be divided by (see the ``advantage_scale`` hyperparameter)
ADVANTAGE_SCALES = ("batch", "running")

#: how long the mean's natural steps are (see the ``step_kl_scaling`` hyperparameter)
STEP_KL_SCALINGS = ("fixed", "advantage")

#: added to the diagonal of the trust region's normal equations, relative to 1 (they are scaled to O(1))
JITTER = 1e-10

#: the trust-region learner's hyperparameters
TRUST_REGION: tuple[Hyperparameter, ...] = (
    GAMMA,
    Hyperparameter(
        "n_steps",
        "auto",
        "env steps per env per batch, as PPO collects them: episodes cross batch boundaries, and a cut episode "
        'is bootstrapped with V; ``"auto"``: batches of about min(1024, max(256, budget // 40)) steps over all '
        "envs for a learn() call of ``budget`` steps, evened out to fill the budget, unless ``n_episodes`` is "
        "given",
        int | str | None,
    ),
    N_EPISODES.but(
        default=None,
        doc="whole episodes per batch instead of ``n_steps`` env steps (None: env steps)",
        annotation=int | None,
    ),
    Hyperparameter("gae_lambda", 0.95, "λ of GAE(λ)", float),
    Hyperparameter(
        "normalize_advantage",
        True,
        "centre the advantages on the batch's mean and divide them by their scale (see "
        "``advantage_scale``) before the steps",
        bool,
    ),
    Hyperparameter(
        "advantage_scale",
        "running",
        'what the advantages are divided by: ``"running"``, the root mean square of the standard deviations of '
        "every batch so far, or ``\"batch\"``, this batch's own (as PPO normalises). The mean's steps have a "
        'fixed KL (unless ``step_kl_scaling="advantage"``), so the scale sets σ\'s step alone: with '
        '``"running"`` a batch whose returns vary less than '
        "the earlier batches' (the action cost of a policy that has not reached the reward yet, or no longer "
        "does) moves σ less, which keeps exploring where a reward is rare",
        str,
        ("normalize_advantage", (True,)),
    ),
    Hyperparameter(
        "value_centres",
        1000,
        "the value function is kernel ridge regression on this many of the fitted states (those of the latest "
        "``value_batches`` batches; subset of regressors) plus a linear part",
        int,
    ),
    Hyperparameter("value_ridge", 1e-4, "ridge of the value function, relative to the standardised targets", float),
    Hyperparameter(
        "value_batches",
        2,
        "the value function is fitted on the λ-returns of this many of the latest batches, this one and the ones "
        "before it (their targets as computed then); 1: this batch's alone",
        int,
    ),
    Hyperparameter("n_epochs", 10, "the most natural steps per batch", int),
    Hyperparameter(
        "step_kl",
        0.005,
        "the KL of each natural step (mean over the batch's states of the KL between the policies before and after it)",
        float,
    ),
    Hyperparameter(
        "step_kl_scaling",
        "fixed",
        '``"fixed"``: every natural step of the mean has the KL ``step_kl``; ``"advantage"``: ``step_kl`` times '
        "the squared root mean square of the batch's scaled advantages, capped at 1, so that a batch whose "
        "advantages vary less than the running scale (a policy at the task's ceiling, whose returns differ by "
        "noise) moves the mean less, where a fixed KL moves it as far as ever in a direction that is mostly noise",
        str,
        ("advantage_scale", ("running",)),
    ),
    Hyperparameter(
        "target_kl", 0.02, "the trust region: the steps stop before the KL from the batch's policy exceeds it", float
    ),
    Hyperparameter(
        "clip_range",
        0.2,
        "the steps' objective ignores the samples whose importance weight left [1 − clip_range, 1 + clip_range] "
        "in the direction of their advantage (PPO's clipping); a float, or a schedule of the remaining progress",
        float | Schedule,
    ),
    Hyperparameter(
        "grad_ridge", 1e-2, "ridge of the natural-gradient regression, relative to its features' scale", float
    ),
    SIGMA_MIN,
    Hyperparameter(
        "sigma_lr", 0.2, "the natural step on log σ of each step, per unit of the objective's gradient", float
    ),
    BOOTSTRAP_TRUNCATED,
)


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


@dataclass(frozen=True)
class AdvantageMoments:
    """The running scale of the advantages: the root mean square of the batches' standard deviations.

    :param n_batches: the batches seen
    :param mean_variance: the mean of their variances
    """

    n_batches: int = 0
    mean_variance: float = 0.0

    def add(self, std: float) -> "AdvantageMoments":
        """The moments with one more batch, of standard deviation ``std``."""
        n = self.n_batches + 1
        return AdvantageMoments(n, self.mean_variance + (std * std - self.mean_variance) / n)

    @property
    def scale(self) -> float:
        """sqrt(mean_j std_j²) over the batches seen (0 before the first)."""
        return float(np.sqrt(self.mean_variance))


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


class TrustRegionActorCritic(BaseKernelActorCritic):
    """Batches of env steps, GAE(λ) from a kernel value function, natural steps of the mean and of
    log σ in a KL trust region (a learner for Gaussian policies; the representation moves the mean)."""

    policy: BaseGaussianPolicy

    gamma: float
    n_steps: int | str | None
    n_episodes: int | None
    gae_lambda: float
    normalize_advantage: bool
    advantage_scale: str
    value_centres: int
    value_ridge: float
    value_batches: int
    n_epochs: int
    step_kl: float
    step_kl_scaling: str
    target_kl: float
    clip_range: Any
    grad_ridge: float
    sigma_min: float
    sigma_lr: float
    bootstrap_truncated: bool

    def _init_state(self) -> None:
        """The value function fitted on the previous batches (GAE's V), the states and λ-returns it was
        fitted on (the next fit reuses them), and the running moments of the advantages' scale."""
        self._value_function: KernelValueFunction | None = None
        self._value_history: tuple[ValueTargets, ...] = ()
        self._advantage_moments = AdvantageMoments()

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        check_real("gamma", self.gamma, 0.0, 1.0, low_open=True)
        if self.n_steps == "auto" and self.n_episodes is not None:  # "auto", the default, gives way to n_episodes
            self.n_steps = None
        if (self.n_steps is None) == (self.n_episodes is None):
            raise ValueError(
                f"give either n_steps (env steps per env per batch) or n_episodes (whole episodes per batch), "
                f"got n_steps={self.n_steps!r} and n_episodes={self.n_episodes!r}"
            )
        check_int("n_epochs", self.n_epochs, 1)
        check_positive("step_kl", self.step_kl)
        check_positive("target_kl", self.target_kl)
        check_positive("grad_ridge", self.grad_ridge)
        check_positive("sigma_min", self.sigma_min, "a positive fraction of the action half-range")
        check_real("sigma_lr", self.sigma_lr, 0.0, expected="non-negative and finite")
        check_choice("advantage_scale", self.advantage_scale, ADVANTAGE_SCALES)
        check_choice("step_kl_scaling", self.step_kl_scaling, STEP_KL_SCALINGS)
        if self.step_kl_scaling == "advantage" and self.normalize_advantage is False:
            raise ValueError(
                "step_kl_scaling='advantage' scales the steps by the normalised advantages' size: it needs "
                "normalize_advantage=True"
            )
        for name in ("bootstrap_truncated", "normalize_advantage"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")

    def _build_parts(self) -> None:
        """The collector (env steps, or whole episodes), the GAE estimator and the clip-range schedule."""
        if self.n_steps is None:
            assert self.n_episodes is not None
            self._collector: EpisodeCollector | StepCollector = EpisodeCollector(self.n_episodes)
        else:
            self._collector = StepCollector(self.n_steps, self.bootstrap_truncated)
        self._estimator = GAEEstimator(
            self.gamma, self.gae_lambda, self.value_centres, self.value_ridge, self.bootstrap_truncated,
            self._collector.whole_episodes, self.value_batches,
        )  # fmt: skip
        self._clip_range = as_schedule(self.clip_range, "clip_range")
        if not self._clip_range(1.0) >= 0:  # 0 is accepted: rl_zoo3's enjoy loads models with clip_range 0
            raise ValueError(f"clip_range must be non-negative, got {self.clip_range!r}")

    def _value_function_of_policy(self) -> KernelValueFunction | None:
        return self._value_function

    def _update(self, batch: EpisodeBatch, callback: BaseCallback) -> bool:
        """GAE(λ) advantages, then the natural steps in the trust region (a pure update: no env step)."""
        self._prepare_policy(batch)
        assert self._rng is not None
        fit, self._value_function, self._value_history = self._estimator.fit(
            batch, self._value_function, self.policy.resolved_state_kernel(), self._rng, self._value_history
        )
        self.policy.value_function = self._value_function
        direction = self._trust_region_update(batch, self._scaled_advantages(fit.advantages))
        self._n_iterations += 1
        self._log_batch(batch, fit)
        self._log_update(direction)
        return True

    def _scaled_advantages(self, advantages: np.ndarray) -> np.ndarray:
        """The advantages centred on their mean and divided by their scale (the running moments are
        updated here), or as they are without ``normalize_advantage``.

        :param advantages: (N,) the batch's advantages
        """
        if not self.normalize_advantage:
            return advantages
        std = float(np.std(advantages))
        self._advantage_moments = self._advantage_moments.add(std)
        scale = self._advantage_moments.scale if self.advantage_scale == "running" else std
        self.logger.record("train/advantage_scale", scale)
        return (advantages - np.mean(advantages)) / (scale if scale > SCALE_EPS else 1.0)

    def _step_kl(self, advantages: np.ndarray) -> float:
        """The KL of each of this batch's natural steps of the mean: ``step_kl``, or with
        ``step_kl_scaling="advantage"`` ``step_kl`` · min(1, rms(Â))², Â the scaled advantages (centred,
        so their root mean square is their standard deviation).

        :param advantages: (N,) the advantages as the steps use them (centred and scaled)
        """
        if self.step_kl_scaling == "fixed" or self.advantage_scale != "running":
            return self.step_kl
        return self.step_kl * min(1.0, float(np.std(advantages))) ** 2

    # ----------------------------------------------------------------- the representation's hooks
    @abstractmethod
    def _increment_basis(self, batch: EpisodeBatch) -> IncrementBasis:
        """The finite basis in which the steps move the mean on this batch."""

    @abstractmethod
    def _increment_direction(self, basis: IncrementBasis, coefficients: np.ndarray) -> Any:
        """The direction whose change of the mean on the batch is ``basis.features @ coefficients``.

        :param basis: the batch's basis
        :param coefficients: (p, m) coefficients
        """

    @abstractmethod
    def _apply_step(self, direction: Any, step: float, batch: EpisodeBatch) -> None:
        """Move ``self.policy`` by ``step`` along ``direction`` (and keep it within its budget)."""

    @abstractmethod
    def _log_update(self, direction: Any) -> None:
        """Record the representation's ``train/*`` values (norms of the step and of the policy, ...)."""

    def _trust_region_update(self, batch: EpisodeBatch, advantages: np.ndarray) -> Any:
        """Up to ``n_epochs`` natural steps of the mean and of log σ on the batch, each of KL ``step_kl``
        (scaled by the advantages' size with ``step_kl_scaling="advantage"``, :meth:`_step_kl`),
        stopped before the KL from the batch's policy exceeds ``target_kl``; then the total step is
        applied to the representation.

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
        :param advantages: (N,) the advantages of its steps, as the steps use them (centred and scaled)
        :return: the total step, as a direction of the representation
        """
        policy = self.policy
        obs, actions = batch.observations, batch.actions
        basis = self._increment_basis(batch)
        phi = basis.features
        regression = NaturalRegression(phi, basis.penalty, self.grad_ridge)
        mean_old, log_sigma_old = policy.mean(obs), policy.log_sigma.copy()
        mean, log_sigma = mean_old.copy(), log_sigma_old.copy()
        log_prob_old = policy.log_prob_from_mean(mean_old, actions)
        half = policy.action_half_range
        log_sigma_bounds = np.log(self.sigma_min * half), np.log(SIGMA_MAX_FRACTION * half)
        clip = self._clip_range(self._current_progress_remaining)
        total = np.zeros((phi.shape[1], policy.action_dim))
        kl, epochs, clipped_fraction = 0.0, 0, 0.0
        step_kl = self._step_kl(advantages)
        for epoch in range(self.n_epochs):
            sigma = np.exp(log_sigma)
            z = (actions - mean) / sigma
            log_ratio = gaussian_log_density(z, log_sigma) - log_prob_old
            weights, clipped = clipped_weights(np.exp(log_ratio), advantages, clip)
            coefficients = regression.coefficients(weights, actions - mean)
            delta = phi @ coefficients
            eta = kl_step(delta, sigma, step_kl)
            if eta is None:
                break
            new_mean = mean + eta * delta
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
        policy.log_sigma = log_sigma
        self.logger.record("train/sigma_fraction", float(np.mean(policy.sigma / half)))
        self.logger.record("train/n_epochs", epochs)
        self.logger.record("train/approx_kl", kl)
        self.logger.record("train/step_kl", step_kl)
        self.logger.record("train/clip_fraction", clipped_fraction)
        return direction

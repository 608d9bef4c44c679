"""The paper's parametric comparators (§3.1, §3.3) in the shared compatible actor-critic loop.

- **Para** (:class:`ParametricActorCritic`): h(s) = Σ_i w_i κ(s, c_i) with n fixed centres and the
  Euclidean gradient in W, ∇_W J ≈ (1/N) Σ_t Â_t φ(s_t) (Σ⁻¹(a_t − h(s_t)))ᵀ.
- **Nat** (:class:`NaturalActorCritic`): the natural gradient F⁻¹∇ with the
  Fisher matrix of the Gaussian policy in θ, F = E_s[J(s)ᵀ Σ⁻¹ J(s)] (J the mean's Jacobian in θ),
  which for the weights alone is F = E[φφᵀ] ⊗ Σ⁻¹. E_s is the batch's empirical state
  distribution, E_a is exact. A ridge ``fisher_ridge`` × mean(diag F) is added before the Cholesky
  solve (relative, so it keeps its meaning as σ decays and Σ⁻¹ grows).
- **ParaC** (:class:`ParametricCentresActorCritic`): the centres move by
  their Euclidean gradient too, ∂h/∂c_i = w_i κ(s, c_i) Λ⁻¹(s − c_i) for the RBF (Λ = diag(b²));
  the compatible features then include the centre parameters' features, and the initial weights
  are random (``init_scale``), since with W = 0 the centre gradient vanishes; with centres from
  the first batch they start at 0 (see :meth:`ParametricActorCritic._setup_model`).

Everything else (rollouts, returns, baseline, compatible critic, step rules, σ rules, logging,
save/load) is the paper's loop, :class:`~sb3_rkhs.common.compatible.CompatibleActorCritic`.

The alternative natural gradient, the compatible critic's weights (Kakade 2001), is the loop's
``gradient="natural"``: with these features it is Σ_t β_t J(s_t)ᵀ Σ^{-1/2}(a_t − h(s_t)).
"""

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from scipy.linalg import cho_factor, cho_solve

from sb3_rkhs.common.gaussian import GaussianActorCritic
from sb3_rkhs.common.hyperparameters import Hyperparameter
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.validation import check_positive
from sb3_rkhs.comparators.parametric.policies import ParametricPolicy

FISHER_RIDGE = Hyperparameter(
    "fisher_ridge", 1e-2, "ridge of the Fisher matrix, relative to the mean of its diagonal", float
)

#: ParaC's default ``init_scale`` (initial weights' std in action half-ranges): with W = 0 the centre gradient vanishes
ADAPTED_INIT_SCALE = 0.1


@dataclass
class ParametricDirection:
    """A step direction in θ = (W, C).

    :param weights: (n, m) change of W per unit step
    :param centres: (n, d) change of C per unit step, or None when the centres are fixed
    """

    weights: np.ndarray
    centres: np.ndarray | None = None

    def vector(self) -> np.ndarray:
        """The direction as one vector in the policy's θ order (vec W, then vec C)."""
        parts = [self.weights.ravel()] + ([] if self.centres is None else [self.centres.ravel()])
        return np.concatenate(parts)


class ParametricActorCritic(GaussianActorCritic):
    """The paper's Para: compatible actor-critic with a parametric kernel-network mean and the Euclidean gradient.

    What the policy *is* goes in ``policy_kwargs`` (see
    :class:`~sb3_rkhs.comparators.parametric.policies.ParametricPolicy`): the number of centres
    ``n_centres`` (the parametric budget, which ``max_centres`` caps for the RKHS methods), their
    placement ``centres``, the initial weights' scale ``init_scale``, the kernel options (resolved
    by the same code as RKHSActorCritic's, so that the same options give the same κ) and
    ``sigma_init``. How it learns is the paper's loop, with the same samples per iteration and
    line-search grid as PaperRKHSActorCritic's (paper §4).
    """

    policy_aliases: ClassVar[dict[str, type]] = {"ParametricPolicy": ParametricPolicy}
    policy: ParametricPolicy

    #: take the natural gradient F⁻¹∇ instead of the Euclidean one (Nat)
    natural: ClassVar[bool] = False
    #: move the centres by their gradient too (ParaC)
    adapt_centres: ClassVar[bool] = False
    #: the Fisher matrix's ridge (a hyperparameter of the natural-gradient controller only)
    fisher_ridge: float

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        if self.natural and self.gradient == "natural":
            raise ValueError(
                "natural=True preconditions the vanilla gradient by F⁻¹; gradient='natural' uses the critic's "
                "compatible weights instead; choose one"
            )

    def _setup_model(self) -> None:
        """Build the policy; with centres from the first batch the weights start at zero.

        ParaC's weights start random (``init_scale`` 0.1 unless ``policy_kwargs`` gives one), since
        with W = 0 its centre gradient vanishes. But centres placed on the first batch's states
        (``centres="batch"``, or ``"auto"`` on an unbounded box) do not exist while that batch is
        collected, so it is collected with h = 0. Random initial weights put on them would make
        that batch off-policy for the first update (the critic, the gradient and the
        importance-sampled line search all take it as drawn from the new policy), and on the
        clustered states of one batch their sum is large: on the quadcopter ParaC's 0.1 half-range
        per weight gave a mean of up to 1.2 half-ranges at once, and one seed in five never
        recovered (0.01 return). ParaC's centre gradient, zero while W = 0, is live from the second
        iteration on, but it is proportional to W and so starts small: on the quadcopter the
        centres moved 0.00075 bandwidths in the first 12 iterations, and ParaC's curve there is
        close to Para's (5 of 5 seeds at 33.6-35.3).
        """
        super()._setup_model()
        given = self.policy_kwargs.get("init_scale")
        if self.policy.centre_mode == "batch":
            if given:
                raise ValueError(
                    f"init_scale={given} needs centres known before the first batch; with centres from the "
                    "first batch (centres='batch', or 'auto' on an unbounded observation box) that batch is collected "
                    "with h = 0 and the weights start at 0: leave init_scale out or give 0, or grid/lhs/array centres"
                )
            self.policy.weights = np.zeros_like(self.policy.weights)

    def _policy_constructor_kwargs(self) -> dict[str, Any]:
        """``policy_kwargs``, with ParaC's default ``init_scale`` when it adapts the centres and none is given."""
        kwargs = dict(self.policy_kwargs)
        if self.adapt_centres and kwargs.get("init_scale") is None:
            kwargs["init_scale"] = ADAPTED_INIT_SCALE
        return kwargs

    # ----------------------------------------------------------------- representation hooks
    def _compatible_state_features(self, observations: np.ndarray) -> np.ndarray:
        """Φ: the compatible features of W are φ(s) ⊗ Σ^{-1/2}(a − h(s)), whose Gram is (Φ Φᵀ) ∘ (Z Zᵀ)."""
        return self.policy.features(observations)

    def _compatible_extra_features(self, batch: EpisodeBatch, noise: np.ndarray) -> np.ndarray | None:
        """With adapted centres, the centre parameters' compatible features
        Ψ_C[t, (j, l)] = (z_t · w_j) ∂κ(s_t, c_j)/∂c_jl, whose Gram Ψ_C Ψ_Cᵀ adds to the weights'."""
        if not self.adapt_centres:
            return None
        obs = batch.observations
        features = np.einsum("tk,jk,tjl->tjl", noise, self.policy.weights, self.policy.centre_gradient(obs))
        return features.reshape(obs.shape[0], -1)

    def fisher_matrix(self, observations: np.ndarray) -> np.ndarray:
        """F = (1/N) Σ_t J(s_t)ᵀ Σ⁻¹ J(s_t), without the ridge (= E[φφᵀ] ⊗ Σ⁻¹ for the weights alone).

        :param observations: (N, d) states (the batch's empirical state distribution)
        """
        jac = self.policy.jacobian(observations, self.adapt_centres)
        return np.einsum("tkp,k,tkq->pq", jac, 1.0 / self.policy.sigma**2, jac) / observations.shape[0]

    def natural_direction(self, observations: np.ndarray, gradient: np.ndarray) -> np.ndarray:
        """(F + fisher_ridge · mean(diag F) · I)⁻¹ ∇, by a Cholesky solve.

        :param observations: (N, d) states of the Fisher matrix
        :param gradient: (P,) Euclidean gradient in θ order
        """
        fisher = self.fisher_matrix(observations)
        scale = float(np.mean(np.diag(fisher)))
        ridge = self.fisher_ridge * (scale if scale > 0 else 1.0)
        return cho_solve(cho_factor(fisher + ridge * np.eye(fisher.shape[0]), lower=True), gradient)

    def _gradient_direction(self, batch: EpisodeBatch, weights: np.ndarray) -> ParametricDirection:
        """Σ_t J(s_t)ᵀ c_t with c_t the loop's per-step coefficients (Â_t/N · Σ⁻¹(a_t − h(s_t)) for
        the vanilla gradient): Φᵀ C for W, Σ_t (c_t · w_j) ∂κ(s_t, c_j)/∂c_j for the centres.

        The vanilla centre gradient is then multiplied by the squared bandwidth of each state
        dimension: it is the gradient with the centres measured in bandwidth units (c = b ⊙ u, so
        that a step Δu moves c by b ⊙ Δu = b² ⊙ ∂/∂c). This is a positive diagonal preconditioner,
        so the direction still ascends; without it the Euclidean gradient mixes units, its centre
        part grows as 1/b² (MountainCar's velocity bandwidth is 0.014), and after the step
        normalisation the weights barely move (measured: ParaC did not learn MountainCar at all).
        The natural gradient needs no such choice: it is invariant to the parametrisation."""
        obs = batch.observations
        policy = self.policy
        coefs = self._score_coefficients(batch, weights)
        direction = ParametricDirection(policy.features(obs).T @ coefs)
        if self.adapt_centres:
            direction.centres = np.einsum("tk,jk,tjl->jl", coefs, policy.weights, policy.centre_gradient(obs))
            if not self.natural:
                direction.centres = direction.centres * policy.resolved_state_kernel().bandwidth ** 2
        if self.natural:
            direction = self._as_direction(self.natural_direction(obs, direction.vector()))
        return direction

    def _as_direction(self, vector: np.ndarray) -> ParametricDirection:
        """Split a θ-ordered vector into the weights' and the centres' parts."""
        n, m = self.policy.weights.shape
        centres = vector[n * m :].reshape(n, -1) if self.adapt_centres else None
        return ParametricDirection(vector[: n * m].reshape(n, m), centres)

    def _direction_values(self, direction: ParametricDirection, observations: np.ndarray) -> np.ndarray:
        """J(s) dθ: exact for the weights (h is linear in W), first order in the centres."""
        policy = self.policy
        values = policy.features(observations) @ direction.weights
        if direction.centres is not None:
            values = values + np.einsum(
                "tjl,jl,jk->tk", policy.centre_gradient(observations), direction.centres, policy.weights
            )
        return values

    def _stepped_policy(self, direction: ParametricDirection, step: float) -> ParametricPolicy:
        policy = self.policy
        assert policy.centres is not None  # placed at construction or from the first batch, before any step
        centres = policy.centres if direction.centres is None else policy.centres + step * direction.centres
        return policy.with_parameters(policy.weights + step * direction.weights, centres)

    def _apply_step(self, direction: ParametricDirection, step: float, batch: EpisodeBatch) -> None:
        stepped = self._stepped_policy(direction, step)
        self.policy.weights, self.policy.centres = stepped.weights, stepped.centres

    def _candidate_log_ratios(
        self, batch: EpisodeBatch, direction: ParametricDirection, steps: np.ndarray
    ) -> np.ndarray:
        """Exact log-ratios of every candidate: linear in the step for fixed centres (the loop's default),
        otherwise each candidate policy (moved centres included) is evaluated on the batch."""
        if direction.centres is None:
            return super()._candidate_log_ratios(batch, direction, steps)
        return self._log_ratios_by_evaluation(batch, direction, steps)

    def _log_update(self, direction: ParametricDirection) -> None:
        self.logger.record("train/grad_norm", float(np.linalg.norm(direction.vector())))
        self.logger.record("train/weight_norm", float(np.linalg.norm(self.policy.weights)))


class NaturalActorCritic(ParametricActorCritic):
    """The paper's Nat: :class:`ParametricActorCritic` with the natural gradient F⁻¹∇ (§3.3).

    F = E_s[J(s)ᵀ Σ⁻¹ J(s)] is the Fisher matrix of the Gaussian policy in the weights, with a ridge of
    ``fisher_ridge`` times the mean of its diagonal.
    """

    natural = True
    hyperparameters = (*ParametricActorCritic.hyperparameters, FISHER_RIDGE)
    fisher_ridge: float

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        check_positive("fisher_ridge", self.fisher_ridge)


class ParametricCentresActorCritic(ParametricActorCritic):
    """The paper's ParaC: :class:`ParametricActorCritic` that moves the centres by their gradient too (§3.1).

    Unless ``policy_kwargs`` says otherwise, the weights start random with ``init_scale=0.1`` (with
    W = 0 the centre gradient vanishes), except with centres from the first batch, where they start
    at 0 (see :meth:`ParametricActorCritic._setup_model`).
    """

    adapt_centres = True

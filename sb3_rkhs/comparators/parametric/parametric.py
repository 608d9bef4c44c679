"""The paper's parametric comparators (§3.1, §3.3) in the shared compatible actor-critic loop.

- **Para** (:class:`ParametricActorCritic`): h(s) = Σ_i w_i κ(s, c_i) with n fixed centres and the
  Euclidean gradient in W, ∇_W J ≈ (1/N) Σ_t Â_t φ(s_t) (Σ⁻¹(a_t − h(s_t)))ᵀ.
- **Nat** (``natural=True``, :class:`NaturalActorCritic`): the natural gradient F⁻¹∇ with the
  Fisher matrix of the Gaussian policy in θ, F = E_s[J(s)ᵀ Σ⁻¹ J(s)] (J the mean's Jacobian in θ),
  which for the weights alone is F = E[φφᵀ] ⊗ Σ⁻¹. E_s is the batch's empirical state
  distribution, E_a is exact. A ridge ``fisher_ridge`` × mean(diag F) is added before the Cholesky
  solve (relative, so it keeps its meaning as σ decays and Σ⁻¹ grows).
- **ParaC** (``adapt_centres=True``, :class:`ParametricCentresActorCritic`): the centres move by
  their Euclidean gradient too, ∂h/∂c_i = w_i κ(s, c_i) Λ⁻¹(s − c_i) for the RBF (Λ = diag(b²));
  the compatible features then include the centre parameters' features, and the initial weights
  are random (``init_scale``), since with W = 0 the centre gradient vanishes; with centres from
  the first batch they start at 0 (see :meth:`ParametricActorCritic._setup_model`).

Everything else (rollouts, returns, baseline, compatible critic, step-size selection, σ schedule,
logging, save/load) is :class:`~sb3_rkhs.common.base.BaseKernelActorCritic`'s.

The alternative natural gradient, the compatible critic's weights (Kakade 2001), is the loop's
``gradient="natural"``: with these features it is Σ_t β_t J(s_t)ᵀ Σ^{-1/2}(a_t − h(s_t)).
"""

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from stable_baselines3.common.type_aliases import GymEnv

from sb3_rkhs.common.base import BaseKernelActorCritic, check_int
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.comparators.parametric.policies import ParametricPolicy

#: policy arguments that ParametricActorCritic owns (they are constructor arguments, not policy_kwargs)
OWNED_POLICY_OPTIONS = ("n_centres", "centres", "init_scale")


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


class ParametricActorCritic(BaseKernelActorCritic):
    """Compatible actor-critic with a parametric kernel-network mean (the paper's Para, Nat and ParaC).

    Fairness with :class:`~sb3_rkhs.RKHSActorCritic` (paper §4): the kernel options are the
    policy's ``kernel``/``bandwidth``/``bandwidth_scale`` (resolved by the same code), ``n_centres``
    is the budget that ``max_centres`` caps for the RKHS methods, and the samples per iteration
    (``n_episodes``) and the line-search grid (``n_step_candidates``, ``step_size``) are the
    shared loop's arguments.

    :param policy: ``"ParametricPolicy"`` or the class; the kernel options go in ``policy_kwargs``
    :param env: the environment (Box observations and a bounded Box action space)
    :param n_centres: number n of centres
    :param centres: placement: ``"auto"``, ``"grid"``, ``"lhs"``, ``"batch"`` or an (n, d) array
        (see :mod:`sb3_rkhs.comparators.parametric.policies`)
    :param natural: take the natural gradient F⁻¹∇ (Nat) instead of the Euclidean one
    :param fisher_ridge: ridge of the Fisher matrix, relative to the mean of its diagonal
    :param adapt_centres: move the centres by their gradient too (ParaC)
    :param init_scale: std of the initial weights in action half-ranges, drawn from the seed; None
        gives 0.1 with ``adapt_centres`` and 0 (h = 0) without, and always 0 with centres from the
        first batch (a positive value is an error there)
    :param kwargs: the actor-critic loop's hyperparameters, see :class:`BaseKernelActorCritic`
    """

    policy_aliases: ClassVar[dict[str, type]] = {"ParametricPolicy": ParametricPolicy}
    policy: ParametricPolicy

    def __init__(
        self,
        policy: str | type[ParametricPolicy],
        env: GymEnv | str | None,
        n_centres: int = 100,
        centres: str | np.ndarray = "auto",
        natural: bool = False,
        fisher_ridge: float = 1e-2,
        adapt_centres: bool = False,
        init_scale: float | None = None,
        **kwargs: Any,
    ) -> None:
        self.n_centres = n_centres
        self.centres = centres
        self.natural = bool(natural)
        self.fisher_ridge = fisher_ridge
        self.adapt_centres = bool(adapt_centres)
        self.init_scale = init_scale
        super().__init__(policy, env, **kwargs)

    def _check_hyperparameters(self) -> None:
        super()._check_hyperparameters()
        check_int("n_centres", self.n_centres, 1)
        if not (isinstance(self.fisher_ridge, (int, float)) and np.isfinite(self.fisher_ridge) and self.fisher_ridge > 0):
            raise ValueError(f"fisher_ridge must be positive and finite, got {self.fisher_ridge}")
        if self.init_scale is not None and not (np.isfinite(self.init_scale) and self.init_scale >= 0):
            raise ValueError(f"init_scale must be a finite fraction >= 0 of the action half-range, got {self.init_scale}")
        if self.natural and self.gradient == "natural":
            raise ValueError(
                "natural=True preconditions the vanilla gradient by F⁻¹; gradient='natural' uses the critic's "
                "compatible weights instead; choose one"
            )
        owned = sorted(set(OWNED_POLICY_OPTIONS) & set(self.policy_kwargs or {}))
        if owned:
            raise ValueError(f"{owned} are arguments of {type(self).__name__}, not policy_kwargs")

    def _setup_model(self) -> None:
        """Build the policy; with centres from the first batch the weights start at zero.

        Centres placed on the first batch's states (``centres="batch"``, or ``"auto"`` on an
        unbounded box) do not exist while that batch is collected, so it is collected with h = 0.
        Random initial weights put on them would make that batch off-policy for the first update
        (the critic, the gradient and the importance-sampled line search all take it as drawn
        from the new policy), and on the clustered states of one batch their sum is large: on the
        quadcopter ParaC's default 0.1 half-range per weight gave a mean of up to 1.2 half-ranges
        at once, and one seed in five never recovered (0.01 return). ParaC's centre gradient,
        zero while W = 0, is live from the second iteration on, but it is proportional to W and
        so starts small: on the quadcopter the centres moved 0.00075 bandwidths in the first 12
        iterations, and ParaC's curve there is close to Para's (5 of 5 seeds at 33.6-35.3).
        """
        super()._setup_model()
        if self.policy.centre_mode == "batch":
            if self.init_scale:
                raise ValueError(
                    f"init_scale={self.init_scale} needs centres known before the first batch; with centres from the "
                    "first batch (centres='batch', or 'auto' on an unbounded observation box) that batch is collected "
                    "with h = 0 and the weights start at 0: pass init_scale=None or 0, or grid/lhs/array centres"
                )
            self.policy.weights = np.zeros_like(self.policy.weights)

    # ----------------------------------------------------------------- representation hooks
    def _policy_options(self) -> dict[str, Any]:
        init_scale = (0.1 if self.adapt_centres else 0.0) if self.init_scale is None else float(self.init_scale)
        return {"n_centres": int(self.n_centres), "centres": self.centres, "init_scale": init_scale}

    def _prepare_policy(self, batch: EpisodeBatch) -> None:
        self.policy.initialize(batch.observations, self._rng)

    def _state_gram(self, observations: np.ndarray, other: np.ndarray | None = None) -> np.ndarray:
        return self.policy.state_gram(observations, other)

    def _compatible_state_gram(self, observations: np.ndarray, state_gram: np.ndarray | None = None) -> np.ndarray:
        """Φ Φᵀ: the compatible features of W are φ(s) ⊗ Σ⁻¹(a − h(s))."""
        phi = self.policy.features(observations)
        return phi @ phi.T

    def _compatible_gram(self, batch: EpisodeBatch, state_gram: np.ndarray | None = None) -> np.ndarray:
        """Gram matrix of the compatible features J(s)ᵀ Σ^{-1/2}(a − h(s)) (whitened, as the loop's).

        The weights give (Φ Φᵀ) ∘ (Z Zᵀ); with adapted centres the features of C add
        Ψ_C Ψ_Cᵀ with Ψ_C[t, (j, l)] = (z_t · w_j) ∂κ(s_t, c_j)/∂c_jl.
        """
        gram = super()._compatible_gram(batch, state_gram)
        if self.adapt_centres:
            obs = batch.observations
            noise = self.policy.standardized_noise(obs, batch.actions)
            features = np.einsum("tk,jk,tjl->tjl", noise, self.policy.weights, self.policy.centre_gradient(obs))
            features = features.reshape(obs.shape[0], -1)
            gram = gram + features @ features.T
        return gram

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
        coefs = self._gaussian_coefficients(batch, weights)
        direction = ParametricDirection(policy.features(obs).T @ coefs)
        if self.adapt_centres:
            direction.centres = np.einsum("tk,jk,tjl->jl", coefs, policy.weights, policy.centre_gradient(obs))
            if not self.natural:
                direction.centres = direction.centres * policy.kernel.bandwidth**2
        if self.natural:
            direction = self._as_direction(self.natural_direction(obs, direction.vector()))
        return direction

    def _as_direction(self, vector: np.ndarray) -> ParametricDirection:
        """Split a θ-ordered vector into the weights' and the centres' parts."""
        n, m = self.policy.weights.shape
        centres = vector[n * m:].reshape(n, -1) if self.adapt_centres else None
        return ParametricDirection(vector[: n * m].reshape(n, m), centres)

    def _direction_values(self, direction: ParametricDirection, observations: np.ndarray) -> np.ndarray:
        """J(s) dθ: exact for the weights (h is linear in W), first order in the centres."""
        policy = self.policy
        values = policy.features(observations) @ direction.weights
        if direction.centres is not None:
            values = values + np.einsum("tjl,jl,jk->tk", policy.centre_gradient(observations), direction.centres, policy.weights)
        return values

    def _direction_norm(self, direction: ParametricDirection) -> float:
        return float(np.linalg.norm(direction.vector()))

    def _stepped_policy(self, direction: ParametricDirection, step: float) -> ParametricPolicy:
        policy = self.policy
        centres = policy.centres if direction.centres is None else policy.centres + step * direction.centres
        return policy.with_parameters(policy.weights + step * direction.weights, centres)

    def _apply_step(self, direction: ParametricDirection, step: float, batch: EpisodeBatch) -> None:
        stepped = self._stepped_policy(direction, step)
        self.policy.weights, self.policy.centres = stepped.weights, stepped.centres

    def _candidate_log_ratios(self, batch: EpisodeBatch, direction: ParametricDirection, steps: np.ndarray) -> np.ndarray:
        """Exact log-ratios of every candidate: linear in the step for fixed centres (the loop's default),
        otherwise each candidate policy (moved centres included) is evaluated on the batch."""
        if direction.centres is None:
            return super()._candidate_log_ratios(batch, direction, steps)
        obs, actions = batch.observations, batch.actions
        current = self.policy.log_prob(obs, actions)
        return np.stack([self._stepped_policy(direction, float(step)).log_prob(obs, actions) for step in steps]) - current

    def _log_representation(self) -> None:
        self.logger.record("train/weight_norm", float(np.linalg.norm(self.policy.weights)))


class NaturalActorCritic(ParametricActorCritic):
    """The paper's Nat: :class:`ParametricActorCritic` with ``natural=True`` by default (F⁻¹∇, §3.3).

    :param policy: ``"ParametricPolicy"`` or the class
    :param env: the environment
    :param natural: take the natural gradient (the default here)
    :param kwargs: the arguments of :class:`ParametricActorCritic`
    """

    def __init__(self, policy: str | type[ParametricPolicy], env: GymEnv | str | None, natural: bool = True, **kwargs: Any) -> None:
        super().__init__(policy, env, natural=natural, **kwargs)


class ParametricCentresActorCritic(ParametricActorCritic):
    """The paper's ParaC: :class:`ParametricActorCritic` with ``adapt_centres=True`` by default (§3.1).

    :param policy: ``"ParametricPolicy"`` or the class
    :param env: the environment
    :param adapt_centres: move the centres by their gradient too (the default here)
    :param kwargs: the arguments of :class:`ParametricActorCritic`
    """

    def __init__(self, policy: str | type[ParametricPolicy], env: GymEnv | str | None, adapt_centres: bool = True, **kwargs: Any) -> None:
        super().__init__(policy, env, adapt_centres=adapt_centres, **kwargs)

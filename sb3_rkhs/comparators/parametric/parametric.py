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
import torch as th
from scipy.linalg import cho_factor, cho_solve
from stable_baselines3.common.type_aliases import GymEnv, Schedule

from sb3_rkhs.common.gaussian import GaussianKernelActorCritic, IncrementBasis
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.validation import check_positive
from sb3_rkhs.comparators.parametric.policies import ParametricPolicy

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


class ParametricActorCritic(GaussianKernelActorCritic):
    """Compatible actor-critic with a parametric kernel-network mean (the paper's Para, Nat and ParaC).

    What the policy *is* goes in ``policy_kwargs`` (see
    :class:`~sb3_rkhs.comparators.parametric.policies.ParametricPolicy`): the number of centres
    ``n_centres`` (the parametric budget, which ``max_centres`` caps for the RKHS methods), their
    placement ``centres``, the initial weights' scale ``init_scale``, the kernel options (resolved
    by the same code as RKHSActorCritic's, so that the same options give the same κ) and
    ``sigma_init``. How it learns is this constructor's: the shared loop's arguments (the same
    samples per iteration and line-search grid as RKHSActorCritic's, paper §4) and the three below.

    :param policy: ``"ParametricPolicy"`` or the class
    :param env: the environment (Box observations and a bounded Box action space)
    :param gamma: discount factor γ in (0, 1]
    :param n_steps: env steps per env per batch, as PPO collects them (episodes cross batches, a cut
        one is bootstrapped with V); ``"auto"``: batches of about
        min(1024, max(256, budget // 40)) steps over all envs for a learn() call of ``budget``
        steps, evened out to fill the budget; None: batches of n_episodes whole episodes
    :param n_episodes: whole episodes collected per iteration
    :param advantage: ``"gae"`` (GAE(λ) from a kernel value function fitted on its own) or
        ``"returns"`` (the paper's returns-to-go, regressed jointly by the kernel baseline and the
        compatible critic)
    :param gae_lambda: λ of GAE(λ)
    :param normalize_advantage: scale the advantages to zero mean and unit variance over the batch
        before the trust-region steps
    :param value_centres: the GAE value function is kernel ridge regression on this many of the
        batch's states (subset of regressors) plus a linear part
    :param value_ridge: ridge of the GAE value function's kernel regression, relative to the standardised targets
    :param step_size: ``"importance"``, ``"line_search"`` or a fixed step in action half-ranges
    :param n_epochs: the most natural steps per batch with ``step_size="trust_region"``
    :param step_kl: the KL of each natural step of the trust region (mean over the batch's states)
    :param target_kl: the trust region: the natural steps stop before the KL from the batch's policy exceeds it
    :param clip_range: the trust-region steps ignore the samples whose importance weight left [1 −
        clip_range, 1 + clip_range] in the direction of their advantage (PPO's clipping)
    :param grad_ridge: ridge of the natural-gradient regression of the trust-region steps, relative
        to its features' scale
    :param n_step_candidates: size of the line-search grid
    :param line_search_episodes: episodes per candidate with ``step_size="line_search"``
    :param line_search_deterministic: score rollout candidates with their mean action (True) or by sampling
    :param min_ess_fraction: ESS floor of the importance line search, as a fraction of the episodes
    :param sigma_mode: ``"decay"``, ``"schedule"`` or ``"gradient"``
    :param sigma_schedule: σ schedule of ``sigma_mode="schedule"``
    :param sigma_decay: multiplicative σ decay per iteration
    :param sigma_min: floor of σ as a fraction of the half-range
    :param sigma_lr: step on log σ in ``"gradient"`` mode
    :param baseline: ``"kernel"``, ``"constant"`` or ``"none"``
    :param critic: ``"ridge"`` or ``"kmp"``
    :param critic_ridge: ridge of the critic fit
    :param critic_max_centres: budget of points of the KMP critic
    :param critic_max_points: the critic is fitted on at most this many of the batch's steps (a subset
        drawn without replacement beyond it), so that its Gram matrices stay bounded
    :param gradient: ``"vanilla"`` or ``"natural"`` (the compatible critic's weights)
    :param bootstrap_truncated: bootstrap returns with V where an episode is truncated
    :param natural: take the natural gradient F⁻¹∇ (Nat) instead of the Euclidean one
    :param fisher_ridge: ridge of the Fisher matrix, relative to the mean of its diagonal
    :param adapt_centres: move the centres by their gradient too (ParaC); unless ``policy_kwargs``
        says otherwise, the weights then start random with ``init_scale=0.1`` (with W = 0 the
        centre gradient vanishes), except with centres from the first batch, where they start at 0
        (see :meth:`_setup_model`)
    :param n_threads: BLAS threads used during ``learn``
    :param policy_kwargs: keyword arguments of :class:`~sb3_rkhs.comparators.parametric.policies.ParametricPolicy`
    :param stats_window_size: window of episodes for ``rollout/ep_rew_mean``
    :param tensorboard_log: TensorBoard log folder
    :param seed: random seed
    :param verbose: 0 none, 1 training information, 2 debug
    :param device: torch device (unused by the numerics)
    :param _init_setup_model: whether to build the policy at construction

    The loop's parameters are documented in full in :class:`~sb3_rkhs.common.base.BaseKernelActorCritic`.
    """

    policy_aliases: ClassVar[dict[str, type]] = {"ParametricPolicy": ParametricPolicy}
    policy: ParametricPolicy

    def __init__(
        self,
        policy: str | type[ParametricPolicy],
        env: GymEnv | str | None,
        gamma: float = 0.99,
        n_steps: int | str | None = None,
        n_episodes: int | None = 10,
        advantage: str = "returns",
        gae_lambda: float = 0.95,
        normalize_advantage: bool = True,
        value_centres: int = 300,
        value_ridge: float = 1e-3,
        step_size: str | float | Schedule = "importance",
        n_epochs: int = 10,
        step_kl: float = 0.01,
        target_kl: float = 0.05,
        clip_range: float | Schedule = 0.2,
        grad_ridge: float = 1e-3,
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
        natural: bool = False,
        fisher_ridge: float = 1e-2,
        adapt_centres: bool = False,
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
            n_steps=n_steps,
            n_episodes=n_episodes,
            advantage=advantage,
            gae_lambda=gae_lambda,
            normalize_advantage=normalize_advantage,
            value_centres=value_centres,
            value_ridge=value_ridge,
            step_size=step_size,
            n_epochs=n_epochs,
            step_kl=step_kl,
            target_kl=target_kl,
            clip_range=clip_range,
            grad_ridge=grad_ridge,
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
        self.natural = natural
        self.fisher_ridge = fisher_ridge
        self.adapt_centres = adapt_centres
        if _init_setup_model:
            self._setup_model()

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        for name in ("natural", "adapt_centres"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        check_positive("fisher_ridge", self.fisher_ridge)
        if self.step_size == "trust_region" and self.adapt_centres:
            raise ValueError("the trust region moves the weights of fixed centres: it cannot adapt the centres (ParaC)")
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

    def _increment_basis(self, batch: EpisodeBatch) -> IncrementBasis:
        """The trust region moves the weights W: Φ = κ(S, C), with the Euclidean penalty (R = I)."""
        features = self.policy.features(batch.observations)
        return IncrementBasis(features, np.eye(features.shape[1]))

    def _increment_direction(self, basis: IncrementBasis, coefficients: np.ndarray) -> ParametricDirection:
        return ParametricDirection(coefficients)

    def _log_update(self, direction: ParametricDirection) -> None:
        self.logger.record("train/grad_norm", float(np.linalg.norm(direction.vector())))
        self.logger.record("train/weight_norm", float(np.linalg.norm(self.policy.weights)))


class NaturalActorCritic(ParametricActorCritic):
    """The paper's Nat: :class:`ParametricActorCritic` with ``natural=True`` by default (F⁻¹∇, §3.3).

    The parameters are :class:`ParametricActorCritic`'s, with ``natural=True``.
    """

    def __init__(
        self,
        policy: str | type[ParametricPolicy],
        env: GymEnv | str | None,
        gamma: float = 0.99,
        n_steps: int | str | None = None,
        n_episodes: int | None = 10,
        advantage: str = "returns",
        gae_lambda: float = 0.95,
        normalize_advantage: bool = True,
        value_centres: int = 300,
        value_ridge: float = 1e-3,
        step_size: str | float | Schedule = "importance",
        n_epochs: int = 10,
        step_kl: float = 0.01,
        target_kl: float = 0.05,
        clip_range: float | Schedule = 0.2,
        grad_ridge: float = 1e-3,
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
        natural: bool = True,
        fisher_ridge: float = 1e-2,
        adapt_centres: bool = False,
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
            n_steps=n_steps,
            n_episodes=n_episodes,
            advantage=advantage,
            gae_lambda=gae_lambda,
            normalize_advantage=normalize_advantage,
            value_centres=value_centres,
            value_ridge=value_ridge,
            step_size=step_size,
            n_epochs=n_epochs,
            step_kl=step_kl,
            target_kl=target_kl,
            clip_range=clip_range,
            grad_ridge=grad_ridge,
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
            natural=natural,
            fisher_ridge=fisher_ridge,
            adapt_centres=adapt_centres,
            n_threads=n_threads,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            seed=seed,
            verbose=verbose,
            device=device,
            _init_setup_model=_init_setup_model,
        )


class ParametricCentresActorCritic(ParametricActorCritic):
    """The paper's ParaC: :class:`ParametricActorCritic` with ``adapt_centres=True`` by default (§3.1).

    The parameters are :class:`ParametricActorCritic`'s, with ``adapt_centres=True``.
    """

    def __init__(
        self,
        policy: str | type[ParametricPolicy],
        env: GymEnv | str | None,
        gamma: float = 0.99,
        n_steps: int | str | None = None,
        n_episodes: int | None = 10,
        advantage: str = "returns",
        gae_lambda: float = 0.95,
        normalize_advantage: bool = True,
        value_centres: int = 300,
        value_ridge: float = 1e-3,
        step_size: str | float | Schedule = "importance",
        n_epochs: int = 10,
        step_kl: float = 0.01,
        target_kl: float = 0.05,
        clip_range: float | Schedule = 0.2,
        grad_ridge: float = 1e-3,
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
        natural: bool = False,
        fisher_ridge: float = 1e-2,
        adapt_centres: bool = True,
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
            n_steps=n_steps,
            n_episodes=n_episodes,
            advantage=advantage,
            gae_lambda=gae_lambda,
            normalize_advantage=normalize_advantage,
            value_centres=value_centres,
            value_ridge=value_ridge,
            step_size=step_size,
            n_epochs=n_epochs,
            step_kl=step_kl,
            target_kl=target_kl,
            clip_range=clip_range,
            grad_ridge=grad_ridge,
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
            natural=natural,
            fisher_ridge=fisher_ridge,
            adapt_centres=adapt_centres,
            n_threads=n_threads,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            seed=seed,
            verbose=verbose,
            device=device,
            _init_setup_model=_init_setup_model,
        )

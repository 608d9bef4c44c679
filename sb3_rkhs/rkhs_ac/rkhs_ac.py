"""RKHSActorCritic: a Gaussian policy whose mean is a vector-valued RKHS function, learnt like PPO by
natural functional steps in a KL trust region."""

import warnings
from typing import Any, ClassVar

import numpy as np
from scipy.linalg import block_diag

from sb3_rkhs.common.hyperparameters import (
    KMP_MAX_CANDIDATES,
    KMP_MAX_POINTS,
    MAX_CENTRES,
    N_THREADS,
    PLOT_INTERVAL,
    TOLERANCE,
    Hyperparameter,
)
from sb3_rkhs.common.rkhs_mean import RKHSDirection, RKHSMeanMixin
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.sparsification import KernelSparsification
from sb3_rkhs.common.trust_region import TRUST_REGION, IncrementBasis, TrustRegionActorCritic
from sb3_rkhs.common.validation import check_choice, check_int, check_memory, check_positive, check_real
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.matching_pursuit import backward_elimination, subsample
from sb3_rkhs.rkhs_ac.policies import RKHSPolicy

#: how the trust region brings the expansion back to ``max_centres`` centres
COMPRESSIONS = ("backward", "kmp")

#: (N, p) arrays a trust-region batch holds at once in its basis of p functions: the features Φ, the
#: kernel block they are built from, and the per-step regression targets
BASIS_ARRAYS = 3

#: Deprecated: the paper's Algorithm 1 is :class:`~sb3_rkhs.PaperRKHSActorCritic`, whose defaults these
#: are. ``RKHSActorCritic("RKHSPolicy", env, **PAPER_SETTINGS)`` still builds it, with a FutureWarning.
PAPER_SETTINGS: dict[str, Any] = {
    "n_steps": None,
    "n_episodes": 10,
    "advantage": "returns",
    "step_size": "importance",
    "gradient": "vanilla",
    "sigma_mode": "decay",
    "sigma_decay": 0.93,
    "sigma_lr": 0.1,
    "max_centres": 100,
    "tolerance": 1e-4,
    "policy_kwargs": {"bandwidth": "range", "linear": False, "sigma_init": 0.5},
}

#: the arguments that made RKHSActorCritic run the paper's loop before it had a class of its own,
#: with the values that the paper's class has no argument for (they are its only setting)
_PAPER_LOOP_ONLY = {"advantage": "returns", "n_steps": None}

RKHS_TRUST_REGION: tuple[Hyperparameter, ...] = (
    MAX_CENTRES.but(default=400),
    Hyperparameter(
        "grad_centres",
        100,
        "the steps move the mean in the span of the expansion's centres, this many of the batch's states and the "
        "linear part",
        int,
    ),
    Hyperparameter(
        "compression",
        "backward",
        'how the expansion is brought back to ``max_centres`` centres: ``"backward"`` (backward elimination, the '
        'reverse greedy of matching pursuit) or ``"kmp"`` (matching pursuit, as the paper\'s steps)',
        str,
    ),
    Hyperparameter(
        "compression_ridge",
        1e-5,
        "ridge of the backward elimination's least squares, per fitting point",
        float,
        ("compression", ("backward",)),
    ),
    TOLERANCE.but(default=0.0, used_with=("compression", ("kmp",))),
    KMP_MAX_CANDIDATES.but(used_with=("compression", ("kmp",))),
    Hyperparameter(
        "drift_tolerance",
        0.25,
        'the state statistics of the linear part and the ``"std"`` bandwidth are refreshed (and the mean '
        "refitted) once a standard deviation changed by a factor e^drift_tolerance or a mean moved by "
        "drift_tolerance standard deviations",
        float,
    ),
    KMP_MAX_POINTS,
    PLOT_INTERVAL,
    N_THREADS,
)


def _add_on_dictionary(function: KernelExpansion, step: KernelExpansion, eta: float) -> KernelExpansion:
    """f + η g, with g's leading centres f's own (the trust region's basis) merged into f's coefficients."""
    n = function.n_centres
    if step.n_centres >= n and np.array_equal(step.centres[:n], function.centres):
        coefs = eta * step.coefs
        coefs[:n] += function.coefs
        return KernelExpansion(function.kernel, step.centres, coefs)
    return function + eta * step


class RKHSActorCritic(RKHSMeanMixin, KernelSparsification, TrustRegionActorCritic):
    """A Gaussian policy N(c + h(s), diag σ²) with h in a vector-valued RKHS, learnt like PPO.

    h(s) = Σ_i κ(c_i, s) B α_i + Wᵀ f(s): a kernel expansion on at most ``max_centres`` centres
    plus a linear part (see :class:`~sb3_rkhs.rkhs_ac.policies.RKHSPolicy`, whose options go in
    ``policy_kwargs``: ``kernel``, ``bandwidth``, ``bandwidth_scale``, ``B``, ``linear``,
    ``sigma_init``). Each iteration:

    1. collects ``n_steps`` env steps per env (episodes cross batches, as in PPO);
    2. estimates GAE(λ) advantages from a kernel value function fitted on the λ-returns of the
       latest ``value_batches`` batches, and divides them by the running scale of every batch's
       advantages so far (``advantage_scale``);
    3. takes up to ``n_epochs`` natural functional steps of PPO's clipped surrogate in the span of
       the current centres, ``grad_centres`` of the batch's states and the linear part, each of
       mean KL ``step_kl``, stopped at ``target_kl``; σ takes its own natural step on log σ;
    4. brings the expansion back to ``max_centres`` centres (backward elimination by default).

    The paper's Algorithm 1 (line-search steps, KMP sparsification of the functional gradient) is
    :class:`~sb3_rkhs.PaperRKHSActorCritic`.
    """

    policy_aliases: ClassVar[dict[str, type]] = {"RKHSPolicy": RKHSPolicy}
    policy: RKHSPolicy
    hyperparameters = (*TRUST_REGION, *RKHS_TRUST_REGION)

    grad_centres: int
    compression: str
    compression_ridge: float
    drift_tolerance: float

    def __new__(cls, *args: Any, **kwargs: Any) -> Any:
        """Build :class:`~sb3_rkhs.PaperRKHSActorCritic`, with a FutureWarning, for the arguments that
        made this class run the paper's loop before the paper's learner had a class of its own."""
        if cls is RKHSActorCritic and _runs_the_paper_loop(kwargs):
            from sb3_rkhs.paper_rkhs_ac import PaperRKHSActorCritic

            warnings.warn(
                "RKHSActorCritic with the paper's loop (step_size='importance', advantage='returns', "
                "PAPER_SETTINGS, ...) is deprecated: the paper's Algorithm 1 is PaperRKHSActorCritic, built here "
                "instead; use it directly (its defaults are PAPER_SETTINGS)",
                FutureWarning,
                stacklevel=2,
            )
            # the paper's class has no argument for the values that were its only setting
            paper = {k: v for k, v in kwargs.items() if not (k in _PAPER_LOOP_ONLY and v == _PAPER_LOOP_ONLY[k])}
            return PaperRKHSActorCritic(*args, **paper)
        return super().__new__(cls, *args, **kwargs)

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        check_int("max_centres", self.max_centres, 1)
        check_int("kmp_max_points", self.kmp_max_points, 1)
        check_int("kmp_max_candidates", self.kmp_max_candidates, 1)
        check_real("tolerance", self.tolerance, 0.0, 1.0, high_open=True, expected="a relative KMP tolerance in [0, 1)")
        check_int("grad_centres", self.grad_centres, 1)
        check_choice("compression", self.compression, COMPRESSIONS)
        check_real("compression_ridge", self.compression_ridge, 0.0, expected="a finite number >= 0")
        check_positive("drift_tolerance", self.drift_tolerance)

    # ----------------------------------------------------------------- the trust region's hooks
    def _apply_step(self, direction: RKHSDirection, step: float, batch: EpisodeBatch) -> None:
        """h ← h + η ĝ exactly (the step's centres are the expansion's and new ones); the expansion is
        compressed only once it exceeds ``max_centres`` or the state statistics drifted."""
        policy = self.policy
        if direction.linear is not None:
            policy.linear_weights = policy.linear_weights + step * direction.linear
        policy.expansion = _add_on_dictionary(policy.function, direction.expansion, step)
        policy.observe(batch.observations)
        drifted = policy.statistics_drift() > self.drift_tolerance
        if policy.n_centres > self.max_centres or drifted:
            self._compress(batch, drifted)

    def _compress(self, batch: EpisodeBatch, refresh: bool) -> None:
        """Bring the expansion back to ``max_centres`` centres, after refreshing the state statistics.

        With the ``"std"`` bandwidth the refresh changes the kernel, so the expansion as it was (on
        the old kernel) is refitted on the new one. The fit is on the expansion's centres and the
        batch's states (at most ``kmp_max_points``), with centres among the expansion's, by
        ``compression``: backward elimination or matching pursuit.

        :param batch: the iteration's batch
        :param refresh: take the running state statistics first (they drifted)
        """
        policy = self.policy
        assert self._rng is not None
        points = np.concatenate([policy.function.centres, batch.observations])
        points = points[subsample(points.shape[0], self.kmp_max_points, self._rng)]
        previous = (policy.refresh_statistics(points) if refresh else None) or policy.function
        kernel = policy.function.kernel
        budget = min(self.max_centres, previous.n_centres)
        if self.compression == "kmp":
            policy.expansion = self._sparsify(
                kernel, points, previous(points), previous.centres, budget, self.tolerance
            )
            return
        result = backward_elimination(
            kernel(points, previous.centres), previous(points), budget, self.compression_ridge
        )
        policy.expansion = KernelExpansion(kernel, previous.centres[result.indices], result.coefs @ kernel.B_pinv)

    def _increment_basis(self, batch: EpisodeBatch) -> IncrementBasis:
        """The expansion's centres and ``grad_centres`` new ones drawn from the batch's states, C:
        Φ = [κ(S, C), f(S)], with the RKHS penalty R = diag(κ(C, C), I) (the kernel part's norm,
        exactly for B = I). The steps can then reshape the current expansion as well as add to it."""
        assert self._rng is not None
        obs = batch.observations
        centres = np.concatenate(
            [self.policy.function.centres, obs[subsample(obs.shape[0], self.grad_centres, self._rng)]]
        )
        kernel = self.policy.function.kernel
        width = centres.shape[0] + (self.policy.linear_features(obs[:1]).shape[1] if self.policy.linear else 0)
        check_memory("max_centres + grad_centres", width, BASIS_ARRAYS, obs.shape[0], width)
        features, penalty = kernel(obs, centres), kernel(centres)
        if self.policy.linear:
            linear = self.policy.linear_features(obs)
            features = np.hstack([features, linear])
            penalty = block_diag(penalty, np.eye(linear.shape[1]))
        return IncrementBasis(features, penalty, centres)

    def _increment_direction(self, basis: IncrementBasis, coefficients: np.ndarray) -> RKHSDirection:
        centres = basis.context
        kernel = self.policy.function.kernel
        expansion = KernelExpansion(kernel, centres, coefficients[: centres.shape[0]] @ kernel.B_pinv)
        return RKHSDirection(expansion, coefficients[centres.shape[0] :] if self.policy.linear else None)


def _runs_the_paper_loop(kwargs: dict[str, Any]) -> bool:
    """Whether the arguments are the paper's loop as RKHSActorCritic ran it before 0.2 (a line-search or
    fixed step, or the returns critic)."""
    return "step_size" in kwargs or kwargs.get("advantage") == "returns"

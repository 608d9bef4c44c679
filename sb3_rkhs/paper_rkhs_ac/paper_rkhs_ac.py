"""PaperRKHSActorCritic: the paper's compatible RKHS actor-critic (RKHS2, Algorithm 1) as a
Stable-Baselines3 algorithm."""

from typing import Any, ClassVar

import numpy as np

from sb3_rkhs.common.gaussian import GaussianActorCritic
from sb3_rkhs.common.hyperparameters import COMPATIBLE_LOOP, N_THREADS, PLOT_INTERVAL, SPARSIFICATION
from sb3_rkhs.common.rkhs_mean import RKHSDirection, RKHSMeanMixin
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.sparsification import KernelSparsification
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.paper_rkhs_ac.policies import RKHSPolicy

#: the policy this learner builds unless ``policy_kwargs`` says otherwise: the paper's pure RBF mean on
#: a tenth of each state range, σ₀ half an action half-range
PAPER_POLICY_DEFAULTS: dict[str, Any] = {"bandwidth": "range", "linear": False, "sigma_init": 0.5}


class PaperRKHSActorCritic(RKHSMeanMixin, KernelSparsification, GaussianActorCritic):
    """Compatible RKHS actor-critic (Lever & Stafford, AISTATS 2015, Algorithm 1; the paper's RKHS2).

    The policy is N(c + h(s), diag σ²) with h in the vector-valued RKHS of K(s, s') = κ(s, s') B
    (:class:`~sb3_rkhs.rkhs_ac.policies.RKHSPolicy`; by default the paper's pure RBF mean with a
    bandwidth of a tenth of each state range and σ₀ = 0.5 half-ranges, see
    :data:`PAPER_POLICY_DEFAULTS`; ``policy_kwargs`` overrides them). Each iteration collects
    ``n_episodes`` whole episodes, regresses their returns-to-go by a kernel baseline and the
    compatible critic, estimates the functional gradient (paper eq. 12), sparsifies it by
    vector-valued kernel matching pursuit to ``grad_max_centres``, takes the step that the
    importance-sampled line search picks on the paper's grid, sparsifies h back to ``max_centres``
    and decays σ. :class:`~sb3_rkhs.RKHSActorCritic` is the same policy learnt like PPO.
    """

    policy_aliases: ClassVar[dict[str, type]] = {"RKHSPolicy": RKHSPolicy}
    policy: RKHSPolicy
    hyperparameters = (*COMPATIBLE_LOOP, *SPARSIFICATION, PLOT_INTERVAL, N_THREADS)

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        self._validate_sparsification()

    def _policy_constructor_kwargs(self) -> dict[str, Any]:
        """The paper's policy (:data:`PAPER_POLICY_DEFAULTS`) updated by ``policy_kwargs``."""
        return {**PAPER_POLICY_DEFAULTS, **self.policy_kwargs}

    # ----------------------------------------------------------------- the representation's hooks
    def _action_correlation(self) -> np.ndarray | None:
        return self.policy.function.kernel.B

    def _compatible_added_state_features(self, observations: np.ndarray) -> np.ndarray | None:
        """The linear part's features f(s): its compatible features f(s) ⊗ Σ^{-1/2}(a − h(s)) add
        f(S) f(S)ᵀ to the state factor κ(S, S) of the compatible kernel."""
        return self.policy.linear_features(observations) if self.policy.linear else None

    def _linear_part(self, observations: np.ndarray, coefficients: np.ndarray) -> np.ndarray | None:
        """The linear part of Σ_t K(s_t, ·) c_t: f(S)ᵀ C (None without a linear part)."""
        return self.policy.linear_features(observations).T @ coefficients if self.policy.linear else None

    def _gradient_direction(self, batch: EpisodeBatch, weights: np.ndarray) -> RKHSDirection:
        """Eq. 12 (Σ_t weights_t ∇_h log π(a_t|s_t), paper eq. 9) or the natural gradient (the critic's
        weights on the compatible features): an expansion on the visited states, sparsified to
        ``grad_max_centres`` by KMP, and the linear part's change, exact."""
        obs = batch.observations
        coefficients = self._score_coefficients(batch, weights)
        kernel = self.policy.function.kernel
        if self.gradient == "natural":
            gradient = KernelExpansion(kernel, obs, coefficients)
        else:
            gradient = self.policy.log_prob_gradient(obs, batch.actions, weights)
        expansion = self._sparse_gradient(kernel, obs, lambda keep: gradient(obs[keep]))
        return RKHSDirection(expansion, self._linear_part(obs, coefficients))

    def _direction_values(self, direction: RKHSDirection, observations: np.ndarray) -> np.ndarray:
        values = direction.expansion(observations)
        if direction.linear is not None:
            values = values + self.policy.linear_features(observations) @ direction.linear
        return values

    def _stepped_policy(self, direction: RKHSDirection, step: float) -> RKHSPolicy:
        policy = self.policy
        linear = None if direction.linear is None else policy.linear_weights + step * direction.linear
        return policy.with_mean(policy.function + step * direction.expansion, linear)

    def _apply_step(self, direction: RKHSDirection, step: float, batch: EpisodeBatch) -> None:
        """h ← h + η ĝ, sparsified by KMP back to ``max_centres`` on the old centres, the new ones and
        the batch's states."""
        policy = self.policy
        if direction.linear is not None:
            policy.linear_weights = policy.linear_weights + step * direction.linear
        policy.expansion = self._sparse_step(policy.function, direction.expansion, step, batch.observations)

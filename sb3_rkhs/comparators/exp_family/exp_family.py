"""The paper's RKHS1 comparator (Bagnell & Schneider 2003) in the shared compatible actor-critic loop.

π_f(a|s) ∝ exp(f(s, a)/τ) with f in the RKHS of κ_S ⊗ κ_A on S × A (see
:mod:`sb3_rkhs.comparators.exp_family.policies`). One iteration:

- the compatible critic regresses on the features ψ(s, a) = k((s, a), ·) − E_{b∼π_f(·|s)} k((s, b), ·),
  whose Gram matrix is computed in closed form from kernel evaluations;
- the functional gradient (1/N) Σ_t Â_t ∇_f log π_f(a_t|s_t), ∇_f log π_f = ψ/τ, has centres
  (s_t, a_t) with weight Â_t/(Nτ) and (s_t, b_j) with weight −Â_t p_j(s_t)/(Nτ) (the exact grid
  probabilities in place of the 1/M weights of M sampled actions); it is evaluated on the visited states × the
  action grid and sparsified there by the same KMP as RKHS2's (``fit_expansion`` on the joint space,
  ``grad_max_centres``), and the stepped f is sparsified back to ``max_centres``;
- steps are in nats: a unit step changes the logits f/τ by at most 1 on the batch's states × grid
  (the Gaussian controllers' unit is one action half-range of the mean);
- importance-sampled candidates are scored with the exact log-probabilities of each candidate f;
- τ follows the exploration rule relative to σ's initial value (``sigma_mode``; floor
  ``sigma_min/sigma_init``).

Everything else (rollouts, returns, baseline, critic fit, step rules, KMP settings, logging,
save/load) is the paper's loop (:class:`~sb3_rkhs.common.compatible.CompatibleActorCritic`) and the
KMP sparsification that PaperRKHSActorCritic uses too.
"""

from typing import ClassVar

import numpy as np
from scipy.special import logsumexp

from sb3_rkhs.common.compatible import CompatibleActorCritic
from sb3_rkhs.common.critic import CompatibleFactors, CriticFit
from sb3_rkhs.common.exploration import SigmaGradient
from sb3_rkhs.common.hyperparameters import COMPATIBLE_LOOP, N_THREADS, SPARSIFICATION
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.sparsification import KernelSparsification
from sb3_rkhs.comparators.exp_family.policies import ExpFamilyPolicy
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.matching_pursuit import subsample


class ExpFamilyRKHSActorCritic(KernelSparsification, CompatibleActorCritic):
    """Compatible actor-critic with an exponential-family RKHS policy on S × A (the paper's RKHS1).

    What the policy *is* goes in ``policy_kwargs`` (see
    :class:`~sb3_rkhs.comparators.exp_family.policies.ExpFamilyPolicy`): the action grid
    ``action_grid``, the kernel options of κ_S (the same as RKHSActorCritic's, resolved by the same
    code) and ``action_bandwidth``. Fairness with :class:`~sb3_rkhs.PaperRKHSActorCritic` (paper
    §4): the same centre budget ``max_centres`` and KMP sparsification, and the same samples per
    iteration and line-search grid. The σ options drive the temperature τ (see the module
    docstring); ``sigma_mode="natural"`` is for Gaussian policies and is refused.
    """

    policy_aliases: ClassVar[dict[str, type]] = {"ExpFamilyPolicy": ExpFamilyPolicy}
    policy: ExpFamilyPolicy  # type: ignore[assignment]
    sigma_mode: str
    hyperparameters = (*COMPATIBLE_LOOP, *SPARSIFICATION, N_THREADS)

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        self._validate_sparsification()
        if self.sigma_mode == "natural":
            raise ValueError(
                "RKHS1's policy is not Gaussian: sigma_mode='natural' (the natural step on log σ) is for the "
                "Gaussian controllers; use 'decay', 'schedule' or 'gradient'"
            )

    # ----------------------------------------------------------------- representation hooks
    def _compatible_factors(self, batch: EpisodeBatch) -> CompatibleFactors:
        return self.policy.compatible_factors(batch.observations, batch.actions)

    def _grid_points(self, observations: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint points (s_t, b_k) of the batch's states × the grid, subsampled to ``kmp_max_points``.

        :return: the (P, d + m) points and their state and grid indices
        """
        assert self._rng is not None
        n_grid = self.policy.grid.shape[0]
        flat = subsample(observations.shape[0] * n_grid, self.kmp_max_points, self._rng)
        state, action = np.divmod(flat, n_grid)
        return np.hstack([observations[state], self.policy.grid[action]]), state, action

    def _gradient_direction(self, batch: EpisodeBatch, weights: np.ndarray) -> KernelExpansion:
        """Σ_t weights_t ∇_f log π_f(a_t|s_t) (vanilla) or Σ_t β_t ψ_t (natural), KMP-sparsified on states × grid."""
        obs = batch.observations
        if self.gradient != "natural":
            weights = weights / self.policy.temperature
        points, state, action = self._grid_points(obs)
        # the gradient on the grid at the states of the points only (not an N × N block)
        states, position = np.unique(state, return_inverse=True)
        at = obs if states.size == obs.shape[0] else obs[states]
        values = self.policy.score_values_on_grid(obs, batch.actions, weights, at)[position.reshape(-1), action]
        return self._sparse_gradient(self.policy.function.kernel, points, lambda keep: values[keep, None])

    def _direction_values(self, direction: KernelExpansion, observations: np.ndarray) -> np.ndarray:
        """(N, G) change of f per unit step at every state and grid action."""
        return self.policy.grid_values(direction, observations)

    def _step_scale(self, direction: KernelExpansion, batch: EpisodeBatch) -> float:
        """Largest change of the logits f/τ over the batch's states × grid per unit step (in nats)."""
        deltas = self._direction_values(direction, batch.observations)
        return float(np.max(np.abs(deltas))) / self.policy.temperature if deltas.size else 0.0

    def _candidate_log_ratios(self, batch: EpisodeBatch, direction: KernelExpansion, steps: np.ndarray) -> np.ndarray:
        """Exact (K, N) log π_{f + η_k g}(a_t|s_t) − log π_f(a_t|s_t): f is linear in the step, so one
        evaluation of f and of g on the states × grid serves every candidate."""
        policy, obs, actions = self.policy, batch.observations, batch.actions
        tau = policy.temperature
        logits, deltas = policy.grid_values(policy.expansion, obs) / tau, policy.grid_values(direction, obs) / tau
        own, own_delta = (
            policy.pair_values(policy.expansion, obs, actions) / tau,
            policy.pair_values(direction, obs, actions) / tau,
        )
        candidates = (
            own[None]
            + steps[:, None] * own_delta[None]
            - logsumexp(logits[None] + steps[:, None, None] * deltas[None], axis=2)
        )
        return candidates - (own - logsumexp(logits, axis=1))[None]

    def _stepped_policy(self, direction: KernelExpansion, step: float) -> ExpFamilyPolicy:
        return self.policy.with_function(self.policy.function + step * direction)

    def _apply_step(self, direction: KernelExpansion, step: float, batch: EpisodeBatch) -> None:
        """f ← f + η ĝ, then KMP back to ``max_centres`` on f's centres and the batch's states × grid."""
        grid_points, _, _ = self._grid_points(batch.observations)
        self.policy.expansion = self._sparse_step(self.policy.function, direction, step, grid_points)

    def _update_exploration(self, batch: EpisodeBatch, fit: CriticFit) -> None:
        """τ follows the exploration rule relative to σ's starting value σ₀ (the schedule's start, else
        the policy's ``sigma_init``), floored at ``sigma_min / σ₀``."""
        policy, rule = self.policy, self._exploration
        sigma0 = rule.reference(policy.sigma_init)
        score = policy.temperature_score(batch.observations, batch.actions) if isinstance(rule, SigmaGradient) else None
        tau = rule.next_temperature(policy.temperature, score, fit, self._current_progress_remaining, sigma0)
        policy.temperature = max(tau, self.sigma_min / sigma0)
        self.logger.record("train/temperature", policy.temperature)

    def _log_update(self, direction: KernelExpansion) -> None:
        self.logger.record("train/grad_rkhs_norm", direction.norm())
        self.logger.record("train/f_rkhs_norm", self.policy.function.norm())

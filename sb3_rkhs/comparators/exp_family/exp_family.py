"""The paper's RKHS1 comparator (Bagnell & Schneider 2003) in the shared compatible actor-critic loop.

π_f(a|s) ∝ exp(f(s, a)/τ) with f in the RKHS of κ_S ⊗ κ_A on S × A (see
:mod:`sb3_rkhs.comparators.exp_family.policies`). One iteration:

- the compatible critic regresses on the features ψ(s, a) = k((s, a), ·) − E_{b∼π_f(·|s)} k((s, b), ·),
  whose Gram matrix is computed in closed form from kernel evaluations;
- the functional gradient (1/N) Σ_t Â_t ∇_f log π_f(a_t|s_t), ∇_f log π_f = ψ/τ, has centres
  (s_t, a_t) with weight Â_t/(Nτ) and (s_t, b_j) with weight −Â_t p_j(s_t)/(Nτ) (the exact grid
  probabilities in place of SPEC's 1/M sample weights); it is evaluated on the visited states × the
  action grid and sparsified there by the same KMP as RKHS2's (``fit_expansion`` on the joint space,
  ``grad_max_centres``), and the stepped f is sparsified back to ``max_centres``;
- steps are in nats: a unit step changes the logits f/τ by at most 1 on the batch's states × grid
  (the Gaussian controllers' unit is one action half-range of the mean);
- importance-sampled candidates are scored with the exact log-probabilities of each candidate f;
- τ follows the σ schedule relative to σ's initial value (``sigma_decay``/``sigma_mode``; floor
  ``sigma_min/sigma_init``).

Everything else (rollouts, returns, baseline, critic fit, step-size selection, KMP settings,
logging, save/load) is shared with :class:`~sb3_rkhs.RKHSActorCritic`, which this class extends.
"""

from typing import Any, ClassVar

import numpy as np
from scipy.special import logsumexp
from stable_baselines3.common.type_aliases import GymEnv

from sb3_rkhs.common.base import check_int
from sb3_rkhs.common.critic import CriticFit
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.comparators.exp_family.policies import ExpFamilyPolicy
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.rkhs_ac.rkhs_ac import RKHSActorCritic


class ExpFamilyRKHSActorCritic(RKHSActorCritic):
    """Compatible actor-critic with an exponential-family RKHS policy on S × A (the paper's RKHS1).

    Fairness with :class:`~sb3_rkhs.RKHSActorCritic` (paper §4): the same ``kernel``/``bandwidth``
    options for κ_S, the same centre budget ``max_centres`` and KMP sparsification, and the same
    samples per iteration and line-search grid (the shared loop's arguments).

    :param policy: ``"ExpFamilyPolicy"`` or the class; kernel options (``kernel``, ``bandwidth``,
        ``bandwidth_scale``, ``action_bandwidth``) go in ``policy_kwargs``
    :param env: the environment (Box observations and a bounded Box action space)
    :param action_grid: grid points per action dimension of the policy's support
    :param kwargs: the arguments of :class:`~sb3_rkhs.RKHSActorCritic` (``max_centres``,
        ``grad_max_centres``, tolerances, KMP sizes) and of the shared loop
    """

    policy_aliases: ClassVar[dict[str, type]] = {"ExpFamilyPolicy": ExpFamilyPolicy}
    policy: ExpFamilyPolicy

    def __init__(self, policy: str | type[ExpFamilyPolicy], env: GymEnv | str | None, action_grid: int = 21, **kwargs: Any) -> None:
        self.action_grid = action_grid
        super().__init__(policy, env, **kwargs)

    def _check_hyperparameters(self) -> None:
        super()._check_hyperparameters()
        check_int("action_grid", self.action_grid, 2)
        if "action_grid" in (self.policy_kwargs or {}):
            raise ValueError(f"action_grid is an argument of {type(self).__name__}, not policy_kwargs")

    # ----------------------------------------------------------------- representation hooks
    def _policy_options(self) -> dict[str, Any]:
        return {"action_grid": int(self.action_grid)}

    def _compatible_gram(self, batch: EpisodeBatch, state_gram: np.ndarray | None = None) -> np.ndarray:
        return self.policy.compatible_gram(batch.observations, batch.actions)

    def _grid_points(self, observations: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint points (s_t, b_k) of the batch's states × the grid, subsampled to ``kmp_max_points``.

        :return: the (P, d + m) points and their state and grid indices
        """
        n_grid = self.policy.grid.shape[0]
        total = observations.shape[0] * n_grid
        flat = np.arange(total) if total <= self.kmp_max_points else np.sort(self._rng.choice(total, self.kmp_max_points, replace=False))
        state, action = np.divmod(flat, n_grid)
        return np.hstack([observations[state], self.policy.grid[action]]), state, action

    def _gradient_direction(self, batch: EpisodeBatch, weights: np.ndarray) -> KernelExpansion:
        """Σ_t weights_t ∇_f log π_f(a_t|s_t) (vanilla) or Σ_t β_t ψ_t (natural), KMP-sparsified on states × grid."""
        obs = batch.observations
        if self.gradient != "natural":
            weights = weights / self.policy.temperature
        points, state, action = self._grid_points(obs)
        values = self.policy.score_values_on_grid(obs, batch.actions, weights, obs)[state, action]
        return self._sparsify(points, values[:, None], points, self.gradient_budget, self.grad_tolerance)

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
        own, own_delta = policy.pair_values(policy.expansion, obs, actions) / tau, policy.pair_values(direction, obs, actions) / tau
        candidates = own[None] + steps[:, None] * own_delta[None] - logsumexp(logits[None] + steps[:, None, None] * deltas[None], axis=2)
        return candidates - (own - logsumexp(logits, axis=1))[None]

    def _stepped_policy(self, direction: KernelExpansion, step: float) -> ExpFamilyPolicy:
        return self.policy.with_function(self.policy.expansion + step * direction)

    def _apply_step(self, direction: KernelExpansion, step: float, batch: EpisodeBatch) -> None:
        """f ← f + η ĝ, then KMP back to ``max_centres`` on f's centres and the batch's states × grid."""
        updated = self.policy.expansion + step * direction
        grid_points, _, _ = self._grid_points(batch.observations)
        points = np.concatenate([updated.centres, grid_points])
        self.policy.expansion = self._sparsify(points, updated(points), updated.centres, self.max_centres, self.tolerance)

    def _update_exploration(self, batch: EpisodeBatch, fit: CriticFit) -> None:
        """τ follows σ's schedule relative to σ's initial value (decay, schedule, or a step on log τ)."""
        policy = self.policy
        sigma0 = self.sigma_schedule(1.0) if self.sigma_mode == "schedule" else float(self.sigma_init)
        if self.sigma_mode == "decay":
            tau = policy.temperature * self.sigma_decay
        elif self.sigma_mode == "schedule":
            tau = self.sigma_schedule(self._current_progress_remaining) / sigma0
        else:
            scale = float(np.std(fit.advantages))
            score = policy.temperature_score(batch.observations, batch.actions)
            step = float(np.mean(fit.advantages / scale * score)) if scale > 1e-12 else 0.0
            tau = min(policy.temperature * float(np.exp(self.sigma_lr * step)), 2.0)
        policy.temperature = max(tau, self.sigma_min / sigma0)
        self.logger.record("train/sigma", policy.temperature)
        self.logger.record("train/temperature", policy.temperature)

    def _log_representation(self) -> None:
        self.logger.record("train/h_rkhs_norm", self.policy.expansion.norm())

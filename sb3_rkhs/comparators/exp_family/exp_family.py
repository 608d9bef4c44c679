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
- τ follows the σ schedule relative to σ's initial value (``sigma_decay``/``sigma_mode``; floor
  ``sigma_min/sigma_init``).

Everything else (rollouts, returns, baseline, critic fit, step-size selection, KMP settings,
logging, save/load) is shared with :class:`~sb3_rkhs.RKHSActorCritic`, which this class extends.
"""

from typing import Any, ClassVar

import numpy as np
import torch as th
from scipy.special import logsumexp
from stable_baselines3.common.type_aliases import GymEnv, Schedule

from sb3_rkhs.common.base import BaseKernelActorCritic
from sb3_rkhs.common.constants import SCALE_EPS
from sb3_rkhs.common.critic import CompatibleFactors, CriticFit
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.sparsification import KernelSparsification
from sb3_rkhs.comparators.exp_family.policies import ExpFamilyPolicy
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.matching_pursuit import subsample

#: ``sigma_mode="gradient"`` caps the temperature τ here (τ = 1 is where f starts)
TEMPERATURE_MAX = 2.0


class ExpFamilyRKHSActorCritic(KernelSparsification, BaseKernelActorCritic):
    """Compatible actor-critic with an exponential-family RKHS policy on S × A (the paper's RKHS1).

    What the policy *is* goes in ``policy_kwargs`` (see
    :class:`~sb3_rkhs.comparators.exp_family.policies.ExpFamilyPolicy`): the action grid
    ``action_grid``, the kernel options of κ_S (the same as RKHSActorCritic's, resolved by the same
    code) and ``action_bandwidth``. Fairness with :class:`~sb3_rkhs.RKHSActorCritic` (paper §4):
    the same centre budget ``max_centres`` and KMP sparsification, and the same samples per
    iteration and line-search grid (the shared loop's arguments). The σ options drive the
    temperature τ (see the module docstring).

    :param policy: ``"ExpFamilyPolicy"`` or the class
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
    :param step_size: ``"importance"``, ``"line_search"`` or a fixed step in nats
    :param n_epochs: the most natural steps per batch with ``step_size="trust_region"``
    :param step_kl: the KL of each natural step of the trust region (mean over the batch's states)
    :param target_kl: the trust region: the natural steps stop before the KL from the batch's policy exceeds it
    :param clip_range: the trust-region steps ignore the samples whose importance weight left [1 −
        clip_range, 1 + clip_range] in the direction of their advantage (PPO's clipping)
    :param grad_ridge: ridge of the natural-gradient regression of the trust-region steps, relative
        to its features' scale
    :param n_step_candidates: size of the line-search grid
    :param line_search_episodes: episodes per candidate with ``step_size="line_search"``
    :param line_search_deterministic: score rollout candidates with their greedy action (True) or by sampling
    :param min_ess_fraction: ESS floor of the importance line search, as a fraction of the episodes
    :param sigma_mode: how τ changes: ``"decay"``, ``"schedule"`` or ``"gradient"``
    :param sigma_schedule: with ``sigma_mode="schedule"``, the schedule whose ratio to its start is τ
    :param sigma_decay: multiplicative τ decay per iteration
    :param sigma_min: τ's floor is ``sigma_min`` over the σ the schedule starts from (see the module docstring)
    :param sigma_lr: step on log τ in ``"gradient"`` mode
    :param baseline: ``"kernel"``, ``"constant"`` or ``"none"``
    :param critic: ``"ridge"`` or ``"kmp"``
    :param critic_ridge: ridge of the critic fit
    :param critic_max_centres: budget of points of the KMP critic
    :param critic_max_points: the critic is fitted on at most this many of the batch's steps (a subset
        drawn without replacement beyond it), so that its Gram matrices stay bounded
    :param gradient: ``"vanilla"`` or ``"natural"`` (the compatible critic's weights)
    :param bootstrap_truncated: bootstrap returns with V where an episode is truncated
    :param max_centres: centre budget of f
    :param tolerance: relative KMP tolerance of f's sparsification
    :param grad_max_centres: centre budget of the sparsified gradient (None: half of ``max_centres``)
    :param grad_tolerance: relative KMP tolerance of the gradient sparsification
    :param kmp_max_points: fitting points of each KMP call are subsampled to at most this many
    :param kmp_max_candidates: candidate centres of each KMP call are subsampled to at most this many
    :param n_threads: BLAS threads used during ``learn``
    :param policy_kwargs: keyword arguments of :class:`~sb3_rkhs.comparators.exp_family.policies.ExpFamilyPolicy`
    :param stats_window_size: window of episodes for ``rollout/ep_rew_mean``
    :param tensorboard_log: TensorBoard log folder
    :param seed: random seed
    :param verbose: 0 none, 1 training information, 2 debug
    :param device: torch device (unused by the numerics)
    :param _init_setup_model: whether to build the policy at construction

    The loop's parameters are documented in full in :class:`~sb3_rkhs.common.base.BaseKernelActorCritic`.
    """

    policy_aliases: ClassVar[dict[str, type]] = {"ExpFamilyPolicy": ExpFamilyPolicy}
    policy: ExpFamilyPolicy

    def __init__(
        self,
        policy: str | type[ExpFamilyPolicy],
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
        max_centres: int = 100,
        tolerance: float = 1e-4,
        grad_max_centres: int | None = None,
        grad_tolerance: float = 1e-3,
        kmp_max_points: int = 2000,
        kmp_max_candidates: int = 1000,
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
        self.max_centres = max_centres
        self.tolerance = tolerance
        self.grad_max_centres = grad_max_centres
        self.grad_tolerance = grad_tolerance
        self.kmp_max_points = kmp_max_points
        self.kmp_max_candidates = kmp_max_candidates
        if _init_setup_model:
            self._setup_model()

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        self._validate_sparsification()
        if self.step_size == "trust_region" or self.sigma_mode == "natural":
            raise ValueError(
                "RKHS1's policy is not Gaussian: the trust region's natural steps (step_size='trust_region', "
                "sigma_mode='natural') are for the Gaussian controllers; use the paper's step rules"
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
        """τ follows σ's rule relative to σ's starting value σ₀ (decay, schedule, or a step on log τ),
        floored at ``sigma_min / σ₀``; σ₀ is the schedule's start, else the policy's ``sigma_init``."""
        policy = self.policy
        schedule = self.sigma_schedule_fn
        sigma0 = schedule(1.0) if schedule is not None else policy.sigma_init
        if self.sigma_mode == "decay":
            tau = policy.temperature * self.sigma_decay
        elif schedule is not None:
            tau = schedule(self._current_progress_remaining) / sigma0
        else:
            scale = float(np.std(fit.advantages))
            score = policy.temperature_score(batch.observations, batch.actions)
            step = float(np.mean(fit.advantages / scale * score)) if scale > SCALE_EPS else 0.0
            tau = min(policy.temperature * float(np.exp(self.sigma_lr * step)), TEMPERATURE_MAX)
        policy.temperature = max(tau, self.sigma_min / sigma0)
        self.logger.record("train/temperature", policy.temperature)

    def _log_update(self, direction: KernelExpansion) -> None:
        self.logger.record("train/grad_rkhs_norm", direction.norm())
        self.logger.record("train/f_rkhs_norm", self.policy.function.norm())

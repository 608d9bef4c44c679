"""Advantage estimators: what a batch says about each action, for a learner's step.

- :class:`ReturnsCritic` is the paper's (Algorithm 1, steps 2–3): the discounted returns-to-go,
  regressed jointly by a kernel baseline V and the compatible critic Â (ridge or matching
  pursuit), with the baseline kept to bootstrap the next batch's truncated episodes.
- :class:`GAEEstimator` is PPO's: GAE(λ) advantages from a kernel value function fitted on its own
  (the previous batch's), refitted on the λ-returns of this batch and of the few batches before it.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sb3_rkhs.common.critic import (
    BASELINES,
    CRITIC_METHODS,
    CompatibleFactors,
    CriticFit,
    KernelValueFunction,
    fit_critic,
    fit_value_function,
)
from sb3_rkhs.common.rollout import EpisodeBatch, discounted_returns, gae_advantages
from sb3_rkhs.common.validation import check_choice, check_int, check_memory, check_positive, check_real
from sb3_rkhs.kernels import ScalarKernel, row_chunks

#: square float64 matrices the critic fit holds at once: κ_S, the compatible Gram, their sum and its factor
CRITIC_GRAMS = 4

StateGram = Callable[..., np.ndarray]


@dataclass
class KernelBaseline:
    """The paper critic's baseline V(s) = mean + κ(s, C) w (the batch mean alone when it has no centres).

    :param state_gram: the state kernel κ(X, Y) (the policy's)
    :param centres: (M, d) the points with a non-zero weight
    :param weights: (M,) their weights
    :param mean: the returns' mean
    """

    state_gram: StateGram
    centres: np.ndarray | None
    weights: np.ndarray | None
    mean: float

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        """V at an (N, d) batch of states, as (N,)."""
        if self.centres is None or self.weights is None or self.centres.shape[0] == 0:
            return np.full(observations.shape[0], self.mean)
        return self.mean + self.state_gram(observations, self.centres) @ self.weights


class ReturnsCritic:
    """The paper's critic: returns-to-go regressed jointly by the kernel baseline and the compatible critic.

    :param gamma: discount factor of the returns
    :param baseline: ``"kernel"``, ``"constant"`` or ``"none"``
    :param method: ``"ridge"`` or ``"kmp"`` fit of the compatible critic
    :param ridge: ridge of the fit, in units of the return variance
    :param max_centres: budget of points of the KMP critic
    :param max_points: the fit uses at most this many of the batch's steps
    :param bootstrap_truncated: bootstrap the returns with V where an episode is truncated
    """

    def __init__(
        self,
        gamma: float,
        baseline: str,
        method: str,
        ridge: float,
        max_centres: int,
        max_points: int,
        bootstrap_truncated: bool,
    ) -> None:
        self.gamma = gamma
        self.baseline = check_choice("baseline", baseline, BASELINES)
        self.method = check_choice("critic", method, CRITIC_METHODS)
        self.ridge = check_positive("critic_ridge", ridge)
        self.max_centres = check_int("critic_max_centres", max_centres, 1)
        self.max_points = check_int("critic_max_points", max_points, 1)
        check_memory("critic_max_points", max_points, CRITIC_GRAMS, max_points)
        self.bootstrap_truncated = bootstrap_truncated

    def fit(
        self,
        batch: EpisodeBatch,
        factors: CompatibleFactors,
        state_gram: StateGram,
        value: KernelBaseline,
        rng: np.random.Generator,
    ) -> tuple[CriticFit, KernelBaseline]:
        """Steps 2–3 of Algorithm 1: the returns (truncated episodes bootstrapped with the previous
        baseline), then the joint fit.

        :param batch: the iteration's batch
        :param factors: the compatible kernel's factors on the batch (the representation's)
        :param state_gram: the state kernel κ of the baseline
        :param value: the previous batch's baseline
        :param rng: the algorithm's generator (the fit's subsamples)
        :return: the fit, and the baseline to bootstrap the next batch with
        """
        obs = batch.observations
        bootstrap = value(batch.final_observations) if self.bootstrap_truncated else None
        returns = discounted_returns(batch, self.gamma, bootstrap)
        points = self._points(batch.n_steps, rng)
        if points is None:
            gram = state_gram(obs)
            fit = self._fit(gram, factors.gram(None, None, gram), returns, rng)
        else:
            fit = self._fit_on_points(batch, factors, state_gram, returns, points, rng)
        keep = np.flatnonzero(fit.weights) if self.baseline == "kernel" else np.zeros(0, dtype=int)
        return fit, KernelBaseline(state_gram, obs[keep].copy(), fit.weights[keep].copy(), fit.value_mean)

    def _fit(
        self, gram: np.ndarray, compat_gram: np.ndarray, returns: np.ndarray, rng: np.random.Generator
    ) -> CriticFit:
        return fit_critic(
            gram, compat_gram, returns, baseline=self.baseline, method=self.method, ridge=self.ridge,
            max_atoms=self.max_centres, rng=rng,
        )  # fmt: skip

    def _points(self, n_steps: int, rng: np.random.Generator) -> np.ndarray | None:
        """The batch points the critic is fitted on: all of them (None) up to ``max_points``, else
        that many drawn without replacement (sorted), so that its Gram matrices stay bounded."""
        if n_steps <= self.max_points:
            return None
        return np.sort(rng.choice(n_steps, self.max_points, replace=False))

    def _fit_on_points(
        self,
        batch: EpisodeBatch,
        factors: CompatibleFactors,
        state_gram: StateGram,
        returns: np.ndarray,
        points: np.ndarray,
        rng: np.random.Generator,
    ) -> CriticFit:
        """The critic fitted on a subset of the batch and evaluated on all of it, in row chunks.

        The fit is the kernel regression on ``points`` (M × M Gram matrices); the advantages and
        values at every batch step come from its weights, through N × M blocks formed
        :data:`~sb3_rkhs.kernels.CHUNK_ENTRIES` entries at a time. The weights of the other steps
        are zero, so the natural gradient and the stored baseline live on ``points``.
        """
        obs = batch.observations
        at_points = obs[points]
        gram = state_gram(at_points)
        sub = self._fit(gram, factors.gram(points, points, gram), returns[points], rng)
        n = batch.n_steps
        advantages, values = np.empty(n), np.full(n, sub.value_mean)
        for chunk in row_chunks(n, points.size):
            rows = np.arange(n)[chunk]
            block = state_gram(obs[rows], at_points)
            advantages[rows] = factors.gram(rows, points, block) @ sub.weights
            if self.baseline == "kernel":
                values[rows] += block @ sub.weights
        weights = np.zeros(n)
        weights[points] = sub.weights
        return CriticFit(advantages, values, weights, sub.value_mean, sub.r2, sub.n_atoms)


@dataclass(frozen=True)
class ValueTargets:
    """One batch's states and the λ-returns computed for them: what a later value fit reuses.

    :param observations: (N, d) states
    :param targets: (N,) their λ-returns
    """

    observations: np.ndarray
    targets: np.ndarray


class GAEEstimator:
    """GAE(λ) advantages from a kernel value function fitted on its own (subset of regressors plus a linear part).

    The value function is refitted on each batch's λ-returns together with those of the
    ``value_batches − 1`` batches before it, their targets as they were computed then. A fit on one
    batch of a few episodes forgets every state the policy left behind, and its errors on the next
    batch's states, where the advantages are read, are the advantages' noise; PPO's value network
    keeps that memory by starting each fit from the last one. The older targets lag the policy by a
    few trust-region steps (each within ``target_kl``), a bias that is small beside that noise.

    :param gamma: discount factor
    :param gae_lambda: λ of GAE
    :param value_centres: the value function's centres, drawn from the fitted states
    :param value_ridge: its ridge, relative to the standardised targets
    :param bootstrap_truncated: bootstrap whole episodes cut by a time limit with V (batches of env
        steps mark the time limits they see as ends or not when they collect them)
    :param whole_episodes: whether the batches are whole episodes
    :param value_batches: how many of the latest batches (this one included) the value function is fitted on
    """

    def __init__(
        self,
        gamma: float,
        gae_lambda: float,
        value_centres: int,
        value_ridge: float,
        bootstrap_truncated: bool,
        whole_episodes: bool,
        value_batches: int = 1,
    ) -> None:
        self.gamma = gamma
        self.gae_lambda = check_real("gae_lambda", gae_lambda, 0.0, 1.0)
        self.value_centres = check_int("value_centres", value_centres, 1)
        self.value_ridge = check_positive("value_ridge", value_ridge)
        self.bootstrap_truncated = bootstrap_truncated
        self.whole_episodes = whole_episodes
        self.value_batches = check_int("value_batches", value_batches, 1)

    def fit(
        self,
        batch: EpisodeBatch,
        value: KernelValueFunction | None,
        kernel: ScalarKernel,
        rng: np.random.Generator,
        history: tuple[ValueTargets, ...] = (),
    ) -> tuple[CriticFit, KernelValueFunction, tuple[ValueTargets, ...]]:
        """GAE(λ) advantages from the previous value function, then V refitted on the latest batches' λ-returns.

        :param batch: the iteration's batch
        :param value: the previous batch's value function (None before the first)
        :param kernel: the state kernel of the new value function
        :param rng: generator of the centres' draw
        :param history: the earlier batches' states and λ-returns, oldest first (what the last call returned)
        :return: the advantages (as a fit without compatible weights), the new value function, and the
            states and λ-returns it was fitted on (at most ``value_batches`` batches, oldest first)
        """
        obs = batch.observations
        values = np.zeros(batch.n_steps) if value is None else value(obs)
        bootstrap = np.zeros(batch.n_episodes) if value is None else value(batch.final_observations)
        if self.whole_episodes and not self.bootstrap_truncated:  # whole episodes: their time limit is the end
            bootstrap = np.zeros(batch.n_episodes)
        advantages, targets = gae_advantages(batch, values, bootstrap, self.gamma, self.gae_lambda)
        fitted = (*history, ValueTargets(obs, targets))[-self.value_batches :]
        fit_obs = np.concatenate([part.observations for part in fitted])
        fit_targets = np.concatenate([part.targets for part in fitted])
        new_value, r2 = fit_value_function(kernel, fit_obs, fit_targets, self.value_centres, self.value_ridge, rng)
        n_atoms = new_value.centres.shape[0]
        fit = CriticFit(advantages, values, np.zeros(batch.n_steps), float(np.mean(targets)), r2, n_atoms)
        return fit, new_value, fitted

"""Step-size selection for the functional policy gradient: the candidate grid and the
importance-sampled scoring of candidates on the current batch.

The rollout line search (fresh episodes per candidate) needs the environment and lives in the
actor-critic loop (:class:`sb3_rkhs.common.base.BaseKernelActorCritic`); both modes share the grid.
"""

import numpy as np

from sb3_rkhs.common.rollout import EpisodeBatch


def step_size_grid(n_candidates: int = 50, base: float = 0.01, growth: float = 1.1, offset: float = 1e-7) -> np.ndarray:
    """The candidate step sizes η_k = base·(growth^k − 1) + offset, k = 0..n−1 (ascending).

    With the defaults this is the grid of the public reproductions of the paper (η_49 ≈ 1.06).

    :param n_candidates: number of candidates (at least 1)
    :param base: scale of the grid
    :param growth: geometric growth factor (> 1)
    :param offset: the smallest candidate
    """
    if n_candidates < 1:
        raise ValueError(f"the line-search grid needs at least one candidate, got n_candidates={n_candidates}")
    if not (base > 0 and growth > 1 and offset >= 0):
        raise ValueError(
            f"the line-search grid needs base > 0, growth > 1 and offset >= 0, got {base}, {growth}, {offset}"
        )
    return base * (growth ** np.arange(n_candidates) - 1.0) + offset


def importance_sampled_returns(
    batch: EpisodeBatch, log_ratios: np.ndarray, gamma: float
) -> tuple[np.ndarray, np.ndarray]:
    """Per-decision, self-normalised importance-sampling estimates of the discounted return of candidate policies.

    For candidate k, the weight of episode i at step t is w = Π_{t' ≤ t} π_k(a_t'|s_t')/π(a_t'|s_t').
    After an episode ends its reward is 0 and its weight stays frozen, so early termination still
    counts against a candidate. The estimate is Σ_t γ^t Σ_i w_{k,i,t} r_{i,t} / Σ_i w_{k,i,t}.

    :param batch: the episodes collected with the current policy π
    :param log_ratios: (K, N) log π_k(a_t|s_t) − log π(a_t|s_t) for each candidate and batch step
    :param gamma: discount factor
    :return: the K return estimates, and the K effective sample sizes (Σ W)²/Σ W² of the whole-episode weights
    """
    n_cand = log_ratios.shape[0]
    n_ep, max_len = batch.n_episodes, int(batch.episode_lengths.max())
    padded = np.zeros((n_cand, n_ep, max_len))
    padded[:, batch.episode_ids, batch.timesteps] = log_ratios
    log_w = np.cumsum(padded, axis=2)
    log_w -= log_w.max(axis=1, keepdims=True)  # self-normalised: invariant to a shift per (k, t)
    w = np.exp(log_w)
    rewards = batch.padded(batch.rewards)  # (n_ep, max_len), zero after each episode's end
    per_step = np.einsum("kit,it->kt", w, rewards) / w.sum(axis=1)
    estimates = per_step @ (gamma ** np.arange(max_len))
    w_final = w[:, :, -1]
    ess = w_final.sum(axis=1) ** 2 / np.sum(w_final**2, axis=1)
    return estimates, ess


def select_importance_step(estimates: np.ndarray, ess: np.ndarray, min_ess: float) -> int:
    """Index of the best candidate among those before the effective sample size first drops below ``min_ess``.

    Candidates are taken in ascending step size; the first is always eligible.

    :param estimates: (K,) return estimates
    :param ess: (K,) effective sample sizes
    :param min_ess: the smallest acceptable effective sample size
    """
    low = np.flatnonzero(ess < min_ess)
    n_ok = int(low[0]) if low.size and low[0] > 0 else (estimates.size if not low.size else 1)
    return int(np.argmax(estimates[:n_ok]))

"""Batches of episodes or env steps, discounted returns-to-go and GAE(λ) advantages, shared by every controller's loop.

A batch holds whole episodes, or the segments of episodes that a fixed number of env steps
covers (an episode cut by the batch's end continues in the next batch), stored flat in
episode-major order (all steps of episode or segment 0, then 1, ...). Per-episode quantities are
recovered by scattering into padded
``(n_episodes, max_len)`` arrays, so that returns and importance weights are computed with
vectorised recurrences over time rather than Python loops over samples.
"""

from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter


@dataclass
class EpisodeBatch:
    """Whole episodes (or segments of episodes) collected with one policy.

    :param observations: (N, d) states s_t in which the actions were taken
    :param actions: (N, m) sampled actions, unclipped (the env received them clipped)
    :param rewards: (N,) rewards r_t
    :param episode_ids: (N,) index of the episode of each step, non-decreasing from 0
    :param timesteps: (N,) step index t within its episode
    :param terminated: (n_episodes,) whether each episode ended in a terminal state (False for a time
        limit and for a segment cut by the batch's end)
    :param final_observations: (n_episodes, d) observation after each episode's or segment's last step
    """

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    episode_ids: np.ndarray
    timesteps: np.ndarray
    terminated: np.ndarray
    final_observations: np.ndarray

    @property
    def n_steps(self) -> int:
        """Number of transitions N."""
        return int(self.rewards.shape[0])

    @property
    def n_episodes(self) -> int:
        """Number of whole episodes."""
        return int(self.terminated.shape[0])

    @property
    def episode_lengths(self) -> np.ndarray:
        """(n_episodes,) lengths."""
        return np.bincount(self.episode_ids, minlength=self.n_episodes)

    def padded(self, values: np.ndarray, fill: float = 0.0) -> np.ndarray:
        """Scatter per-step ``values`` (N, ...) into an (n_episodes, max_len, ...) array.

        :param values: per-step values in the batch's order
        :param fill: value of the padding after each episode's end
        """
        out = np.full((self.n_episodes, int(self.episode_lengths.max()), *values.shape[1:]), fill, dtype=float)
        out[self.episode_ids, self.timesteps] = values
        return out

    def flat(self, padded: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`padded`: gather per-step values back into the batch's order."""
        return padded[self.episode_ids, self.timesteps]

    def episode_returns(self, gamma: float = 1.0) -> np.ndarray:
        """(n_episodes,) return of each episode from its first step, discounted by ``gamma``."""
        discount = gamma ** self.timesteps.astype(float)
        return np.bincount(self.episode_ids, weights=discount * self.rewards, minlength=self.n_episodes)


def discounted_returns(batch: EpisodeBatch, gamma: float, bootstrap_values: np.ndarray | None = None) -> np.ndarray:
    """Discounted returns-to-go G_t = r_t + γ G_{t+1} inside each episode.

    An episode cut by truncation (``terminated`` False) is bootstrapped: its last return is
    r_T + γ V(s_{T+1}), with V(s_{T+1}) from ``bootstrap_values``.

    :param batch: whole episodes
    :param gamma: discount factor in (0, 1]
    :param bootstrap_values: (n_episodes,) V at each episode's final observation, or None for no bootstrap
    :return: (N,) returns-to-go, in the batch's order
    """
    rewards = batch.padded(batch.rewards)
    if bootstrap_values is not None:
        last = batch.episode_lengths - 1
        cut = ~batch.terminated
        rewards[np.flatnonzero(cut), last[cut]] += gamma * np.asarray(bootstrap_values, dtype=float)[cut]
    # G reversed in time is a first-order IIR filter of the reversed rewards; the zero padding
    # after each episode's end sits before its start once reversed and contributes nothing.
    returns = lfilter([1.0], [1.0, -gamma], rewards[:, ::-1], axis=1)[:, ::-1]
    return batch.flat(returns)


def gae_advantages(
    batch: EpisodeBatch, values: np.ndarray, bootstrap_values: np.ndarray, gamma: float, gae_lambda: float
) -> tuple[np.ndarray, np.ndarray]:
    """Generalised advantage estimates GAE(λ) (Schulman et al. 2016) inside each episode or segment.

    δ_t = r_t + γ V(s_{t+1}) − V(s_t) and Â_t = Σ_k (γλ)^k δ_{t+k} up to the segment's end. After a
    segment's last step, V(s_{T+1}) is 0 if the episode terminated there and ``bootstrap_values``
    otherwise (a time limit, or a batch that cut the episode).

    :param batch: episodes or segments of episodes
    :param values: (N,) V(s_t) at the batch's states
    :param bootstrap_values: (n_segments,) V at each segment's final observation
    :param gamma: discount factor
    :param gae_lambda: λ in [0, 1] (0: one-step TD errors, 1: Monte Carlo returns minus V)
    :return: the (N,) advantages and the (N,) λ-returns Â_t + V(s_t), the value function's targets
    """
    v = batch.padded(np.asarray(values, dtype=float))
    rewards = batch.padded(batch.rewards)
    v_next = np.zeros_like(v)
    v_next[:, :-1] = v[:, 1:]
    last = batch.episode_lengths - 1
    segments = np.arange(batch.n_episodes)
    v_next[segments, last] = np.where(batch.terminated, 0.0, np.asarray(bootstrap_values, dtype=float))
    # the padding after each end has r = V = V_next = 0, so δ = 0 there and nothing leaks backwards
    deltas = rewards + gamma * v_next - v
    advantages = batch.flat(lfilter([1.0], [1.0, -gamma * gae_lambda], deltas[:, ::-1], axis=1)[:, ::-1])
    return advantages, advantages + values

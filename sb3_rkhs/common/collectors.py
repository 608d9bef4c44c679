"""Collectors: how a learner's batch is gathered from the env, as whole episodes or as a fixed number
of env steps that cross episode boundaries (as SB3's ``collect_rollouts`` does).

Both step the env through :meth:`BaseKernelActorCritic.step_env
<sb3_rkhs.common.base.BaseKernelActorCritic.step_env>`, which keeps SB3's protocol (step count,
callback, ``rollout/*`` statistics); :func:`collect_episodes` also serves the rollout line search.
"""

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback

from sb3_rkhs.common.constants import SEED_BOUND
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.validation import check_int

if TYPE_CHECKING:
    from sb3_rkhs.common.base import BaseKernelActorCritic

#: ``n_steps="auto"``: about min(AUTO_BATCH_MAX, max(AUTO_BATCH_MIN, budget // AUTO_UPDATES)) env steps per
#: batch, evened out so that the batches fill the budget
AUTO_BATCH_MAX = 1024
AUTO_BATCH_MIN = 256
AUTO_UPDATES = 40


def collect_episodes(
    algo: "BaseKernelActorCritic",
    callback: BaseCallback,
    n_episodes: int,
    act: Callable[[np.ndarray], np.ndarray],
    learning: bool = True,
    seed: int | None = None,
) -> EpisodeBatch | None:
    """Run the env until every sub-env has completed its share of whole episodes.

    Every call starts from ``env.reset()`` with the env seeded from the algorithm's generator, so
    the episodes (env noise included) are a function of the saved generator state: resuming from a
    saved model reproduces an uninterrupted run. Each sub-env records its first
    ⌈n_episodes / n_envs⌉ episodes; steps it takes while waiting for the others are real
    interactions (counted) but not recorded.

    :param algo: the learner (its env, generator and step protocol)
    :param callback: the learn() callback
    :param n_episodes: episodes to collect
    :param act: maps an (n_envs, d) float64 observation batch to unclipped (n_envs, m) actions
    :param learning: whether these episodes feed ``rollout/*`` statistics (False for line search)
    :param seed: env seed for this call (None draws one from the algorithm's generator); the
        rollout line search gives every candidate the same seed (common random numbers)
    :return: the episodes, or None if the callback asked to stop
    """
    assert algo.env is not None and algo._rng is not None
    env = algo.env
    n_envs = env.num_envs
    quota = -(-n_episodes // n_envs)
    env.seed(int(algo._rng.integers(SEED_BOUND)) if seed is None else seed)
    last_obs = np.asarray(env.reset(), dtype=np.float64)
    algo._last_obs = last_obs
    algo._last_episode_starts = np.ones(n_envs, dtype=bool)
    if not np.all(np.isfinite(last_obs)):
        raise ValueError(
            f"the environment returned a non-finite observation from reset() at env step {algo.num_timesteps}; "
            "training stopped and the policy was left as it was before this batch"
        )
    done_count = np.zeros(n_envs, dtype=int)
    t_in_episode = np.zeros(n_envs, dtype=int)
    record_obs, record_act, record_rew, record_mask, record_ep, record_t = [], [], [], [], [], []
    obs_space = algo.observation_space
    assert isinstance(obs_space, spaces.Box)
    final_obs = np.zeros((n_envs, quota, obs_space.shape[0]))
    terminated = np.zeros((n_envs, quota), dtype=bool)
    while np.any(done_count < quota):
        obs = last_obs
        actions = act(obs)
        stepped = algo.step_env(callback, actions, learning)
        if stepped is None:
            algo._last_episode_starts = np.zeros(n_envs, dtype=bool)
            return None
        new_obs, rewards, dones, infos = stepped
        recording = done_count < quota
        record_obs.append(obs)
        record_act.append(actions)
        record_rew.append(rewards)
        record_mask.append(recording)
        record_ep.append(done_count.copy())
        record_t.append(t_in_episode.copy())
        t_in_episode += 1
        for e in np.flatnonzero(dones):
            if recording[e]:
                final_obs[e, done_count[e]] = infos[e]["terminal_observation"]
                terminated[e, done_count[e]] = not infos[e].get("TimeLimit.truncated", False)
            done_count[e] += 1
            t_in_episode[e] = 0
        last_obs = new_obs
    # (T, n_envs, ...) -> env-major, time-minor order, so that each episode is contiguous
    mask = np.stack(record_mask, axis=1)
    episode = (np.arange(n_envs)[:, None] * quota + np.stack(record_ep, axis=1))[mask]
    return EpisodeBatch(
        observations=np.stack(record_obs, axis=1)[mask],
        actions=np.stack(record_act, axis=1)[mask],
        rewards=np.stack(record_rew, axis=1)[mask],
        episode_ids=episode,
        timesteps=np.stack(record_t, axis=1)[mask],
        terminated=terminated.reshape(-1),
        final_observations=final_obs.reshape(n_envs * quota, -1),
    )


def collect_steps(
    algo: "BaseKernelActorCritic", callback: BaseCallback, n_steps: int, bootstrap_truncated: bool
) -> EpisodeBatch | None:
    """Run ``n_steps`` steps on every sub-env, continuing its current episode, as SB3's
    ``collect_rollouts`` does.

    The batch holds each sub-env's episode segments: one per episode that ended in it, and one
    for the episode still running at its end (not terminated, so the critic bootstraps it
    with V at the next observation, where the next batch continues it).

    :param algo: the learner (its env, generator, policy and step protocol)
    :param callback: the learn() callback
    :param n_steps: steps per sub-env
    :param bootstrap_truncated: a time limit is bootstrapped with V (True) or taken as the end (False)
    :return: the segments, or None if the callback asked to stop
    """
    assert algo.env is not None and algo._rng is not None and algo._last_obs is not None
    env, rng = algo.env, algo._rng
    n_envs = env.num_envs
    obs_space, action_space = algo.observation_space, algo.action_space
    assert isinstance(obs_space, spaces.Box) and isinstance(action_space, spaces.Box)
    d = obs_space.shape[0]
    observations = np.zeros((n_steps, n_envs, d))
    actions = np.zeros((n_steps, n_envs, action_space.shape[0]))
    rewards = np.zeros((n_steps, n_envs))
    ends = np.zeros((n_steps, n_envs), dtype=bool)
    ended_terminal = np.zeros((n_steps, n_envs), dtype=bool)
    final_obs = np.zeros((n_steps, n_envs, d))
    last_obs = np.asarray(algo._last_obs, dtype=np.float64)
    for t in range(n_steps):
        observations[t] = last_obs
        actions[t] = algo.policy.sample(last_obs, rng)
        stepped = algo.step_env(callback, actions[t])
        if stepped is None:
            return None
        new_obs, rewards[t], dones, infos = stepped
        ends[t] = dones
        for e in np.flatnonzero(dones):
            final_obs[t, e] = infos[e]["terminal_observation"]
            ended_terminal[t, e] = not (infos[e].get("TimeLimit.truncated", False) and bootstrap_truncated)
        last_obs = new_obs
    # the running episodes end their segments at the batch's end, cut (not terminated)
    cut = ~ends[-1]
    ends[-1] = True
    final_obs[-1, cut] = last_obs[cut]
    # (T, n_envs) -> env-major, time-minor order; a segment ends at each end flag
    flat_ends = ends.T.reshape(-1)
    segment = np.concatenate([[0], np.cumsum(flat_ends)[:-1]])
    starts = np.flatnonzero(np.concatenate([[True], flat_ends[:-1]]))
    timesteps = np.arange(flat_ends.size) - np.repeat(starts, np.diff(np.append(starts, flat_ends.size)))
    return EpisodeBatch(
        observations=observations.transpose(1, 0, 2).reshape(-1, d),
        actions=actions.transpose(1, 0, 2).reshape(n_envs * n_steps, -1),
        rewards=rewards.T.reshape(-1),
        episode_ids=segment,
        timesteps=timesteps,
        terminated=ended_terminal.T.reshape(-1)[flat_ends],
        final_observations=final_obs.transpose(1, 0, 2).reshape(-1, d)[flat_ends],
    )


class EpisodeCollector:
    """Batches of ``n_episodes`` whole episodes, each started from ``env.reset()`` (the paper's batches).

    :param n_episodes: episodes per batch (rounded up to a multiple of the number of envs)
    """

    whole_episodes = True

    def __init__(self, n_episodes: int) -> None:
        self.n_episodes = check_int("n_episodes", n_episodes, 1)

    def plan(self, budget: int, n_envs: int) -> int:
        """Steps per env of each batch: not fixed for whole episodes (0)."""
        return 0

    def collect(self, algo: "BaseKernelActorCritic", callback: BaseCallback) -> EpisodeBatch | None:
        """One batch with the current stochastic policy (None if the callback stopped training)."""
        rng = algo._rng
        assert rng is not None
        return collect_episodes(algo, callback, self.n_episodes, lambda obs: algo.policy.sample(obs, rng))


class StepCollector:
    """Batches of a fixed number of env steps per env; episodes cross batch boundaries.

    :param n_steps: env steps per env per batch, or ``"auto"`` (see :meth:`plan`)
    :param bootstrap_truncated: a time limit is bootstrapped with V (True) or taken as the end (False)
    """

    whole_episodes = False

    def __init__(self, n_steps: int | str, bootstrap_truncated: bool) -> None:
        if n_steps != "auto":
            check_int("n_steps", n_steps, 1)
        self.n_steps = n_steps
        self.bootstrap_truncated = bootstrap_truncated

    def plan(self, budget: int, n_envs: int) -> int:
        """Env steps per env of each batch of a learn() call with ``budget`` steps.

        ``n_steps="auto"`` aims at batches of b = min(1024, max(256, budget // 40)) steps over all
        envs, so that a short run still makes about 40 updates, then evens them out: k = ⌈budget / b⌉
        batches of ⌈budget / k⌉ steps, so that learn() ends within k steps of the budget (a fixed b
        could overshoot by almost a whole batch). An integer ``n_steps`` is taken as it is, as in
        SB3's PPO.

        :param budget: env steps this learn() call trains for
        :param n_envs: the number of envs
        """
        if self.n_steps == "auto":
            budget = max(1, budget)
            aim = min(AUTO_BATCH_MAX, max(AUTO_BATCH_MIN, budget // AUTO_UPDATES))
            n_batches = -(-budget // aim)
            return max(1, -(-budget // (n_batches * n_envs)))
        return int(self.n_steps)

    def collect(self, algo: "BaseKernelActorCritic", callback: BaseCallback) -> EpisodeBatch | None:
        """One batch of ``algo._steps_per_env`` steps per env (None if the callback stopped training)."""
        return collect_steps(algo, callback, algo._steps_per_env, self.bootstrap_truncated)

"""Learning curves with honest step counts, shared by the sweep runner and the benchmark scripts.

The evaluation episodes run on a separate env with the deterministic policy (the mean), are not
used for learning and are therefore not counted; every env step that training takes, line-search
episodes included, is in ``model.num_timesteps``. Wall seconds exclude evaluation time.
"""

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm


def episode_returns(
    model: BaseAlgorithm, envs: gym.Env | Sequence[gym.Env], n_episodes: int, gamma: float, seed: int
) -> np.ndarray:
    """Undiscounted and discounted (γ) returns of the deterministic policy, one row per episode: (n_episodes, 2).

    Episode ``i`` is reset with ``seed + i``. With several envs, episodes run in lockstep, one per
    env, and each step calls ``model.predict`` once on the batch of observations of the episodes
    still running; the result is that of running the episodes one after the other (the same seeds
    and actions, up to floating-point summation order in a batched ``predict``), many times faster
    when the policy is cheap and the episodes are many. Noisy tasks need many episodes: one
    MountainCar episode's return has a standard deviation of about 13 (more than half the optimum's
    20.7), so 50 episodes estimate a policy's expected return only to ±1.8.

    A model trained on a ``VecNormalize`` env sees the observations normalised by its (frozen)
    running statistics, as it did in training; the returns are the env's own rewards.

    :param model: the trained (or training) model; anything with SB3's ``predict`` and
        ``get_vec_normalize_env`` will do
    :param envs: one or several unnormalised evaluation envs of the same task
    :param n_episodes: episodes to run
    :param gamma: discount of the discounted return
    :param seed: seed of the first episode
    """
    envs = [envs] if isinstance(envs, gym.Env) else list(envs)
    if not envs:
        raise ValueError("evaluate needs at least one evaluation env")
    normalizer = model.get_vec_normalize_env()
    returns = np.zeros((n_episodes, 2))
    for first in range(0, n_episodes, len(envs)):
        episodes = np.arange(first, min(first + len(envs), n_episodes))
        obs = np.stack([envs[j].reset(seed=seed + int(i))[0] for j, i in enumerate(episodes)])
        running = np.ones(episodes.size, dtype=bool)
        weight = 1.0
        while np.any(running):
            active = np.flatnonzero(running)
            batch = obs[active] if normalizer is None else normalizer.normalize_obs(obs[active])
            actions, _ = model.predict(batch, deterministic=True)
            for j, action in zip(active, actions, strict=True):
                obs[j], step_reward, terminated, truncated, _ = envs[j].step(action)
                reward = float(step_reward)
                returns[episodes[j]] += (reward, weight * reward)
                running[j] = not (terminated or truncated)
            weight *= gamma
    return returns


def evaluate(
    model: BaseAlgorithm, envs: gym.Env | Sequence[gym.Env], n_episodes: int, gamma: float, seed: int
) -> tuple[float, float]:
    """Mean undiscounted and discounted (γ) return of the deterministic policy over the episodes of
    :func:`episode_returns` (same arguments)."""
    undiscounted, discounted = episode_returns(model, envs, n_episodes, gamma, seed).mean(axis=0)
    return float(undiscounted), float(discounted)


def iteration_of(model: BaseAlgorithm) -> int:
    """The model's count of policy updates so far.

    The package's actor-critics count iterations (``_n_iterations``: one batch of episodes, one
    gradient step); PPO and A2C count rollout-and-update cycles (SB3's ``time/iterations``, that is
    ``_n_updates / n_epochs``); off-policy algorithms such as SAC count gradient steps (``_n_updates``).

    :param model: the model
    """
    if hasattr(model, "_n_iterations"):
        return int(model._n_iterations)
    n_updates = int(getattr(model, "_n_updates", 0))
    if isinstance(model, OnPolicyAlgorithm):
        return n_updates // int(getattr(model, "n_epochs", 1))
    return n_updates


@dataclass
class Curve:
    """One run's learning curve: env steps, iterations, wall seconds of training, and evaluated returns."""

    steps: list[int] = field(default_factory=list)
    seconds: list[float] = field(default_factory=list)
    undiscounted: list[float] = field(default_factory=list)
    discounted: list[float] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)

    def steps_to(self, threshold: float) -> int | None:
        """First env-step count at which the undiscounted evaluation reached ``threshold``.

        :param threshold: the return to reach
        """
        for steps, value in zip(self.steps, self.undiscounted, strict=True):
            if value >= threshold:
                return steps
        return None


class CurveCallback(BaseCallback):
    """Evaluate every ``eval_every`` env steps (checked at rollout starts, i.e. between updates) and at the end.

    :param env_id: Gymnasium id of the evaluation env
    :param eval_every: env steps between evaluations
    :param n_episodes: evaluation episodes per point
    :param gamma: discount of the discounted return
    :param seed: seed of the first evaluation episode (the same start states at every point)
    :param env_kwargs: keyword arguments of ``gym.make`` (the training env's)
    :param wrapper: wrapper applied to the evaluation env (the training env's ``env_wrapper``)
    :param max_parallel: at most this many evaluation envs run their episodes in lockstep (see :func:`evaluate`)
    """

    def __init__(
        self,
        env_id: str,
        eval_every: int,
        n_episodes: int,
        gamma: float,
        seed: int,
        env_kwargs: dict[str, Any] | None = None,
        wrapper: Callable[[gym.Env], gym.Env] | None = None,
        max_parallel: int = 100,
    ) -> None:
        super().__init__()
        if max_parallel < 1:
            raise ValueError(f"max_parallel must be a positive number of evaluation envs, got {max_parallel}")
        self.eval_envs = []
        for _ in range(max(1, min(n_episodes, max_parallel))):
            env = gym.make(env_id, **(env_kwargs or {}))
            self.eval_envs.append(env if wrapper is None else wrapper(env))
        self.eval_every = eval_every
        self.n_episodes = n_episodes
        self.gamma = gamma
        self.seed = seed
        self.curve = Curve()
        self._next = 0
        self._eval_seconds = 0.0
        self._start = 0.0

    def _on_training_start(self) -> None:
        self._start = time.perf_counter()

    def record(self) -> None:
        """Evaluate now and append the point (replacing a point already taken at the same step count)."""
        t0 = time.perf_counter()
        u, d = evaluate(self.model, self.eval_envs, self.n_episodes, self.gamma, self.seed)
        self._eval_seconds += time.perf_counter() - t0
        curve = self.curve
        if curve.steps and curve.steps[-1] == self.model.num_timesteps:
            for values in (curve.steps, curve.seconds, curve.undiscounted, curve.discounted, curve.iterations):
                values.pop()
        curve.steps.append(int(self.model.num_timesteps))
        curve.iterations.append(iteration_of(self.model))
        curve.seconds.append(time.perf_counter() - self._start - self._eval_seconds)
        curve.undiscounted.append(u)
        curve.discounted.append(d)

    def _on_rollout_start(self) -> None:
        if self.model.num_timesteps >= self._next:
            self.record()
            self._next = self.model.num_timesteps + self.eval_every

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        self.record()

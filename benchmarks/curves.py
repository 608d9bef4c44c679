"""Learning curves with honest step counts, shared by the benchmark scripts.

The evaluation episodes run on a separate env with the deterministic policy (the mean), are not
used for learning and are therefore not counted; every env step that training takes, line-search
episodes included, is in ``model.num_timesteps``. Wall seconds exclude evaluation time.
"""

import time
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback


def evaluate(model, env: gym.Env, n_episodes: int, gamma: float, seed: int) -> tuple[float, float]:
    """Mean undiscounted and discounted (γ) return of the deterministic policy from the start state."""
    undiscounted, discounted = [], []
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=seed + episode)
        done, total, disc, t = False, 0.0, 0.0, 0
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += reward
            disc += gamma**t * reward
            t += 1
            done = terminated or truncated
        undiscounted.append(total)
        discounted.append(disc)
    return float(np.mean(undiscounted)), float(np.mean(discounted))


@dataclass
class Curve:
    """One run's learning curve: env steps, wall seconds of training, and evaluated returns."""

    steps: list[int] = field(default_factory=list)
    seconds: list[float] = field(default_factory=list)
    undiscounted: list[float] = field(default_factory=list)
    discounted: list[float] = field(default_factory=list)

    def steps_to(self, threshold: float) -> int | None:
        """First env-step count at which the undiscounted evaluation reached ``threshold``."""
        for steps, value in zip(self.steps, self.undiscounted):
            if value >= threshold:
                return steps
        return None


class CurveCallback(BaseCallback):
    """Evaluate every ``eval_every`` env steps (checked at rollout starts, i.e. between updates)."""

    def __init__(self, env_id: str, eval_every: int, n_episodes: int, gamma: float, seed: int) -> None:
        super().__init__()
        self.eval_env = gym.make(env_id)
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
        t0 = time.perf_counter()
        u, d = evaluate(self.model, self.eval_env, self.n_episodes, self.gamma, self.seed)
        self._eval_seconds += time.perf_counter() - t0
        self.curve.steps.append(int(self.model.num_timesteps))
        self.curve.seconds.append(time.perf_counter() - self._start - self._eval_seconds)
        self.curve.undiscounted.append(u)
        self.curve.discounted.append(d)

    def _on_rollout_start(self) -> None:
        if self.model.num_timesteps >= self._next:
            self.record()
            self._next = self.model.num_timesteps + self.eval_every

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        self.record()

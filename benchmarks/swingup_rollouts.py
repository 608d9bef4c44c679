"""How saved swing-up policies swing up: deterministic rollouts of rkhs/PendulumSwingup-v0.

For each model, over fixed start states (the sweep's deterministic evaluation, episode i reset
with seed first-seed + i): the mean undiscounted and discounted return (the
model's γ), the steps until the pendulum first comes within 0.3 rad of upright (median and
interquartile range), the share of the remaining steps it stays there, and the number of
direction reversals of θ before it first gets there (how many swings it takes).

    python benchmarks/log_run.py --env rkhs/PendulumSwingup-v0 --algo rkhs2 --set paper --seed 1 --out logs/swing1
    python benchmarks/swingup_rollouts.py logs/swing0/model.zip logs/swing1/model.zip
"""

import argparse
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

import sb3_rkhs  # noqa: F401  (registers the envs)
from sb3_rkhs import PaperRKHSActorCritic
from sb3_rkhs.experiments.curves import episode_returns

#: within this many radians of upright counts as "up"
UP = 0.3


class AngleRecorder(gym.Wrapper):
    """Records θ (observation 0) in which each action is taken, one list per episode since creation."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.episodes: list[list[float]] = []

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.episodes.append([float(obs[0])])
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if not (terminated or truncated):  # the final observation has no action taken in it
            self.episodes[-1].append(float(obs[0]))
        return obs, reward, terminated, truncated, info


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("models", nargs="+", help="saved PaperRKHSActorCritic models (.zip)")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--first-seed", type=int, default=20000, help="reset seeds first-seed .. first-seed+episodes-1")
    args = parser.parse_args()
    for path in args.models:
        model = PaperRKHSActorCritic.load(path)
        recorder = AngleRecorder(gym.make("rkhs/PendulumSwingup-v0"))
        returns = episode_returns(model, recorder, args.episodes, model.gamma, args.first_seed)
        first, held, reversals = [], [], []
        for episode in recorder.episodes:
            thetas = np.array(episode)
            up = np.flatnonzero(np.abs(thetas) < UP)
            reach = int(up[0]) if up.size else len(thetas)
            first.append(reach)
            held.append(float(np.mean(np.abs(thetas[reach:]) < UP)) if up.size else 0.0)
            direction = np.sign(np.diff(thetas[: reach + 1]))
            reversals.append(int(np.sum(direction[1:] != direction[:-1])))
        q1, q3 = np.percentile(first, [25, 75])
        print(
            f"{path}: undiscounted {returns[:, 0].mean():.1f}, discounted {returns[:, 1].mean():.2f}, "
            f"steps to |theta| < {UP}: median {np.median(first):.0f} (IQR {q1:.0f}-{q3:.0f}), "
            f"share held after {np.mean(held):.3f}, reversals before: median {np.median(reversals):.0f}"
        )


if __name__ == "__main__":
    main()

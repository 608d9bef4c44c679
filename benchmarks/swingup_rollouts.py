"""How saved swing-up policies swing up: deterministic rollouts of rkhs/PendulumSwingup-v0.

For each model, over fixed start states: the mean undiscounted and discounted return (the
model's γ), the steps until the pendulum first comes within 0.3 rad of upright (median and
interquartile range), the share of the remaining steps it stays there, and the number of
direction reversals of θ before it first gets there (how many swings it takes).

    python benchmarks/log_run.py --env rkhs/PendulumSwingup-v0 --algo rkhs2 --set paper --seed 1 --out logs/swing1
    python benchmarks/swingup_rollouts.py logs/swing0/model.zip logs/swing1/model.zip
"""

import argparse

import gymnasium as gym
import numpy as np

import sb3_rkhs  # noqa: F401  (registers the envs)
from sb3_rkhs import PaperRKHSActorCritic

#: within this many radians of upright counts as "up"
UP = 0.3


def rollout(model: PaperRKHSActorCritic, env: gym.Env, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """One deterministic episode from ``env.reset(seed=seed)``: (θ per step, reward per step)."""
    obs, _ = env.reset(seed=seed)
    thetas, rewards, done = [], [], False
    while not done:
        thetas.append(float(obs[0]))
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, _ = env.step(action)
        rewards.append(float(reward))
        done = terminated or truncated
    return np.array(thetas), np.array(rewards)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("models", nargs="+", help="saved PaperRKHSActorCritic models (.zip)")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--first-seed", type=int, default=20000, help="reset seeds first-seed .. first-seed+episodes-1")
    args = parser.parse_args()
    env = gym.make("rkhs/PendulumSwingup-v0")
    for path in args.models:
        model = PaperRKHSActorCritic.load(path)
        first, held, undiscounted, discounted, reversals = [], [], [], [], []
        for seed in range(args.first_seed, args.first_seed + args.episodes):
            thetas, rewards = rollout(model, env, seed)
            up = np.flatnonzero(np.abs(thetas) < UP)
            reach = int(up[0]) if up.size else len(thetas)
            first.append(reach)
            held.append(float(np.mean(np.abs(thetas[reach:]) < UP)) if up.size else 0.0)
            undiscounted.append(rewards.sum())
            discounted.append(float(np.sum(model.gamma ** np.arange(len(rewards)) * rewards)))
            direction = np.sign(np.diff(thetas[: reach + 1]))
            reversals.append(int(np.sum(direction[1:] != direction[:-1])))
        q1, q3 = np.percentile(first, [25, 75])
        print(
            f"{path}: undiscounted {np.mean(undiscounted):.1f}, discounted {np.mean(discounted):.2f}, "
            f"steps to |theta| < {UP}: median {np.median(first):.0f} (IQR {q1:.0f}-{q3:.0f}), "
            f"share held after {np.mean(held):.3f}, reversals before: median {np.median(reversals):.0f}"
        )


if __name__ == "__main__":
    main()

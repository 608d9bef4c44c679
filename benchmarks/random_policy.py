"""Mean return of a uniformly random policy on each rkhs/* environment (a floor for every learner).

python benchmarks/random_policy.py --episodes 100
"""

import argparse
import time

import gymnasium as gym
import numpy as np

from sb3_rkhs.envs import ENV_SPECS


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--gamma", type=float, default=0.99)
    args = parser.parse_args()
    print(f"uniform random actions, {args.episodes} episodes per env, seed {args.seed}\n")
    print(f"{'env':<26} {'undiscounted':>18} {'discounted':>18} {'mean length':>12} {'seconds':>8}")
    for env_id in ENV_SPECS:
        env = gym.make(env_id)
        env.action_space.seed(args.seed)
        start = time.perf_counter()
        totals, discs, lengths = [], [], []
        for episode in range(args.episodes):
            env.reset(seed=args.seed + episode)
            done, total, disc, t = False, 0.0, 0.0, 0
            while not done:
                _, reward, terminated, truncated, _ = env.step(env.action_space.sample())
                total += reward
                disc += args.gamma**t * reward
                t += 1
                done = terminated or truncated
            totals.append(total)
            discs.append(disc)
            lengths.append(t)
        se = lambda x: np.std(x, ddof=1) / np.sqrt(len(x))  # noqa: E731
        print(
            f"{env_id:<26} {np.mean(totals):>9.3f} ± {se(totals):<6.3f} {np.mean(discs):>9.3f} ± {se(discs):<6.3f} "
            f"{np.mean(lengths):>12.1f} {time.perf_counter() - start:>8.1f}"
        )


if __name__ == "__main__":
    main()

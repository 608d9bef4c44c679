"""Long-run health of RKHSActorCritic: a 1M-step Toy run with the defaults.

Checks, and prints, that the number of centres never exceeds the budget, that memory (resident set
size) stays flat once the budget is reached, and that the time per iteration does not grow.

    python benchmarks/long_run.py --timesteps 1000000
"""

import argparse
import os
import sys
import time

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from sb3_rkhs import RKHSActorCritic

PAGE = os.sysconf("SC_PAGE_SIZE")


def rss_mib() -> float:
    """Current resident set size of this process, in MiB (Linux /proc)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * PAGE / 2**20


class Health(BaseCallback):
    """Per iteration: centres, RSS and wall seconds."""

    def __init__(self) -> None:
        super().__init__()
        self.centres: list[int] = []
        self.rss: list[float] = []
        self.seconds: list[float] = []
        self.steps: list[int] = []
        self._last = 0.0

    def _on_training_start(self) -> None:
        self._last = time.perf_counter()

    def _on_rollout_start(self) -> None:
        now = time.perf_counter()
        if self.model.policy.expansion is not None and self.model.num_timesteps > 0:
            self.centres.append(self.model.policy.n_centres)
            self.rss.append(rss_mib())
            self.seconds.append(now - self._last)
            self.steps.append(self.model.num_timesteps)
        self._last = now

    def _on_step(self) -> bool:
        return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=1_000_000)
    parser.add_argument("--env", default="rkhs/Toy-v0")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    model = RKHSActorCritic("RKHSPolicy", args.env, seed=args.seed)
    health = Health()
    start = time.perf_counter()
    model.learn(args.timesteps, callback=health, log_interval=None)
    total = time.perf_counter() - start
    centres, rss, secs = np.array(health.centres), np.array(health.rss), np.array(health.seconds)
    n = len(secs)
    tenth = max(1, n // 10)
    print(
        f"{args.env}: {model.num_timesteps} env steps, {n} iterations in {total:.0f} s "
        f"({model.num_timesteps / total:.0f} steps/s)"
    )
    print(
        f"centres: max {centres.max()} (budget {model.max_centres}), final {centres[-1]}: "
        f"{'PASS' if centres.max() <= model.max_centres else 'FAIL'}"
    )
    marks = [tenth - 1, n // 4, n // 2, 3 * n // 4, n - 1]
    print("RSS MiB at 10/25/50/75/100% of the run: " + ", ".join(f"{rss[i]:.1f}" for i in marks))
    growth = rss[-1] - rss[tenth - 1]
    print(f"RSS growth from 10% to the end: {growth:+.1f} MiB: {'PASS (flat)' if growth < 20 else 'FAIL'}")
    monitor = model.env.envs[0]
    history = [monitor.episode_returns, monitor.episode_lengths, monitor.episode_times]
    held = sum(sys.getsizeof(h) + sum(sys.getsizeof(x) for x in h) for h in history) / 2**20
    print(
        f"of which SB3's Monitor keeps every episode's return, length and time: {len(history[0])} episodes, "
        f"{held:.1f} MiB"
    )
    first, last = np.median(secs[:tenth]), np.median(secs[-tenth:])
    print(
        f"median seconds per iteration, first 10%: {first * 1e3:.1f} ms, last 10%: {last * 1e3:.1f} ms, "
        f"ratio {last / first:.2f}: {'PASS' if last / first < 1.25 else 'FAIL'}"
    )


if __name__ == "__main__":
    main()

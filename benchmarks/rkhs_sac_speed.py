"""Speed of RKHSSAC against SB3's SAC, measured in one run on the same machine.

Prints, for each task:

1. training throughput in env steps per second (``learn`` of ``--timesteps`` steps after the same
   warm-up, gradient steps included), both with their defaults, one torch thread and one BLAS
   thread, one after the other (target: RKHSSAC ≥ SAC);
2. ``predict`` latency for one observation (deterministic), RKHSSAC with its dictionary at the
   default budget of 500 centres against SAC's default actor (target: ≤ 0.5× SAC's).

    python benchmarks/rkhs_sac_speed.py [--envs Pendulum-v1,HalfCheetah-v5] [--timesteps 3000]
"""

import argparse
import time

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import SAC
from threadpoolctl import threadpool_limits

from sb3_rkhs import RKHSSAC
from sb3_rkhs.experiments.timing import best_time


def throughput(model, timesteps: int) -> float:
    """Env steps per second of ``learn(timesteps)`` after the warm-up already done."""
    start = time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False)
    return timesteps / (time.perf_counter() - start)


def measure(env_id: str, timesteps: int) -> str:
    """The figures of one task, as a line."""
    kernel = RKHSSAC("RKHSSACPolicy", env_id, seed=0, centre_interval=1)
    sac = SAC("MlpPolicy", env_id, seed=0, device="cpu")
    kernel.learn(600)  # warm-up: 100 random steps, then 500 gradient steps fill the dictionary
    sac.learn(600)
    kernel.centre_interval = 20  # back to the default growth for the timed part
    f_kernel, f_sac = throughput(kernel, timesteps), throughput(sac, timesteps)
    obs = np.asarray(gym.make(env_id).reset(seed=0)[0], dtype=np.float64)
    t_kernel = best_time(lambda: kernel.predict(obs, deterministic=True), 5, 2000)
    t_sac = best_time(lambda: sac.predict(obs, deterministic=True), 5, 2000)
    return (
        f"{env_id}: training {f_kernel:.1f} env steps/s (RKHSSAC, {kernel.actor.n_centres} centres) vs "
        f"{f_sac:.1f} (SAC): ratio {f_kernel / f_sac:.2f} (target >= 1); predict {1e6 * t_kernel:.0f} us vs "
        f"{1e6 * t_sac:.0f} us: ratio {t_kernel / t_sac:.2f} (target <= 0.5)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--envs", default="Pendulum-v1,HalfCheetah-v5", help="comma-separated Gymnasium ids")
    parser.add_argument("--timesteps", type=int, default=3000, help="timed training steps per algorithm")
    args = parser.parse_args()
    th.set_num_threads(1)
    with threadpool_limits(limits=1):
        for env_id in args.envs.split(","):
            print(measure(env_id, args.timesteps), flush=True)


if __name__ == "__main__":
    main()

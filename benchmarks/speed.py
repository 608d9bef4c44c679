"""Speed of RKHSActorCritic against SB3's PPO, measured in one run on the same machine.

Prints four figures and their targets:
1. ``predict`` latency for one observation: RKHSActorCritic with 100 centres vs PPO's MlpPolicy (≤ 0.3×);
   PPO is timed with torch's default thread count and with one thread, and its faster figure is used;
2. training throughput in env steps per second, updates included, on Toy and Pendulum swing-up,
   vs PPO with default settings (≥ 1×);
3. KMP cost as the number of points grows (N = 1k, 4k, 16k; 100 centres; m = 3): time(4N)/time(N) ≤ 5;
4. peak memory over a long Toy run: see ``benchmarks/long_run.py`` (flat once the budget is reached).

    python benchmarks/speed.py
"""

import argparse
import time

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import PPO

from sb3_rkhs import RKHSActorCritic
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.experiments.timing import best_time
from sb3_rkhs.kernels import ScalarKernel, SeparableKernel
from sb3_rkhs.matching_pursuit import fit_expansion


def predict_latency() -> tuple[float, float]:
    env = gym.make("rkhs/Quadcopter-v0")
    obs, _ = env.reset(seed=0)
    rkhs = RKHSActorCritic("RKHSPolicy", env, seed=0)
    rng = np.random.default_rng(0)
    low, high = env.observation_space.low, env.observation_space.high
    policy = rkhs.policy
    policy.initialize(np.zeros((1, obs.shape[0])))
    centres = rng.uniform(np.maximum(low, -5), np.minimum(high, 5), (100, obs.shape[0]))
    policy.expansion = KernelExpansion(policy.kernel, centres, rng.normal(size=(100, 3)))
    ppo = PPO("MlpPolicy", env, seed=0, device="cpu")
    t_rkhs = best_time(lambda: rkhs.predict(obs, deterministic=True), 5, 2000)
    default_threads = th.get_num_threads()
    t_ppo = np.inf
    for threads in sorted({default_threads, 1}):
        th.set_num_threads(threads)
        t_ppo = min(t_ppo, best_time(lambda: ppo.predict(obs, deterministic=True), 5, 2000))
    th.set_num_threads(default_threads)
    return t_rkhs, t_ppo


def throughput(env_id: str, timesteps: int) -> tuple[float, float]:
    """Env steps per second of RKHSActorCritic and of the faster of PPO with torch's default thread
    count and PPO with one torch thread (so that PPO is not handicapped by thread oversubscription)."""
    rkhs = RKHSActorCritic("RKHSPolicy", env_id, seed=0)
    start = time.perf_counter()
    rkhs.learn(timesteps)
    f_rkhs = rkhs.num_timesteps / (time.perf_counter() - start)
    default_threads = th.get_num_threads()
    f_ppo = 0.0
    for threads in sorted({default_threads, 1}):
        th.set_num_threads(threads)
        ppo = PPO("MlpPolicy", env_id, seed=0, device="cpu")
        start = time.perf_counter()
        ppo.learn(timesteps)
        f_ppo = max(f_ppo, ppo.num_timesteps / (time.perf_counter() - start))
    th.set_num_threads(default_threads)
    return f_rkhs, f_ppo


def kmp_time(n_points: int, repeats: int = 3) -> float:
    rng = np.random.default_rng(0)
    kernel = SeparableKernel(ScalarKernel("rbf", 0.5), action_dim=3)
    X = rng.uniform(-2, 2, (n_points, 4))
    true = KernelExpansion(kernel, rng.uniform(-2, 2, (300, 4)), rng.normal(size=(300, 3)))
    Y = true(X)
    return best_time(
        lambda: fit_expansion(
            kernel, X, Y, max_centres=100, max_points=None, max_candidates=1000, rng=np.random.default_rng(1)
        ),
        repeats,
        1,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--toy-steps", type=int, default=20_000)
    parser.add_argument("--pendulum-steps", type=int, default=40_000)
    args = parser.parse_args()

    t_rkhs, t_ppo = predict_latency()
    ratio = t_rkhs / t_ppo
    print(
        f"1. predict latency (1 obs, 13-D quadcopter obs, 100 centres): RKHS {t_rkhs * 1e6:.1f} us, PPO "
        f"{t_ppo * 1e6:.1f} us, "
        f"ratio {ratio:.2f} (target <= 0.3): {'PASS' if ratio <= 0.3 else 'FAIL'}"
    )
    for env_id, steps in (("rkhs/Toy-v0", args.toy_steps), ("rkhs/PendulumSwingup-v0", args.pendulum_steps)):
        f_rkhs, f_ppo = throughput(env_id, steps)
        ratio = f_rkhs / f_ppo
        print(
            f"2. training throughput on {env_id} ({steps} steps, updates included): RKHS {f_rkhs:.0f} steps/s, "
            f"PPO {f_ppo:.0f} steps/s, ratio {ratio:.2f} (target >= 1): {'PASS' if ratio >= 1 else 'FAIL'}"
        )
    times = {n: kmp_time(n) for n in (1000, 4000, 16000)}
    r1, r2 = times[4000] / times[1000], times[16000] / times[4000]
    print(
        f"3. KMP (100 centres, m=3, 1000 candidates): N=1k {times[1000]:.3f} s, 4k {times[4000]:.3f} s, 16k "
        f"{times[16000]:.3f} s; "
        f"time(4N)/time(N) = {r1:.2f}, {r2:.2f} (target <= 5): {'PASS' if max(r1, r2) <= 5 else 'FAIL'}"
    )
    print("4. peak memory over a 1M-step Toy run: python benchmarks/long_run.py --timesteps 1000000")


if __name__ == "__main__":
    main()

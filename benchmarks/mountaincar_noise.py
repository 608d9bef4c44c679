"""How many evaluation episodes MountainCar needs, and whether 50 centres can represent its optimum.

Prints three measurements:

1. The DP-optimal (greedy) policy's undiscounted return on the sweep's evaluation episodes
   (seeds 10000, 10001, ...): on the first 50 and on all ``--episodes``, with the per-episode
   standard deviation and the standard error. A fixed set of 50 episodes is a sample of the env
   noise; its mean can sit well away from the expectation.
2. The representation check: the DP policy's actions on the states of its own episodes (seeds
   0, 1, ...) fitted by kernel matching pursuit into an RKHS mean with the ``"range"`` RBF kernel
   (a tenth of each state range, as the zoo entry) and ``--centres`` centres, clipped to the action
   bounds, and evaluated on the same episodes as the DP policy (the paired difference has a much
   smaller error than either mean).
3. With ``--models``: saved RKHSActorCritic models evaluated on the same episodes.

    python benchmarks/mountaincar_noise.py
    python benchmarks/mountaincar_noise.py --models /tmp/mc_s0.zip,/tmp/mc_s1.zip
"""

import argparse
import time

import gymnasium as gym
import numpy as np
import optimum_dp

from sb3_rkhs.envs import REFERENCE_OPTIMA
from sb3_rkhs.experiments.curves import episode_returns
from sb3_rkhs.experiments.grid import EVAL_SEED
from sb3_rkhs.kernels import ScalarKernel, SeparableKernel
from sb3_rkhs.matching_pursuit import fit_expansion

ENV = "rkhs/MountainCar-v0"


class ClippedMean:
    """A deterministic policy s -> clip(f(s)) with SB3's ``predict`` interface, for :func:`episode_returns`.

    :param f: maps (n, d) states to (n, m) actions
    :param low: lower action bound
    :param high: upper action bound
    """

    def __init__(self, f, low: np.ndarray, high: np.ndarray) -> None:
        self.f, self.low, self.high = f, low, high

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, None]:
        return np.clip(self.f(np.asarray(obs, dtype=float)), self.low, self.high), None

    def get_vec_normalize_env(self) -> None:
        return None


def summary(name: str, returns: np.ndarray, reference: np.ndarray | None = None) -> str:
    """Mean on the first 50 and on all episodes, with the spread; the paired difference to ``reference``."""
    n = len(returns)
    line = (
        f"{name:<38} first 50: {returns[:50].mean():6.2f}   all {n}: {returns.mean():6.2f} +- "
        f"{returns.std(ddof=1) / np.sqrt(n):.2f} (episode std {returns.std(ddof=1):.1f})"
    )
    if reference is not None:
        diff = returns - reference
        line += f"   paired difference to DP {diff.mean():+.2f} +- {diff.std(ddof=1) / np.sqrt(n):.2f}"
    return line


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=1000, help="evaluation episodes (seeds 10000, ...)")
    parser.add_argument("--fit-episodes", type=int, default=200, help="DP episodes whose states the KMP fit uses")
    parser.add_argument("--centres", default="50,100", help="centre budgets of the representation check")
    parser.add_argument("--models", default="", help="comma-separated saved RKHSActorCritic models")
    args = parser.parse_args()
    start = time.perf_counter()
    problem = optimum_dp.mountain_car_problem(*optimum_dp.DEFAULTS["mountaincar"])
    values = optimum_dp.value_iteration(problem, optimum_dp.transition_matrix(problem), 1.0)
    dp = optimum_dp.greedy_returns(problem, values, 1.0, args.episodes, EVAL_SEED)[:, 0]
    print(f"undiscounted optimum (DP value from s0): {REFERENCE_OPTIMA[ENV]['undiscounted']}")
    print(summary("DP greedy policy", dp))

    _, states, actions = optimum_dp.greedy_episodes(problem, values, 1.0, args.fit_episodes, 0)
    env = gym.make(ENV)
    low, high = env.action_space.low, env.action_space.high
    envs = [gym.make(ENV) for _ in range(min(100, args.episodes))]
    bandwidth = 0.1 * (env.observation_space.high - env.observation_space.low)
    kernel = SeparableKernel(ScalarKernel("rbf", bandwidth.astype(float)), action_dim=1)
    for budget in map(int, args.centres.split(",")):
        # targets at twice the bang-bang actions, so that the clipped fit saturates where the DP does
        f = fit_expansion(
            kernel,
            states.reshape(-1, 2),
            2.0 * actions.reshape(-1, 1),
            max_centres=budget,
            rng=np.random.default_rng(0),
        )
        fitted = episode_returns(ClippedMean(f, low, high), envs, args.episodes, 1.0, EVAL_SEED)[:, 0]
        print(summary(f"KMP fit of the DP policy, {f.n_centres} centres", fitted, dp))

    if args.models:
        from sb3_rkhs import RKHSActorCritic

        for path in args.models.split(","):
            model = RKHSActorCritic.load(path)
            print(summary(path, episode_returns(model, envs, args.episodes, 1.0, EVAL_SEED)[:, 0], dp))
    print(f"total {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()

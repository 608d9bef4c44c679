"""Issue benchmark: RKHSActorCritic with the constructor's defaults on rkhs/Toy-v0.

Trains over several seeds with no hyperparameter passed (only the env and the seed), evaluates the
deterministic policy between updates, and prints per seed and as the median: env steps to reach 95%
of the undiscounted optimum (every training step counted), the final undiscounted and discounted
returns, and the training wall seconds.

    python benchmarks/toy_defaults.py --seeds 5 --timesteps 10000
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from curves import CurveCallback  # noqa: E402

from sb3_rkhs.envs import REFERENCE_OPTIMA  # noqa: E402
from sb3_rkhs import RKHSActorCritic  # noqa: E402

ENV = "rkhs/Toy-v0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--timesteps", type=int, default=10_000)
    parser.add_argument("--eval-every", type=int, default=200, help="env steps between evaluations")
    parser.add_argument("--eval-episodes", type=int, default=20)
    parser.add_argument("--target", type=float, default=0.95, help="fraction of the optimum")
    parser.add_argument(
        "--optimum", type=float, default=16.96,
        help="the optimum the target is a fraction of: SPEC's 16.96 by default, stricter than the DP's 16.90",
    )
    args = parser.parse_args()

    optimum = args.optimum
    threshold = args.target * optimum
    dp = REFERENCE_OPTIMA[ENV]
    print(f"{ENV}: RKHSActorCritic defaults, {args.seeds} seeds, {args.timesteps} env steps each")
    print(f"optimum {optimum} (DP: {dp['undiscounted']} undiscounted, {dp['discounted']} discounted); target {threshold:.2f}\n")
    print(f"{'seed':>4} {'steps to ' + format(args.target, '.0%'):>13} {'final undisc.':>14} {'final disc.':>12} {'% opt':>7} {'seconds':>8}")
    rows = []
    for seed in range(args.seeds):
        callback = CurveCallback(ENV, args.eval_every, args.eval_episodes, gamma=0.99, seed=10_000 + seed)
        model = RKHSActorCritic("RKHSPolicy", ENV, seed=seed)
        model.learn(args.timesteps, callback=callback)
        curve = callback.curve
        reached = curve.steps_to(threshold)
        rows.append((reached if reached is not None else np.inf, curve.undiscounted[-1], curve.discounted[-1], curve.seconds[-1]))
        print(
            f"{seed:>4} {str(reached) if reached is not None else 'not reached':>13} {curve.undiscounted[-1]:>14.2f} "
            f"{curve.discounted[-1]:>12.2f} {curve.undiscounted[-1] / optimum:>7.1%} {curve.seconds[-1]:>8.1f}"
        )
    med = np.median(np.array(rows), axis=0)
    print(
        f"{'med':>4} {med[0]:>13.0f} {med[1]:>14.2f} {med[2]:>12.2f} {med[1] / optimum:>7.1%} {med[3]:>8.1f}"
    )
    verdict = "PASS" if med[0] <= args.timesteps else "FAIL"
    print(f"\nmedian steps to {args.target:.0%} of optimum: {med[0]:.0f} (target <= {args.timesteps}): {verdict}")


if __name__ == "__main__":
    main()

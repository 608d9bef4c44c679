"""Training wall time of RKHSActorCritic's current defaults against the defaults before the running
advantage scale and the two-batch value fit, on one task and seed.

Run the two settings side by side, one process each, so that they share the machine alike:

    python benchmarks/defaults_timing.py --env Hopper-v5 --setting before &
    python benchmarks/defaults_timing.py --env Hopper-v5 --setting now &
    wait
"""

import argparse
import time

from sb3_rkhs import RKHSActorCritic

#: the four defaults that changed, with their values before
BEFORE = {"advantage_scale": "batch", "value_centres": 300, "value_ridge": 1e-3, "value_batches": 1}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="Hopper-v5")
    parser.add_argument("--setting", choices=("before", "now"), required=True)
    parser.add_argument("--timesteps", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    kwargs = BEFORE if args.setting == "before" else {}
    model = RKHSActorCritic("RKHSPolicy", args.env, seed=args.seed, **kwargs)
    start = time.perf_counter()
    model.learn(args.timesteps)
    seconds = time.perf_counter() - start
    print(
        f"{args.env} {args.setting}: {seconds:.1f} s for {model.num_timesteps} env steps "
        f"({model.num_timesteps / seconds:.0f} steps/s)"
    )


if __name__ == "__main__":
    main()

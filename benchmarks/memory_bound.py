"""Memory stays bounded however large the batch: RKHSActorCritic with 50 whole episodes per batch on
a task whose episodes are 1000 steps long (Swimmer-v5: 50,000 steps per batch).

The critic is fitted on at most ``critic_max_points`` of the batch's steps and evaluated on all of
them in row chunks, the gradient is evaluated only at the matching-pursuit fitting points, and
every kernel block is formed in chunks; without this a batch this size needs N × N = 2.5e9-entry
Gram matrices (20 GB each). Prints the peak resident memory of the process (the target: under 4 GB).

    python benchmarks/memory_bound.py --env Swimmer-v5 --episodes 50 --iterations 2
    python benchmarks/memory_bound.py --env Swimmer-v5 --episodes 50 --iterations 2 --paper-settings

The first runs the default trust-region learner (GAE from a value function on ``value_centres``
centres, natural steps in the span of ``max_centres + grad_centres`` centres); the second the
paper's Algorithm 1 (PaperRKHSActorCritic: the compatible critic on the batch, the KMP gradient).
"""

import argparse
import resource
import time

import gymnasium as gym

from sb3_rkhs import PaperRKHSActorCritic, RKHSActorCritic

#: the target of the peak resident set size, in GiB
TARGET_GIB = 4.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="Swimmer-v5")
    parser.add_argument("--episodes", type=int, default=50, help="whole episodes per batch")
    parser.add_argument("--iterations", type=int, default=2)
    parser.add_argument("--paper-settings", action="store_true", help="the paper's Algorithm 1 (PaperRKHSActorCritic)")
    args = parser.parse_args()

    horizon = gym.spec(args.env).max_episode_steps
    cls = PaperRKHSActorCritic if args.paper_settings else RKHSActorCritic
    model = cls("RKHSPolicy", args.env, seed=0, n_episodes=args.episodes)
    start = time.perf_counter()
    model.learn(args.iterations * args.episodes * horizon)
    seconds = time.perf_counter() - start
    peak_gib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20  # ru_maxrss is in KiB on Linux
    print(
        f"{args.env} ({cls.__name__}): "
        f"{args.episodes} episodes of up to {horizon} steps per batch, {model._n_iterations} iterations, "
        f"{model.num_timesteps} env steps in {seconds:.0f} s"
    )
    verdict = "PASS" if peak_gib < TARGET_GIB else "FAIL"
    print(f"peak resident memory {peak_gib:.2f} GiB (target < {TARGET_GIB:.0f} GiB): {verdict}")


if __name__ == "__main__":
    main()

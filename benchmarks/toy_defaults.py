"""RKHSActorCritic with the constructor's defaults on rkhs/Toy-v0, over several seeds.

A thin caller of the sweep runner (``sb3_rkhs.experiments``): the runs are the ``defaults`` config
set (no hyperparameter passed, only the env and the seed), evaluated with the deterministic policy
every ``--eval-every`` env steps on ``--eval-episodes`` episodes of their own (the ``per_seed``
evaluation-seed convention). Prints per seed, as the median and as the interquartile mean (IQM):
env steps to reach the target share of the optimum (every training step counted; a seed that
never reaches it counts as infinitely many), the final undiscounted and discounted returns, and
the training wall seconds; then the final return's IQM with its 95% bootstrap interval and the
worst seed. The target holds when the IQM of the steps and 80% of the seeds (rounded up) are
within the budget.

    python benchmarks/toy_defaults.py --seeds 10 --timesteps 10000
    python benchmarks/toy_defaults.py --seeds 10 --timesteps 10000 --paper-settings   # Algorithm 1's settings

``--paper-settings`` runs PaperRKHSActorCritic's defaults (the paper's Algorithm 1, which
RKHSActorCritic ran by default before the trust region became its learner).
"""

import argparse
from pathlib import Path

import numpy as np
from suite_targets import seeds_needed

from sb3_rkhs.envs import REFERENCE_OPTIMA
from sb3_rkhs.experiments import env_grid, run_sweep
from sb3_rkhs.experiments.configs import default_config_dir
from sb3_rkhs.experiments.report import read_run
from sb3_rkhs.experiments.stats import bootstrap_ci, iqm

ENV = "rkhs/Toy-v0"

#: Toy's optimum from a coarser grid DP, 16.96: a slightly stricter target than the fine-grid DP's 16.90
COARSE_OPTIMUM = 16.96


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--timesteps", type=int, default=10_000)
    parser.add_argument("--eval-every", type=int, default=200, help="env steps between evaluations")
    parser.add_argument("--eval-episodes", type=int, default=20)
    parser.add_argument("--target", type=float, default=0.95, help="fraction of the optimum")
    parser.add_argument("--optimum", type=float, default=COARSE_OPTIMUM, help="the optimum the target is a fraction of")
    parser.add_argument(
        "--paper-settings", action="store_true", help="PaperRKHSActorCritic's defaults (the paper's Algorithm 1)"
    )
    parser.add_argument("--results", type=Path, default=None, help="default: results/benchmarks/toy_defaults[_paper]")
    parser.add_argument("--workers", type=int, default=None, help="parallel runs (default: one per core)")
    args = parser.parse_args()

    jobs = env_grid(
        [ENV],
        [("rkhs2" if args.paper_settings else "rkhs_ac", "defaults")],
        args.seeds,
        default_config_dir(),
        timesteps=args.timesteps,
        eval_every=args.eval_every,
        eval_episodes=args.eval_episodes,
        eval_seeding="per_seed",
    )
    if args.results is None:
        args.results = Path("results/benchmarks/toy_defaults" + ("_paper" if args.paper_settings else ""))
    run_sweep(jobs, args.results, workers=args.workers, log=lambda line: None)
    runs = [read_run(job.csv_path(args.results)) for job in jobs]

    optimum, threshold, dp = args.optimum, args.target * args.optimum, REFERENCE_OPTIMA[ENV]
    learner = "PaperRKHSActorCritic" if args.paper_settings else "RKHSActorCritic"
    print(f"{ENV}: {learner} defaults, {args.seeds} seeds, {args.timesteps} env steps each")
    print(
        f"optimum {optimum} (fine-grid DP: {dp['undiscounted']} undiscounted, {dp['discounted']} discounted); "
        f"target {threshold:.2f}\n"
    )
    print(
        f"{'seed':>4} {'steps to ' + format(args.target, '.0%'):>13} {'final undisc.':>14} {'final disc.':>12} "
        f"{'% opt':>7} {'seconds':>8}"
    )
    rows = []
    for run in runs:
        curve = run.curve
        reached = curve.steps_to(threshold)
        rows.append(
            (np.inf if reached is None else reached, curve.undiscounted[-1], curve.discounted[-1], curve.seconds[-1])
        )
        print(
            f"{run.seed:>4} {str(reached) if reached is not None else 'not reached':>13} "
            f"{curve.undiscounted[-1]:>14.2f} "
            f"{curve.discounted[-1]:>12.2f} {curve.undiscounted[-1] / optimum:>7.1%} {curve.seconds[-1]:>8.1f}"
        )
    table = np.array(rows)
    med = np.median(table, axis=0)
    middle = np.array([iqm(table[:, k]) for k in range(table.shape[1])])
    for name, row in (("med", med), ("iqm", middle)):
        print(f"{name:>4} {row[0]:>13.0f} {row[1]:>14.2f} {row[2]:>12.2f} {row[1] / optimum:>7.1%} {row[3]:>8.1f}")
    steps, finals = table[:, 0], table[:, 1]
    meeting = int(np.sum(steps <= args.timesteps))
    ok = middle[0] <= args.timesteps and meeting >= seeds_needed(len(runs))
    worst = int(np.argmin(finals))
    interval = bootstrap_ci(finals) if len(runs) > 1 else (finals[0], finals[0])
    print(
        f"\nfinal return: IQM {middle[1]:.2f} [{interval[0]:.2f}, {interval[1]:.2f}] (95% bootstrap), "
        f"worst {finals[worst]:.2f} (seed {runs[worst].seed})"
    )
    print(
        f"steps to {args.target:.0%} of optimum: IQM {middle[0]:.0f}, median {med[0]:.0f}; {meeting}/{len(runs)} "
        f"seeds within {args.timesteps} (target: the IQM and {seeds_needed(len(runs))} seeds): "
        f"{'PASS' if ok else 'FAIL'}"
    )


if __name__ == "__main__":
    main()

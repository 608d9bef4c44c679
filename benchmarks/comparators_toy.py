"""The paper's five controllers on rkhs/Toy-v0 (paper §4, Fig. 1 and Fig. 5), through the sweep runner.

RKHS2 (PaperRKHSActorCritic), Para, Nat, ParaC and RKHS1 run their ``paper`` config entries, which hold
the paper's fairness conditions: the same kernel (RBF, a tenth of the state range), the same
samples per iteration (10 episodes), the same line-search grid (the 50-step grid,
importance-sampled on the batch) and the same σ schedule (RKHS1's temperature follows it), for
equal env-step budgets; the centre budget (``max_centres`` of the RKHS methods, the parametric
policies' ``n_centres``) is swept. Every run is evaluated with the deterministic policy every
``--eval-every`` env steps on ``--eval-episodes`` episodes of its own (the ``per_seed``
evaluation-seed convention).

The main table (``--centres`` centres) is the report's: per controller, the final undiscounted
return (mean ± standard error over seeds), its IQM, % of the DP optimum (``sb3_rkhs.envs.REFERENCE_OPTIMA``),
the env steps to 90% of it, and the wall seconds. ``--sweep`` adds the Fig. 5 table over the
centre budgets and says whether RKHS2 degrades less than the others as centres are cut.

    python benchmarks/comparators_toy.py --seeds 10 --timesteps 10000 --sweep
"""

import argparse
import time
from pathlib import Path

from sb3_rkhs.envs import REFERENCE_OPTIMA
from sb3_rkhs.experiments import budget_grid, run_sweep
from sb3_rkhs.experiments.configs import PAPER_CONTROLLERS, default_config_dir
from sb3_rkhs.experiments.report import budget_table, group_runs, markdown_table, read_run, summarise
from sb3_rkhs.experiments.stats import mean_se

ENV = "rkhs/Toy-v0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--timesteps", type=int, default=10_000, help="env steps per run (every training step counts)")
    parser.add_argument("--centres", type=int, default=20, help="centre budget of the main table")
    parser.add_argument("--sweep", action="store_true", help="also run the Fig. 5 centre-budget sweep")
    parser.add_argument("--budgets", type=int, nargs="+", default=[2, 5, 10, 20], help="centre budgets of the sweep")
    parser.add_argument("--controllers", nargs="+", default=list(PAPER_CONTROLLERS), choices=list(PAPER_CONTROLLERS))
    parser.add_argument("--eval-every", type=int, default=500, help="env steps between evaluations")
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--results", type=Path, default=Path("results/benchmarks/comparators_toy"))
    parser.add_argument("--workers", type=int, default=None, help="parallel runs (default: one per core)")
    args = parser.parse_args()

    budgets = sorted(set(args.budgets) | {args.centres}) if args.sweep else [args.centres]
    algos = [(algo, "paper") for algo in args.controllers]
    jobs = budget_grid(
        budgets,
        algos,
        args.seeds,
        default_config_dir(),
        ENV,
        timesteps=args.timesteps,
        eval_every=args.eval_every,
        eval_episodes=args.eval_episodes,
        eval_seeding="per_seed",
    )
    print(
        f"{ENV}: {len(args.controllers)} controllers × {len(budgets)} centre budgets × {args.seeds} seeds, "
        f"{args.timesteps} env steps per run"
    )
    start = time.perf_counter()
    run_sweep(jobs, args.results, workers=args.workers, log=lambda line: None)
    _, by_budget = group_runs([read_run(job.csv_path(args.results)) for job in jobs])
    by_algo = by_budget[ENV]
    optimum = REFERENCE_OPTIMA[ENV]["undiscounted"]

    print(f"\nMain table: {args.centres} centres, {args.seeds} seeds")
    print(markdown_table([summarise(label, per[args.centres], optimum) for label, per in by_algo.items()]))
    if args.sweep:
        print(f"\nFig. 5 sweep: final return (mean ± s.e., seeds) per centre budget\n{budget_table(by_algo)}")
        low, high = min(budgets), max(budgets)
        finals = {
            label: {b: mean_se([r.curve.undiscounted[-1] for r in per[b]])[0] for b in (low, high)}
            for label, per in by_algo.items()
        }
        drops = {label: f[high] - f[low] for label, f in finals.items()}
        print(
            f"\ndrop in final return from {high} to {low} centres: "
            + ", ".join(f"{n} {d:.2f}" for n, d in drops.items())
        )
        rkhs2 = "rkhs2-paper"
        if rkhs2 in drops and len(drops) > 1:
            others = {n: d for n, d in drops.items() if n != rkhs2}
            verdict = "yes" if all(drops[rkhs2] < d for d in others.values()) else "no"
            print(f"RKHS2 degrades less than every other controller as centres are cut: {verdict}")
    print(f"\ntotal wall time {time.perf_counter() - start:.0f} s (finished runs in {args.results} are reused)")


if __name__ == "__main__":
    main()

"""Issue benchmark: the paper's five controllers on rkhs/Toy-v0 (paper §4, Fig. 1 and Fig. 5).

RKHS2 (RKHSActorCritic), Para, Nat, ParaC and RKHS1 run under the paper's fairness conditions: the
same kernel (RBF, a tenth of the state range), the same centre budget (``max_centres`` of the RKHS
methods = ``n_centres`` of the parametric ones), the same samples per iteration (10 episodes), the
same line-search grid (the 50-step grid, importance-sampled on the batch) and the same σ schedule
(RKHS1's temperature follows it), for equal env-step budgets. Every other argument is each
constructor's default.

The main table (20 centres) gives, over seeds, the mean ± standard error of the final undiscounted
return of the deterministic policy (evaluated from s0 on a separate env, not counted) and the env
steps to reach 90% of the DP optimum (``sb3_rkhs.envs.REFERENCE_OPTIMA``). ``--sweep`` adds the Fig. 5
sweep over the centre budget (the 20-centre runs of the main table are reused) and says whether
RKHS2 degrades less than the others as centres are cut.

    python benchmarks/comparators_toy.py --seeds 10 --timesteps 10000 --sweep
"""

import argparse
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one BLAS thread per worker process
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
from curves import CurveCallback  # noqa: E402

from sb3_rkhs.envs import REFERENCE_OPTIMA  # noqa: E402
from sb3_rkhs import (  # noqa: E402
    ExpFamilyRKHSActorCritic,
    NaturalActorCritic,
    ParametricActorCritic,
    ParametricCentresActorCritic,
    RKHSActorCritic,
)

ENV = "rkhs/Toy-v0"
#: name -> (class, policy, name of the centre-budget argument)
CONTROLLERS = {
    "RKHS2": (RKHSActorCritic, "RKHSPolicy", "max_centres"),
    "Para": (ParametricActorCritic, "ParametricPolicy", "n_centres"),
    "Nat": (NaturalActorCritic, "ParametricPolicy", "n_centres"),
    "ParaC": (ParametricCentresActorCritic, "ParametricPolicy", "n_centres"),
    "RKHS1": (ExpFamilyRKHSActorCritic, "ExpFamilyPolicy", "max_centres"),
}
#: the fairness conditions: same samples per iteration, line-search grid, σ schedule and kernel
SHARED = {
    "n_episodes": 10,
    "step_size": "importance",
    "n_step_candidates": 50,
    "sigma_init": 0.5,
    "sigma_decay": 0.93,
    "gamma": 0.99,
    "policy_kwargs": {"kernel": "rbf", "bandwidth": "range", "bandwidth_scale": 1.0},
}


def run(job: tuple[str, int, int, int, int, int, float]) -> tuple[str, int, int, float, float, float, float]:
    """Train one (controller, budget, seed) and return its final returns, steps to the target and seconds."""
    name, budget, seed, timesteps, eval_every, eval_episodes, threshold = job
    cls, policy, budget_arg = CONTROLLERS[name]
    callback = CurveCallback(ENV, eval_every, eval_episodes, gamma=0.99, seed=10_000 + seed)
    model = cls(policy, ENV, seed=seed, **{budget_arg: budget}, **SHARED)
    model.learn(timesteps, callback=callback)
    curve = callback.curve
    reached = curve.steps_to(threshold)
    return name, budget, seed, curve.undiscounted[-1], curve.discounted[-1], np.inf if reached is None else reached, curve.seconds[-1]


def mean_se(values: list[float]) -> tuple[float, float]:
    values = np.asarray(values, dtype=float)
    se = float(values.std(ddof=1) / np.sqrt(values.size)) if values.size > 1 else float("nan")
    return float(values.mean()), se


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--timesteps", type=int, default=10_000, help="env steps per run (every training step counts)")
    parser.add_argument("--centres", type=int, default=20, help="centre budget of the main table")
    parser.add_argument("--sweep", action="store_true", help="also run the Fig. 5 centre-budget sweep")
    parser.add_argument("--budgets", type=int, nargs="+", default=[2, 5, 10, 20], help="centre budgets of the sweep")
    parser.add_argument("--sweep-seeds", type=int, default=None, help="seeds of the sweep (default: --seeds)")
    parser.add_argument("--controllers", nargs="+", default=list(CONTROLLERS), choices=list(CONTROLLERS))
    parser.add_argument("--eval-every", type=int, default=500, help="env steps between evaluations")
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--target", type=float, default=0.9, help="fraction of the DP optimum")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()

    optimum = REFERENCE_OPTIMA[ENV]["undiscounted"]
    threshold = args.target * optimum
    sweep_seeds = args.seeds if args.sweep_seeds is None else args.sweep_seeds
    budgets = sorted(set(args.budgets) | {args.centres}) if args.sweep else [args.centres]
    jobs = []
    for budget in budgets:
        n_seeds = max(args.seeds, sweep_seeds) if budget == args.centres else sweep_seeds
        for seed in range(n_seeds):
            for name in args.controllers:
                jobs.append((name, budget, seed, args.timesteps, args.eval_every, args.eval_episodes, threshold))
    print(f"{ENV}: {len(args.controllers)} controllers, {args.timesteps} env steps per run, {args.workers} workers")
    print(f"shared settings: {SHARED}")
    print(f"target {args.target:.0%} of the DP optimum {optimum} = {threshold:.2f} (undiscounted, deterministic policy)\n")
    start = time.perf_counter()
    if args.workers > 1:
        import multiprocessing

        with multiprocessing.get_context("fork").Pool(args.workers) as pool:
            results = list(pool.imap_unordered(run, jobs))
    else:
        results = [run(job) for job in jobs]
    table: dict[tuple[str, int], list] = {}
    for name, budget, seed, undisc, disc, reached, seconds in results:
        table.setdefault((name, budget), []).append((seed, undisc, disc, reached, seconds))

    def rows(name: str, budget: int, seeds: int) -> np.ndarray:
        return np.array(sorted(table[(name, budget)])[:seeds])[:, 1:]

    print(f"Main table: {args.centres} centres, {args.seeds} seeds, mean ± standard error over seeds")
    print(f"{'controller':<10} {'final return':>15} {'% opt':>6} {'final disc.':>15} {'steps to ' + format(args.target, '.0%'):>13} {'reached':>8} {'s/run':>6}")
    for name in args.controllers:
        r = rows(name, args.centres, args.seeds)
        (u, u_se), (d, d_se) = mean_se(r[:, 0]), mean_se(r[:, 1])
        reached = r[:, 2]
        median = np.median(reached)
        steps = f"{median:.0f}" if np.isfinite(median) else f">{args.timesteps}"
        print(
            f"{name:<10} {u:>8.2f} ± {u_se:<4.2f} {u / optimum:>6.1%} {d:>8.2f} ± {d_se:<4.2f} {steps:>13} "
            f"{int(np.sum(np.isfinite(reached))):>3}/{reached.size:<4} {np.mean(r[:, 3]):>6.1f}"
        )
    print("(steps to target: the median over seeds of the first evaluation at or above it; a seed that never reaches it counts as infinite)")

    if args.sweep:
        print(f"\nFig. 5 sweep: final return (mean ± s.e. over {sweep_seeds} seeds) per centre budget")
        print(f"{'controller':<10} " + " ".join(f"{str(b) + ' centres':>15}" for b in budgets))
        finals = {}
        for name in args.controllers:
            cells = []
            for budget in budgets:
                m, se = mean_se(rows(name, budget, sweep_seeds)[:, 0])
                finals[(name, budget)] = m
                cells.append(f"{m:>8.2f} ± {se:<4.2f}")
            print(f"{name:<10} " + " ".join(f"{c:>15}" for c in cells))
        low, high = min(budgets), max(budgets)
        drops = {name: finals[(name, high)] - finals[(name, low)] for name in args.controllers}
        print(f"\ndrop in final return from {high} to {low} centres: " + ", ".join(f"{n} {d:.2f}" for n, d in drops.items()))
        if "RKHS2" in drops and len(drops) > 1:
            others = {n: d for n, d in drops.items() if n != "RKHS2"}
            less = all(drops["RKHS2"] < d for d in others.values())
            verdict = "yes" if less else "no"
            beaten = [n for n, d in others.items() if d <= drops["RKHS2"]]
            print(
                f"RKHS2 degrades less than every other controller as centres are cut: {verdict} "
                f"(RKHS2 drops {drops['RKHS2']:.2f}, {drops['RKHS2'] / max(finals[('RKHS2', high)], 1e-9):.0%} of its {high}-centre return; "
                f"the others drop {', '.join(f'{n} {d:.2f}' for n, d in others.items())}"
                + (f"; not more than RKHS2: {', '.join(beaten)}" if beaten else "")
                + ")"
            )
    print(f"\ntotal wall time {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()

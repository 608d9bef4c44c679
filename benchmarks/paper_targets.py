"""The paper configs' learning targets on the paper's four tasks, through the sweep runner.

Trains each ``zoo_configs/paper/rkhs2.yml`` entry with :class:`~sb3_rkhs.PaperRKHSActorCritic` (the
paper's Algorithm 1, sweep key ``rkhs2``; the settings tuned per task) over several seeds (every
env step counted, line search included), evaluates the deterministic policy on
``--eval-episodes`` episodes every budget/``--evals`` steps, and prints
each target with PASS, FAIL or NOT RUN. A target holds when the interquartile mean (IQM) of its
statistic over the seeds meets it and at least 80% of the seeds do (8 of 10):

- Toy: steps to 95% of the undiscounted optimum <= 10k (a seed that never reaches it counts as
  infinitely many steps);
- MountainCar: steps to 90% of the undiscounted optimum <= 200k;
- PendulumSwingup: final discounted return >= 60 within 1M steps;
- Quadcopter: final return >= the IQM of SB3's PPO and of SAC at the same budget, same run.

Each line also gives the final returns' IQM with its 95% percentile-bootstrap interval and the worst seed.

    python benchmarks/paper_targets.py --envs toy,mountaincar --seeds 10 --workers 1

Evaluation episodes (``--eval-episodes`` overrides, for every env): 1000 on MountainCar, 50
elsewhere. MountainCar is very noisy: one episode's return has a standard deviation of about 13
(the optimum is 20.7), so 50 episodes estimate a policy's expected return only to about +-1.8, 9%
of the optimum, and the fixed 50 episodes of seeds 10000-10049 are hard ones (the DP-optimal policy
scores 18.9 on them, 20.35 on seeds 10000-10999). With 1000 episodes the standard error is about
0.4. The MountainCar line also gives the return of the DP's greedy policy on the same evaluation
episodes (``benchmarks/optimum_dp.py``), the optimum measured on the same noise.
"""

import argparse
from pathlib import Path

import numpy as np
from suite_targets import seeds_needed

from sb3_rkhs.envs import REFERENCE_OPTIMA
from sb3_rkhs.experiments import env_grid, run_sweep
from sb3_rkhs.experiments.configs import ENVS, default_config_dir, run_label, short_name
from sb3_rkhs.experiments.grid import EVAL_SEED
from sb3_rkhs.experiments.report import Run, read_run
from sb3_rkhs.experiments.stats import bootstrap_ci, iqm

#: env -> (target kind, fraction or threshold, budget)
TARGETS = {
    "rkhs/Toy-v0": ("steps_to_fraction", 0.95, 10_000),
    "rkhs/MountainCar-v0": ("steps_to_fraction", 0.90, 200_000),
    "rkhs/PendulumSwingup-v0": ("final_discounted", 60.0, 1_000_000),
    "rkhs/Quadcopter-v0": ("beats_ppo_and_sac", None, None),
}
#: evaluation episodes per point, per env (see the module docstring)
EVAL_EPISODES = {"rkhs/MountainCar-v0": 1000}
DEFAULT_EVAL_EPISODES = 50
#: the config set of the targets
CONFIG_SET = "paper"
#: the learner whose targets these are: the paper's Algorithm 1 (PaperRKHSActorCritic)
LEARNER = "rkhs2"


def dp_reference(env_id: str, n_episodes: int) -> str:
    """The DP greedy policy's mean undiscounted return on the evaluation episodes (seeds EVAL_SEED, ...)."""
    import optimum_dp

    name = short_name(env_id)
    problem = optimum_dp.BUILDERS[name](*optimum_dp.DEFAULTS[name])
    values = optimum_dp.value_iteration(problem, optimum_dp.transition_matrix(problem), 1.0)
    returns = optimum_dp.greedy_returns(problem, values, 1.0, n_episodes, EVAL_SEED)[:, 0]
    se = returns.std(ddof=1) / np.sqrt(n_episodes)
    return f"the DP greedy policy scores {returns.mean():.2f} +- {se:.2f} on the same {n_episodes} episodes"


def runs_of(results: Path, env_id: str, algo: str) -> list[Run]:
    """The finished runs of one (env, algorithm) of the sweep, read by the report's reader."""
    folder = results / short_name(env_id) / run_label(algo, CONFIG_SET)
    return [read_run(path) for path in sorted(folder.glob("seed_*.csv"))]


def _seed_verdict(ok_iqm: bool, meets: list[bool]) -> str:
    """PASS when the IQM meets the target and 80% of the seeds do, rounded up (the suite's rule)."""
    n_ok = int(sum(meets))
    ok = ok_iqm and n_ok >= seeds_needed(len(meets))
    return f"{n_ok}/{len(meets)} seeds meet it, IQM {'meets' if ok_iqm else 'misses'} it: {'PASS' if ok else 'FAIL'}"


def _iqm_ci(values: list[float], digits: int = 2) -> str:
    """``IQM [low, high]`` over the seeds (the interval: 95% percentile bootstrap; none for one seed)."""
    interval = bootstrap_ci(values) if len(values) > 1 else None
    ci = f" [{interval[0]:.{digits}f}, {interval[1]:.{digits}f}]" if interval else ""
    return f"{iqm(values):.{digits}f}{ci}"


def verdict(env_id: str, results: Path) -> str:
    """The target's line: final returns (IQM [95% CI], worst seed), the target's per-seed statistic,
    how many seeds meet it, and PASS when the IQM and at least 80% of the seeds meet it.

    :param env_id: one of :data:`TARGETS`
    :param results: the results folder of the sweep
    """
    kind, value, budget = TARGETS[env_id]
    runs = runs_of(results, env_id, LEARNER)
    if not runs:
        return f"{env_id}: NOT RUN"
    finals = [run.curve.undiscounted[-1] for run in runs]
    disc = [run.curve.discounted[-1] for run in runs]
    worst = int(np.argmin(finals))
    share = ""
    if kind == "steps_to_fraction":
        share = f" = {iqm(finals) / REFERENCE_OPTIMA[env_id]['undiscounted']:.0%} of the optimum"
    head = (
        f"{env_id}: {len(runs)} seeds, final return IQM {_iqm_ci(finals)}{share}, worst {finals[worst]:.2f} "
        f"(seed {runs[worst].seed}), discounted IQM {iqm(disc):.2f}"
    )
    if kind == "steps_to_fraction":
        optimum = REFERENCE_OPTIMA[env_id]["undiscounted"]
        reached = [run.curve.steps_to(value * optimum) for run in runs]
        steps = [np.inf if r is None else float(r) for r in reached]
        per_seed = ", ".join("never" if r is None else str(r) for r in reached)
        line = (
            f"{head}\n    steps to {value:.0%} of {optimum} per seed: {per_seed}; IQM {iqm(steps):.0f} "
            f"(target <= {budget}); {_seed_verdict(iqm(steps) <= budget, [x <= budget for x in steps])}"
        )
        if env_id in EVAL_EPISODES:
            n_eval = EVAL_EPISODES[env_id]
            line += f"\n    ({n_eval} evaluation episodes per point; {dp_reference(env_id, n_eval)})"
        return line
    if kind == "final_discounted":
        within = all(run.curve.steps[-1] <= budget for run in runs)
        meets = [d >= value and within for d in disc]
        per_seed = ", ".join(f"{d:.1f}" for d in disc)
        return (
            f"{head}\n    final discounted per seed: {per_seed} (target >= {value} within {budget} steps); "
            f"{_seed_verdict(iqm(disc) >= value and within, meets)}"
        )
    others = {algo: runs_of(results, env_id, algo) for algo in ("ppo", "sac")}
    if not all(others.values()):
        return f"{head}; PPO/SAC not run: NOT RUN"
    bars = {algo: iqm([run.curve.undiscounted[-1] for run in runs]) for algo, runs in others.items()}
    bar = max(bars.values())
    sizes = ", ".join(f"{algo.upper()} {bars[algo]:.2f} ({len(others[algo])} seeds)" for algo in others)
    return (
        f"{head}\n    final return per seed: {', '.join(f'{f:.1f}' for f in finals)}; target: above the IQMs of "
        f"{sizes}; {_seed_verdict(iqm(finals) >= bar, [f >= bar for f in finals])}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs", default="toy,mountaincar,pendulum,quadcopter")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--results", default="results/paper_targets")
    parser.add_argument(
        "--eval-episodes",
        type=int,
        default=None,
        help=f"evaluation episodes per point (default: {EVAL_EPISODES}, else {DEFAULT_EVAL_EPISODES})",
    )
    parser.add_argument("--evals", type=int, default=20, help="evaluation points per run")
    parser.add_argument("--quadcopter-steps", type=int, default=100_000, help="the quadcopter race's budget")
    parser.add_argument("--engine", default="process")
    parser.add_argument("--workers", type=int, default=None, help="parallel runs (default: one per core)")
    parser.add_argument("--report-only", action="store_true", help="print the verdicts of existing results")
    args = parser.parse_args()
    results = Path(args.results)
    env_ids = [ENVS.get(name, name) for name in args.envs.split(",")]
    if not args.report_only:
        for env_id in env_ids:
            algos = [LEARNER, "ppo", "sac"] if env_id == "rkhs/Quadcopter-v0" else [LEARNER]
            budget = args.quadcopter_steps if env_id == "rkhs/Quadcopter-v0" else TARGETS[env_id][2]
            jobs = env_grid(
                [env_id],
                [(algo, CONFIG_SET) for algo in algos],
                args.seeds,
                default_config_dir(),
                timesteps=budget,
                eval_every=max(1, budget // args.evals),
                eval_episodes=args.eval_episodes or EVAL_EPISODES.get(env_id, DEFAULT_EVAL_EPISODES),
            )
            run_sweep(jobs, results, engine=args.engine, workers=args.workers)
    print()
    for env_id in TARGETS:
        print(verdict(env_id, results))


if __name__ == "__main__":
    main()

"""RKHSActorCritic on a continuous-control suite against SB3's PPO and SAC, through the sweep runner.

Two tables, each at its own env-step budget per task, every env step counted:

- **defaults**: the constructor's defaults (nothing but the env and the seed) against PPO's and
  SAC's defaults (SB3's, ``MlpPolicy``);
- **zoo**: the tuned entries of ``zoo_configs/rkhs_ac.yml`` against PPO's rl_zoo3 entry for the task
  (or for the most similar task, else SB3's defaults).

Each run is evaluated with the deterministic policy on ``--eval-episodes`` episodes (1000 on
rkhs/MountainCar-v0, whose single-episode returns have a standard deviation near 13) every
budget / ``--evals`` steps, all runs on the same episodes (the ``shared`` evaluation seeds). The
tables give the median final return over the seeds, each seed's, the median training wall seconds
(evaluation excluded; the runs of a table share the machine in the same sweep), the target, and
whether the median meets it and RKHSActorCritic's wall time is at most PPO's.

    python benchmarks/suite_targets.py --seeds 3                    # both tables
    python benchmarks/suite_targets.py --table defaults --tasks Pendulum-v1,Swimmer-v5
    python benchmarks/suite_targets.py --report-only                # print the tables of finished runs

SAC trains at about 60-130 env steps per second here, so it runs where ``--sac`` names the task
(default: the tasks of at most 30k steps), with ``--sac-seeds`` seeds.
"""

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sb3_rkhs.envs import REFERENCE_OPTIMA
from sb3_rkhs.experiments import env_grid, run_sweep
from sb3_rkhs.experiments.configs import default_config_dir, run_label, short_name
from sb3_rkhs.experiments.report import Run, read_run


@dataclass(frozen=True)
class Target:
    """A task's target in one table.

    :param env_id: Gymnasium id
    :param budget: env steps per run
    :param threshold: the median final undiscounted return to reach
    :param note: how the threshold was set
    :param kernel_algo: the kernel learner's ``algo:set`` when it is not the table's (the task's tuned
        entry may be another learner's)
    """

    env_id: str
    budget: int
    threshold: float
    note: str
    kernel_algo: str | None = None


SWINGUP_OPTIMUM = REFERENCE_OPTIMA["rkhs/PendulumSwingup-v0"]["undiscounted"]
MOUNTAINCAR_OPTIMUM = REFERENCE_OPTIMA["rkhs/MountainCar-v0"]["undiscounted"]

#: the targets of the constructor's defaults
DEFAULTS = (
    Target("Pendulum-v1", 100_000, -250.0, "≥ −250"),
    Target("rkhs/PendulumSwingup-v0", 100_000, 0.9 * SWINGUP_OPTIMUM, "≥ 90% of the DP optimum"),
    Target("InvertedDoublePendulum-v5", 100_000, 3000.0, "≥ 3000"),
    Target("Swimmer-v5", 100_000, 40.0, "≥ 40"),
    Target("Reacher-v5", 100_000, -8.0, "≥ −8"),
    Target("MountainCarContinuous-v0", 50_000, 0.0, "≥ 0"),
    Target("rkhs/Toy-v0", 10_000, 0.95 * 16.96, "≥ 95% of 16.96"),
)

#: the targets of the zoo entries
ZOO = (
    Target("rkhs/PendulumSwingup-v0", 30_000, 0.95 * SWINGUP_OPTIMUM, "≥ 95% of the DP optimum"),
    Target("Pendulum-v1", 20_000, -200.0, "≥ −200"),
    Target("InvertedDoublePendulum-v5", 100_000, 5000.0, "≥ 5000"),
    Target("MountainCarContinuous-v0", 20_000, 90.0, "≥ 90"),
    Target("rkhs/MountainCar-v0", 100_000, 0.9 * MOUNTAINCAR_OPTIMUM, "≥ 90% of the DP optimum", "rkhs2:zoo"),
    Target("rkhs/Quadcopter-v0", 30_000, 37.0, "≥ 37 (a hand P-controller's return)"),
)

TABLES = {"defaults": DEFAULTS, "zoo": ZOO}

#: the config set of each algorithm in each table
ALGOS = {"defaults": ("rkhs_ac:defaults", "ppo:defaults"), "zoo": ("rkhs_ac:zoo", "ppo:zoo")}
SAC = {"defaults": "sac:defaults", "zoo": "sac:defaults"}

#: evaluation episodes per point on the tasks whose single-episode returns are very noisy
EVAL_EPISODES = {"rkhs/MountainCar-v0": 1000}


def results_folder(root: Path, table: str, target: Target) -> Path:
    """Each (table, task, budget) has its own results folder (the same task may have two budgets)."""
    return root / table / f"{short_name(target.env_id)}_{target.budget // 1000}k"


def specs_of(table: str, target: Target) -> tuple[str, str]:
    """The kernel learner's and PPO's ``algo:set`` on one target."""
    kernel, ppo = ALGOS[table]
    return (target.kernel_algo or kernel), ppo


def runs(root: Path, table: str, target: Target, spec: str) -> list[Run]:
    """The finished runs of one algorithm spec (``algo:set``) on one target."""
    algo, _, config_set = spec.partition(":")
    folder = results_folder(root, table, target) / short_name(target.env_id) / run_label(algo, config_set)
    return [read_run(path) for path in sorted(folder.glob("seed_*.csv"))]


def cell(found: list[Run]) -> tuple[float | None, float | None, str]:
    """(median final return, median training seconds, per-seed text) of a set of runs."""
    if not found:
        return None, None, "not run"
    finals = [run.curve.undiscounted[-1] for run in found]
    seconds = [run.curve.seconds[-1] for run in found]
    return float(np.median(finals)), float(np.median(seconds)), ", ".join(f"{v:.1f}" for v in finals)


def table_text(root: Path, table: str, targets: tuple[Target, ...]) -> str:
    """The markdown table of one table's finished runs."""
    lines = [
        f"| task | budget | RKHSActorCritic {table} (per seed) | median | s | PPO {table} | median | s | SAC "
        "| target | verdict |",
        "|---|---:|---|---:|---:|---|---:|---:|---|---|---|",
    ]
    for target in targets:
        rkhs, ppo = specs_of(table, target)
        r_med, r_sec, r_text = cell(runs(root, table, target, rkhs))
        p_med, p_sec, p_text = cell(runs(root, table, target, ppo))
        s_med, s_sec, _ = cell(runs(root, table, target, SAC[table]))
        sac = "—" if s_med is None else f"{s_med:.1f} ({s_sec:.0f} s)"
        if r_med is None:
            verdict = "NOT RUN"
        else:
            reached = r_med >= target.threshold
            faster = p_sec is None or r_sec <= p_sec
            verdict = ("PASS" if reached and faster else "FAIL") + ("" if faster else " (slower than PPO)")
        fmt = lambda v: "—" if v is None else f"{v:.1f}"  # noqa: E731
        task = f"{target.env_id} ({rkhs})" if target.kernel_algo else target.env_id
        lines.append(
            f"| {task} | {target.budget // 1000}k | {r_text} | {fmt(r_med)} | {fmt(r_sec)} | {p_text} | "
            f"{fmt(p_med)} | {fmt(p_sec)} | {sac} | {target.note} ({target.threshold:.1f}) | {verdict} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--table", choices=["defaults", "zoo", "both"], default="both")
    parser.add_argument(
        "--tasks", default=None, help="comma-separated Gymnasium ids (default: every task of the table)"
    )
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--eval-episodes", type=int, default=20)
    parser.add_argument("--evals", type=int, default=10, help="evaluation points per run")
    parser.add_argument("--sac", default=None, help="comma-separated tasks SAC runs on (default: budgets <= 30k)")
    parser.add_argument("--sac-seeds", type=int, default=1)
    parser.add_argument("--results", type=Path, default=Path("results/suite"))
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--report-only", action="store_true")
    args = parser.parse_args()

    tables = ["defaults", "zoo"] if args.table == "both" else [args.table]
    wanted = None if args.tasks is None else set(args.tasks.split(","))
    config_dir = default_config_dir()
    if not args.report_only:
        for table in tables:
            for target in TABLES[table]:
                if wanted is not None and target.env_id not in wanted:
                    continue
                common = dict(
                    timesteps=target.budget,
                    eval_every=max(1, target.budget // args.evals),
                    eval_episodes=EVAL_EPISODES.get(target.env_id, args.eval_episodes),
                )
                specs = [tuple(spec.split(":")) for spec in specs_of(table, target)]
                jobs = env_grid([target.env_id], specs, args.seeds, config_dir, **common)
                on_sac = target.env_id in args.sac.split(",") if args.sac else target.budget <= 30_000
                if on_sac:
                    jobs += env_grid(
                        [target.env_id], [tuple(SAC[table].split(":"))], args.sac_seeds, config_dir, **common
                    )
                print(f"{table}: {target.env_id} at {target.budget:,} steps, {len(jobs)} runs", flush=True)
                run_sweep(
                    jobs, results_folder(args.results, table, target), workers=args.workers, log=lambda line: None
                )
    for table in tables:
        targets = tuple(t for t in TABLES[table] if wanted is None or t.env_id in wanted)
        print(f"\n## {table}\n\n{table_text(args.results, table, targets)}")


if __name__ == "__main__":
    main()

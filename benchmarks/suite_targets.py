"""RKHSActorCritic on a continuous-control suite against SB3's PPO and SAC, through the sweep runner.

Two tables, each at its own env-step budget per task, every env step counted:

- **defaults**: the constructor's defaults (nothing but the env and the seed) against PPO's and
  SAC's defaults (SB3's, ``MlpPolicy``);
- **zoo**: the tuned entries of ``zoo_configs/rkhs_ac.yml`` against PPO's rl_zoo3 entry for the task
  (or for the most similar task, else SB3's defaults).

Each run is evaluated with the deterministic policy on ``--eval-episodes`` episodes (1000 on
rkhs/MountainCar-v0, whose single-episode returns have a standard deviation near 13) every
budget / ``--evals`` steps, all runs on the same episodes (the ``shared`` evaluation seeds). The
tables give each seed's final return, the interquartile mean (IQM) over the seeds with its 95%
percentile-bootstrap interval, the worst seed, how many seeds meet the target, and the mean
training wall seconds (evaluation excluded; the runs of a table share the machine in the same
sweep). A task passes when the kernel learner's IQM meets the target, at least
:data:`SEED_SHARE` of its seeds do (8 of 10; all of 3), and its mean wall time is at most PPO's.

    python benchmarks/suite_targets.py --seeds 10                   # both tables
    python benchmarks/suite_targets.py --table defaults --tasks Pendulum-v1,Swimmer-v5
    python benchmarks/suite_targets.py --seeds 10 --learners kernel  # the kernel learner's runs only
    python benchmarks/suite_targets.py --report-only                # print the tables of finished runs

Runs already in ``--results`` are skipped, so a larger ``--seeds`` adds only the missing seeds.

SAC trains at about 60-130 env steps per second here, so it runs where ``--sac`` names the task
(default: the tasks of at most 30k steps), with ``--sac-seeds`` seeds.
"""

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sb3_rkhs.envs import REFERENCE_OPTIMA
from sb3_rkhs.experiments import env_grid, run_sweep
from sb3_rkhs.experiments.configs import default_config_dir, run_label, short_name
from sb3_rkhs.experiments.report import Run, read_run
from sb3_rkhs.experiments.stats import bootstrap_ci, iqm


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

#: the learners ``--learners`` can name
LEARNERS = ("kernel", "ppo", "sac")

#: the share of seeds that must meet a target (rounded up: 8 of 10, 3 of 3)
SEED_SHARE = 0.8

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


@dataclass(frozen=True)
class Cell:
    """One learner's finished runs on one target.

    :param finals: final undiscounted return per seed, in seed order
    :param seeds: the seeds of ``finals``
    :param seconds: training wall seconds per seed
    """

    finals: tuple[float, ...]
    seeds: tuple[int, ...]
    seconds: tuple[float, ...]

    @property
    def n(self) -> int:
        return len(self.finals)

    def iqm(self) -> float:
        return float(iqm(self.finals))

    def meeting(self, threshold: float) -> int:
        """How many seeds end at or above ``threshold``."""
        return int(sum(v >= threshold for v in self.finals))

    def text(self) -> str:
        """Per-seed returns, IQM [95% CI] and worst seed, as table cells."""
        worst = int(np.argmin(self.finals))
        ci = bootstrap_ci(self.finals) if self.n > 1 else None
        interval = "" if ci is None else f" [{ci[0]:.1f}, {ci[1]:.1f}]"
        return (
            f"{', '.join(f'{v:.1f}' for v in self.finals)} | {self.iqm():.1f}{interval} | "
            f"{self.finals[worst]:.1f} (seed {self.seeds[worst]})"
        )


def cell(found: list[Run]) -> Cell | None:
    """The finished runs of one learner on one target, ordered by seed (None: none finished)."""
    if not found:
        return None
    ordered = sorted(found, key=lambda run: run.seed)
    return Cell(
        finals=tuple(float(run.curve.undiscounted[-1]) for run in ordered),
        seeds=tuple(run.seed for run in ordered),
        seconds=tuple(float(run.curve.seconds[-1]) for run in ordered),
    )


def seeds_needed(n: int) -> int:
    """Seeds of ``n`` that must meet the target: :data:`SEED_SHARE` of them, rounded up."""
    return math.ceil(SEED_SHARE * n - 1e-9)


def verdict(kernel: Cell | None, ppo: Cell | None, threshold: float) -> str:
    """PASS when the kernel learner's IQM and enough of its seeds meet ``threshold`` and its mean wall
    time is at most PPO's (when PPO ran); else FAIL with the reasons."""
    if kernel is None:
        return "NOT RUN"
    reasons = []
    if kernel.iqm() < threshold:
        reasons.append("IQM below target")
    if kernel.meeting(threshold) < seeds_needed(kernel.n):
        reasons.append(f"{kernel.meeting(threshold)} of {kernel.n} seeds meet it")
    if ppo is not None and np.mean(kernel.seconds) > np.mean(ppo.seconds):
        reasons.append("slower than PPO")
    return "PASS" if not reasons else f"FAIL ({'; '.join(reasons)})"


def table_text(root: Path, table: str, targets: tuple[Target, ...]) -> str:
    """The markdown table of one table's finished runs."""
    lines = [
        f"| task | budget | target | RKHSActorCritic {table} (per seed) | IQM [95% CI] | worst seed | meet | s "
        f"| PPO {table} (per seed) | IQM [95% CI] | worst seed | s | SAC | verdict |",
        "|---|---:|---|---|---:|---:|---:|---:|---|---:|---:|---:|---|---|",
    ]
    empty = "not run | — | —"
    for target in targets:
        rkhs, ppo_spec = specs_of(table, target)
        kernel = cell(runs(root, table, target, rkhs))
        ppo = cell(runs(root, table, target, ppo_spec))
        sac = cell(runs(root, table, target, SAC[table]))
        sac_text = (
            "—"
            if sac is None
            else f"{sac.iqm():.1f} ({sac.n} seed{'s' if sac.n > 1 else ''}, {np.mean(sac.seconds):.0f} s)"
        )
        meet = "—" if kernel is None else f"{kernel.meeting(target.threshold)}/{kernel.n}"
        seconds = lambda c: "—" if c is None else f"{np.mean(c.seconds):.1f}"  # noqa: E731
        task = f"{target.env_id} ({rkhs})" if target.kernel_algo else target.env_id
        lines.append(
            f"| {task} | {target.budget // 1000}k | {target.note} ({target.threshold:.1f}) "
            f"| {empty if kernel is None else kernel.text()} | {meet} | {seconds(kernel)} "
            f"| {empty if ppo is None else ppo.text()} | {seconds(ppo)} | {sac_text} "
            f"| {verdict(kernel, ppo, target.threshold)} |"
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
    parser.add_argument(
        "--learners",
        default=",".join(LEARNERS),
        help=f"comma-separated learners to run, of {', '.join(LEARNERS)} (default: all; SAC only where --sac says)",
    )
    parser.add_argument("--report-only", action="store_true")
    args = parser.parse_args()
    learners = set(args.learners.split(","))
    if not learners <= set(LEARNERS):
        parser.error(f"--learners takes {', '.join(LEARNERS)}; got {args.learners!r}")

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
                kernel, ppo = specs_of(table, target)
                specs = [
                    tuple(spec.split(":")) for name, spec in (("kernel", kernel), ("ppo", ppo)) if name in learners
                ]
                jobs = env_grid([target.env_id], specs, args.seeds, config_dir, **common) if specs else []
                on_sac = target.env_id in args.sac.split(",") if args.sac else target.budget <= 30_000
                if on_sac and "sac" in learners:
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

"""Command line of the sweep runner.

    python -m sb3_rkhs.experiments paper --envs toy,mountaincar --seeds 10
    python -m sb3_rkhs.experiments paper --envs toy --seeds 2 --algos rkhs2,ppo,sac --timesteps 2000
    python -m sb3_rkhs.experiments paper --envs pendulum --seeds 5 --engine ray --address auto
    python -m sb3_rkhs.experiments budget --budgets 2,5,10,20 --seeds 10
    python -m sb3_rkhs.experiments suite --envs Pendulum-v1,Swimmer-v5 --algos rkhs_ac:defaults,ppo:defaults --seeds 3
    python -m sb3_rkhs.experiments suite --envs Pendulum-v1 --algos rkhs_ac:defaults --seeds 7 --first-seed 3
    python -m sb3_rkhs.experiments report --results results

``paper`` runs algorithms × envs × seeds 0..N-1 (K..K+N-1 with ``--first-seed K``) with the paper's
settings (Figures 1-4), ``budget`` the controllers on Toy with each centre budget (Figure 5),
``suite`` any registered Gymnasium ids with the tuned zoo entries, and ``report`` writes
``<results>/report.md`` and the PNGs under ``<results>/figures/`` from whatever has finished. An
algorithm is given as ``algo`` or ``algo:set``, with ``set`` one of ``zoo`` (the tuned
``zoo_configs`` entries), ``paper`` (the paper's Algorithm 1 settings) or ``defaults`` (the
constructor's defaults); each command has its own default set. Rerunning a sweep skips its finished
runs and retries the failed ones. Each run's config and its origin are printed before the runs
start.
"""

import argparse
import importlib.util
import sys
from pathlib import Path

from sb3_rkhs.experiments.comments import curve_comments
from sb3_rkhs.experiments.configs import (
    BASELINES,
    CENTRE_PARAMETER,
    CONFIG_SETS,
    ENVS,
    PAPER_CONTROLLERS,
    default_config_dir,
    load_entries,
    resolve_algos,
    resolve_env,
    run_label,
    set_folder,
)
from sb3_rkhs.experiments.grid import EVAL_SEEDINGS, Job, budget_grid, env_grid
from sb3_rkhs.experiments.report import write_report
from sb3_rkhs.experiments.runner import ENGINES, run_sweep

#: the continuous-control suite that ``suite`` runs by default: standard Gymnasium and MuJoCo tasks and the paper's own
SUITE: tuple[str, ...] = (
    "Pendulum-v1",
    "rkhs/PendulumSwingup-v0",
    "InvertedDoublePendulum-v5",
    "Swimmer-v5",
    "Reacher-v5",
    "MountainCarContinuous-v0",
    "rkhs/Toy-v0",
)

#: each command's default config set (an algorithm given without ``:set`` takes it)
DEFAULT_SETS: dict[str, str] = {"paper": "paper", "budget": "paper", "suite": "zoo"}


def _names(text: str) -> list[str]:
    names = [part.strip() for part in text.split(",") if part.strip()]
    if not names:
        raise argparse.ArgumentTypeError("expected a comma-separated list")
    return names


def _integers(text: str) -> list[int]:
    try:
        return [int(part) for part in _names(text)]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from exc


def _add_sweep_options(
    parser: argparse.ArgumentParser, default_algos: tuple[str, ...], default_set: str, seeds: int = 10
) -> None:
    parser.add_argument(
        "--seeds",
        type=int,
        default=seeds,
        help=f"number of seeds: runs use seeds K..K+N-1, K from --first-seed (default {seeds})",
    )
    parser.add_argument(
        "--first-seed",
        type=int,
        default=0,
        help="the first seed K (default 0); a later K adds seeds to a results folder without rerunning the first",
    )
    parser.add_argument(
        "--algos",
        type=_names,
        default=list(default_algos),
        help=f"comma-separated algorithms, each ALGO or ALGO:SET with SET in {', '.join(CONFIG_SETS)} "
        f"(default set {default_set}; default {','.join(default_algos)})",
    )
    parser.add_argument(
        "--timesteps",
        type=int,
        default=None,
        help=f"env-step budget of every run (default: n_timesteps of the env's rkhs_ac entry, {default_set} set)",
    )
    parser.add_argument("--results", type=Path, default=Path("results"), help="results folder (default results)")
    parser.add_argument("--engine", choices=ENGINES, default="process", help="process pool or Ray tasks")
    parser.add_argument("--address", default=None, help="Ray cluster address to join (default: start Ray locally)")
    parser.add_argument("--workers", type=int, default=None, help="parallel runs (default: one per core)")
    parser.add_argument(
        "--eval-every", type=int, default=None, help="env steps between evaluations (default budget/50)"
    )
    parser.add_argument("--eval-episodes", type=int, default=10, help="evaluation episodes per point (default 10)")
    parser.add_argument(
        "--eval-seeding",
        choices=EVAL_SEEDINGS,
        default="shared",
        help="shared: every run is evaluated on the same episodes; per_seed: seed k's run on its own (default shared)",
    )
    parser.add_argument(
        "--configs",
        type=Path,
        default=None,
        help="zoo config folder (default: the zoo_configs installed with the package)",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the three subcommands."""
    parser = argparse.ArgumentParser(
        prog="python -m sb3_rkhs.experiments", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    commands = parser.add_subparsers(dest="command", required=True)
    paper = commands.add_parser("paper", help="algorithms × envs × seeds (Figures 1-4)")
    paper.add_argument(
        "--envs",
        type=_names,
        default=list(ENVS),
        help=f"comma-separated envs: {', '.join(ENVS)} or their rkhs/* ids (default all four)",
    )
    _add_sweep_options(paper, (*PAPER_CONTROLLERS, *BASELINES), DEFAULT_SETS["paper"])
    budget = commands.add_parser("budget", help="the controllers with each centre budget on Toy (Figure 5)")
    budget.add_argument("--budgets", type=_integers, default=[2, 5, 10, 20], help="comma-separated centre budgets")
    budget.add_argument("--env", default="toy", help="the env (default toy, as in the paper)")
    _add_sweep_options(budget, PAPER_CONTROLLERS, DEFAULT_SETS["budget"])
    suite = commands.add_parser(
        "suite", help="any registered Gymnasium ids: the defaults and zoo entries against PPO and SAC"
    )
    suite.add_argument(
        "--envs", type=_names, default=list(SUITE), help=f"comma-separated Gymnasium ids (default {','.join(SUITE)})"
    )
    _add_sweep_options(suite, ("rkhs_ac:defaults", "rkhs_ac", "ppo:defaults", "ppo"), DEFAULT_SETS["suite"], seeds=3)
    report = commands.add_parser("report", help="figures and the markdown table from a results folder")
    report.add_argument("--results", type=Path, default=Path("results"), help="results folder (default results)")
    comments = commands.add_parser(
        "comments", help="the measured-curve comment of each config entry, from a results folder"
    )
    comments.add_argument("--results", type=Path, default=Path("results"), help="results folder (default results)")
    comments.add_argument(
        "--set",
        dest="config_set",
        choices=[s for s in CONFIG_SETS if s != "defaults"],
        default="zoo",
        help="the config set whose entries the runs trained (default zoo)",
    )
    comments.add_argument(
        "--algos", type=_names, default=["rkhs_ac"], help="comma-separated algorithm keys (default rkhs_ac)"
    )
    comments.add_argument(
        "--envs", type=_names, default=None, help="comma-separated envs (default: every entry of each file)"
    )
    comments.add_argument(
        "--configs", type=Path, default=None, help="config folder (default: the zoo_configs installed with the package)"
    )
    comments.add_argument("--write", action="store_true", help="write the blocks into the set's YAML files")
    return parser


def _describe(jobs: list[Job]) -> None:
    seen: dict[tuple[str, str, int | None], Job] = {}
    for job in jobs:
        seen.setdefault((job.label, job.env_id, job.budget), job)
    for (label, env_id, budget), job in seen.items():
        centres = "" if budget is None else f", {CENTRE_PARAMETER[job.algo]}={budget}"
        print(
            f"  {label} on {env_id}{centres}: {job.timesteps:,} env steps, eval every {job.eval_every:,}; "
            f"config {job.source}"
        )


def _comments(args: argparse.Namespace) -> None:
    """Print (and with ``--write`` write) the measured-curve comments of each algorithm's entries."""
    config_dir = args.configs if args.configs is not None else default_config_dir()
    folder = set_folder(config_dir, args.config_set)
    assert folder is not None
    for algo in args.algos:
        config_file = folder / f"{algo}.yml"
        env_ids = [resolve_env(name) for name in args.envs] if args.envs else list(load_entries(config_file))
        print(f"## {algo} ({config_file})")
        print(curve_comments(args.results, config_file, run_label(algo, args.config_set), env_ids, args.write))
        print()


def main(argv: list[str] | None = None) -> int:
    """Run a subcommand.

    :param argv: command-line arguments (defaults to ``sys.argv[1:]``)
    :return: the exit status (1 if any run failed)
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "report":
            print(write_report(args.results))
            return 0
        if args.command == "comments":
            _comments(args)
            return 0
        if importlib.util.find_spec("rl_zoo3") is None:  # the runs build their models with rl_zoo3's code
            raise ValueError(f"{args.command} needs rl_zoo3, which is not installed: pip install 'sb3-rkhs[zoo]'")
        algos, skipped = resolve_algos(args.algos, DEFAULT_SETS[args.command])
        for message in skipped:
            print(message)
        if not algos:
            parser.error("no algorithm left to run")
        config_dir = args.configs if args.configs is not None else default_config_dir()
        if not config_dir.is_dir():
            raise ValueError(f"config folder {config_dir} does not exist; pass --configs")
        common = dict(
            timesteps=args.timesteps,
            eval_every=args.eval_every,
            eval_episodes=args.eval_episodes,
            eval_seeding=args.eval_seeding,
            first_seed=args.first_seed,
        )
        if args.command == "budget":
            jobs = budget_grid(args.budgets, algos, args.seeds, config_dir, resolve_env(args.env), **common)
        else:
            envs = list(dict.fromkeys(resolve_env(name) for name in args.envs))
            jobs = env_grid(envs, algos, args.seeds, config_dir, **common)
    except ValueError as exc:
        parser.error(str(exc))
    labels = dict.fromkeys(job.label for job in jobs)
    print(f"{len(jobs)} runs: {', '.join(labels)} × seeds {args.first_seed}..{args.first_seed + args.seeds - 1}")
    _describe(jobs)
    try:
        summary = run_sweep(jobs, args.results, args.engine, args.workers, args.address)
    except (ValueError, RuntimeError) as exc:
        parser.error(str(exc))
    if summary.failures:
        print(
            f"failed: {', '.join(summary.failures)} (tracebacks in their .json; rerun the same command to retry them)"
        )
    print(f"report: python -m sb3_rkhs.experiments report --results {args.results}")
    return 1 if summary.failures else 0


if __name__ == "__main__":
    sys.exit(main())

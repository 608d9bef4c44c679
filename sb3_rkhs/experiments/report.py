"""Figures and tables from a results folder: the paper's Figures 1-5 and a markdown summary.

Per env, one PNG with the mean ± standard error of the undiscounted evaluation return against the
iteration and against env steps, one line per controller and the DP optimum as a dashed line
where it is known (:data:`sb3_rkhs.envs.REFERENCE_OPTIMA`); for the centre-budget sweep, the final return
against the budget. The markdown table gives, per env and controller, the final return (mean ±
s.e.), its IQM with a 95% bootstrap CI, % of optimum, env steps to 90% of the optimum, and the
training wall seconds, and says whether the two best controllers are apart beyond noise.
"""

import csv
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sb3_rkhs.experiments.configs import ALL_ALGOS, ENVS, short_name
from sb3_rkhs.experiments.curves import Curve
from sb3_rkhs.experiments.runner import COLUMNS, atomic_open, read_status
from sb3_rkhs.experiments.stats import N_RESAMPLES, bootstrap_ci, hold, intervals_overlap, iqm, mean_se

#: fraction of the optimum for the "env steps to" column
TARGET = 0.9

#: an iteration axis whose controllers' final iterations differ by more than this factor is drawn symlog
SYMLOG_RATIO = 20


@dataclass
class Run:
    """One finished run read back from its CSV (and status JSON when present).

    :param algo: algorithm key
    :param env_id: Gymnasium id
    :param seed: seed
    :param budget: overridden centre budget (None: a paper-grid run)
    :param curve: the learning curve
    :param source: where its config came from (None: unknown)
    :param timesteps: its env-step budget
    """

    algo: str
    env_id: str
    seed: int
    budget: int | None
    curve: Curve
    source: str | None
    timesteps: int


def read_run(path: Path) -> Run:
    """Read one run's CSV.

    :param path: ``seed_<k>.csv`` with the columns :data:`~sb3_rkhs.experiments.runner.COLUMNS`
    """
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = sorted(set(COLUMNS) - set(reader.fieldnames or []))
        if missing:
            raise ValueError(f"{path}: missing columns {missing}")
        rows = list(reader)
    if not rows:
        raise ValueError(f"{path}: no evaluation points")
    first = rows[0]
    curve = Curve(
        steps=[int(r["steps"]) for r in rows],
        seconds=[float(r["seconds"]) for r in rows],
        undiscounted=[float(r["return_undiscounted"]) for r in rows],
        discounted=[float(r["return_discounted"]) for r in rows],
        iterations=[int(r["iteration"]) for r in rows],
    )
    status = read_status(path.with_suffix(".json")) or {}
    return Run(
        algo=first["algo"],
        env_id=first["env"],
        seed=int(first["seed"]),
        budget=int(first["budget"]) if first["budget"] else None,
        curve=curve,
        source=status.get("config_source"),
        timesteps=int(status.get("timesteps") or curve.steps[-1]),
    )


def load_runs(results: Path) -> list[Run]:
    """Every finished run under ``results`` (a CSV whose status JSON, if any, says done).

    :param results: the results folder
    """
    runs = []
    for path in sorted(Path(results).rglob("seed_*.csv")):
        status = read_status(path.with_suffix(".json"))
        if status is not None and status.get("state") != "done":
            continue
        runs.append(read_run(path))
    return runs


@dataclass
class Summary:
    """One controller's row of the table on one env.

    :param algo: algorithm key
    :param n: seeds
    :param final: mean and standard error of the final undiscounted return
    :param final_discounted: mean and standard error of the final discounted return
    :param iqm: interquartile mean of the final undiscounted return
    :param ci: its 95% percentile-bootstrap interval
    :param worst: the lowest final undiscounted return and its seed
    :param percent: ``final`` mean as % of the optimum (None: no optimum known)
    :param steps_to_target: env steps to :data:`TARGET` of the optimum, as text
    :param seconds: mean training wall seconds
    :param steps_used: median env steps at the end of training (PPO's rollouts may pass the budget)
    """

    algo: str
    n: int
    final: tuple[float, float]
    final_discounted: tuple[float, float]
    iqm: float
    ci: tuple[float, float]
    worst: tuple[float, int]
    percent: float | None
    steps_to_target: str
    seconds: float
    steps_used: int


def steps_to_target_text(curves: list[Curve], optimum: float | None) -> str:
    """Median over seeds of the env steps to reach :data:`TARGET` of the optimum.

    A seed that never reached it counts as infinitely many steps, so the median is "not reached"
    when half or more of the seeds did not; ``(k/n reached)`` says how many did, unless all did.

    :param curves: one curve per seed
    :param optimum: the undiscounted optimum (None: "—")
    """
    if optimum is None:
        return "—"
    steps = [curve.steps_to(TARGET * optimum) for curve in curves]
    reached = sum(s is not None for s in steps)
    median = float(np.median([np.inf if s is None else s for s in steps]))
    count = f"{reached}/{len(steps)} reached"
    if not np.isfinite(median):
        return f"not reached ({count})"
    return f"{median:,.0f}" + ("" if reached == len(steps) else f" ({count})")


def summarise(algo: str, runs: list[Run], optimum: float | None) -> Summary:
    """The table row of one controller's runs on one env.

    :param algo: algorithm key
    :param runs: its runs (one per seed)
    :param optimum: the env's undiscounted optimum (None: unknown)
    """
    finals = np.array([run.curve.undiscounted[-1] for run in runs])
    final = mean_se(finals)
    return Summary(
        algo=algo,
        n=len(runs),
        final=final,
        final_discounted=mean_se([run.curve.discounted[-1] for run in runs]),
        iqm=float(iqm(finals)),
        ci=bootstrap_ci(finals),
        worst=(float(finals.min()), runs[int(np.argmin(finals))].seed),
        percent=None if optimum is None else 100.0 * final[0] / optimum,
        steps_to_target=steps_to_target_text([run.curve for run in runs], optimum),
        seconds=float(np.mean([run.curve.seconds[-1] for run in runs])),
        steps_used=int(np.median([run.curve.steps[-1] for run in runs])),
    )


def _pm(mean_and_se: tuple[float, float]) -> str:
    mean, se = mean_and_se
    return f"{mean:.2f} ± {se:.2f}" if np.isfinite(se) else f"{mean:.2f} (1 seed)"


def _iqm_text(value: float, ci: tuple[float, float], n: int) -> str:
    """ "IQM [low, high]", without the interval for a single seed."""
    return f"{value:.2f}" + (f" [{ci[0]:.2f}, {ci[1]:.2f}]" if n > 1 else "")


def markdown_table(rows: list[Summary]) -> str:
    """The markdown table of one env's controllers.

    :param rows: one summary per controller
    """
    lines = [
        "| controller | seeds | final return (mean ± s.e.) | IQM [95% CI] | worst seed | % of optimum "
        f"| env steps to {TARGET:.0%} of optimum | final discounted return (mean ± s.e.) | wall seconds | env "
        "steps used |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        percent = "—" if r.percent is None else f"{r.percent:.1f}%"
        worst = f"{r.worst[0]:.2f} (seed {r.worst[1]})"
        lines.append(
            f"| {r.algo} | {r.n} | {_pm(r.final)} | {_iqm_text(r.iqm, r.ci, r.n)} | {worst} | {percent} "
            f"| {r.steps_to_target} | {_pm(r.final_discounted)} | {r.seconds:.1f} | {r.steps_used:,} |"
        )
    return "\n".join(lines)


def common_budget_table(by_algo: dict[str, list[Run]], optimum: float | None) -> str:
    """When an env's algorithms ran with different env-step budgets (a slow baseline given a
    smaller one), the table of every algorithm's return at the smallest of them, so that the
    comparison is at equal env steps; empty text when the budgets are equal.

    The value of a run at N steps is its last evaluation at or before N (zero-order hold).

    :param by_algo: the env's runs per algorithm
    :param optimum: the undiscounted optimum (None: unknown)
    """
    if len({run.timesteps for runs in by_algo.values() for run in runs}) < 2:
        return ""
    common = min(run.curve.steps[-1] for runs in by_algo.values() for run in runs)
    lines = [
        f"At the common budget of {common:,} env steps (each run's last evaluation at or before it):",
        "",
        f"| controller | seeds | return at {common:,} steps (mean ± s.e.) | IQM [95% CI] | % of optimum |",
        "|---|---:|---:|---:|---:|",
    ]
    for algo in _algo_order(set(by_algo)):
        values = np.array(
            [float(hold(run.curve.steps, run.curve.undiscounted, np.array([common]))[0]) for run in by_algo[algo]]
        )
        percent = "—" if optimum is None else f"{100.0 * values.mean() / optimum:.1f}%"
        iqm_text = _iqm_text(float(iqm(values)), bootstrap_ci(values), values.size)
        lines.append(f"| {algo} | {values.size} | {_pm(mean_se(values))} | {iqm_text} | {percent} |")
    return "\n".join(lines)


def noise_note(rows: list[Summary]) -> str:
    """Whether the two best controllers by IQM differ beyond noise (their 95% CIs overlap or not).

    :param rows: one summary per controller
    """
    if len(rows) < 2:
        return "Only one controller: nothing to compare."
    ranked = sorted(rows, key=lambda r: r.iqm, reverse=True)
    best, second = ranked[0], ranked[1]
    single = [r.algo for r in (best, second) if r.n < 2]
    if single:
        return f"Noise cannot be judged: {' and '.join(single)} ha{'ve' if len(single) > 1 else 's'} only one seed."
    span = (
        f"{best.algo} [{best.ci[0]:.2f}, {best.ci[1]:.2f}] and {second.algo} [{second.ci[0]:.2f}, {second.ci[1]:.2f}]"
    )
    if intervals_overlap(best.ci, second.ci):
        tied = [r.algo for r in ranked[1:] if intervals_overlap(best.ci, r.ci)]
        return (
            f"Within noise: the best two by IQM, {span}, have overlapping 95% CIs; "
            f"controllers within noise of {best.algo}: {', '.join(tied)}."
        )
    return (
        f"Beyond noise: {best.algo} leads {second.algo}, the second best by IQM; their 95% CIs do not overlap ({span})."
    )


def _algo_order(labels: set[str]) -> list[str]:
    """Labels in the order of :data:`~sb3_rkhs.experiments.configs.ALL_ALGOS` (each algorithm's zoo
    label, then its other sets'), then any others."""

    def rank(label: str) -> tuple[int, str]:
        algo = label.split("-", 1)[0]
        return (ALL_ALGOS.index(algo) if algo in ALL_ALGOS else len(ALL_ALGOS), label)

    return sorted(labels, key=rank)


def aggregate(xs: list[list[float]], ys: list[list[float]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean and standard error over seeds on the union of their evaluation points (zero-order hold),
    up to the shortest seed's last point so that every seed counts at every point.

    :param xs: per seed, increasing evaluation points (steps or iterations)
    :param ys: per seed, the values there
    :return: the grid, the mean and the standard error (nan with one seed)
    """
    end = min(x[-1] for x in xs)
    grid = np.unique(np.concatenate([np.asarray(x, dtype=float) for x in xs]))
    grid = grid[grid <= end]
    values = np.stack([hold(x, y, grid) for x, y in zip(xs, ys, strict=True)])
    mean = values.mean(axis=0)
    se = values.std(axis=0, ddof=1) / np.sqrt(len(xs)) if len(xs) > 1 else np.full_like(mean, np.nan)
    return grid, mean, se


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_curves(env_id: str, by_algo: dict[str, list[Run]], optimum: float | None, path: Path) -> None:
    """One env's learning curves against iteration and env steps (paper Figures 1-4).

    :param env_id: Gymnasium id
    :param by_algo: runs per controller
    :param optimum: the undiscounted DP optimum (None: not drawn)
    :param path: the PNG to write
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for axis, attribute, label in ((axes[0], "iterations", "iteration"), (axes[1], "steps", "env steps")):
        for algo in _algo_order(set(by_algo)):
            runs = by_algo[algo]
            grid, mean, se = aggregate(
                [getattr(r.curve, attribute) for r in runs], [r.curve.undiscounted for r in runs]
            )
            (line,) = axis.plot(grid, mean, drawstyle="steps-post", label=f"{algo} ({len(runs)})")
            if len(runs) > 1:
                axis.fill_between(
                    grid, mean - se, mean + se, step="post", color=line.get_color(), alpha=0.2, linewidth=0
                )
        if optimum is not None:
            axis.axhline(optimum, color="black", linestyle="--", linewidth=1, label="DP optimum")
        axis.set_xlabel(label)
        axis.set_ylabel("undiscounted return (deterministic policy)")
        axis.grid(alpha=0.3)
    finals = [max(r.curve.iterations[-1] for r in runs) for runs in by_algo.values()]
    if min(finals) > 0 and max(finals) / min(finals) > SYMLOG_RATIO:
        axes[0].set_xscale("symlog", linthresh=1)
        axes[0].set_xlim(left=0)
        axes[0].set_xlabel("iteration (symlog; off-policy algorithms count gradient steps)")
    axes[1].legend(loc="lower right", fontsize="small")
    fig.suptitle(f"{env_id}: mean ± standard error over seeds")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_budget(env_id: str, by_algo: dict[str, dict[int, list[Run]]], optimum: float | None, path: Path) -> None:
    """Final return against the centre budget (paper Figure 5).

    :param env_id: Gymnasium id
    :param by_algo: per controller, runs per budget
    :param optimum: the undiscounted DP optimum (None: not drawn)
    :param path: the PNG to write
    """
    plt = _pyplot()
    fig, axis = plt.subplots(figsize=(6.5, 4.5))
    for algo in _algo_order(set(by_algo)):
        budgets = sorted(by_algo[algo])
        stats = [mean_se([r.curve.undiscounted[-1] for r in by_algo[algo][b]]) for b in budgets]
        means = np.array([m for m, _ in stats])
        ses = np.nan_to_num(np.array([s for _, s in stats]))
        axis.errorbar(budgets, means, yerr=ses, marker="o", capsize=3, label=algo)
    if optimum is not None:
        axis.axhline(optimum, color="black", linestyle="--", linewidth=1, label="DP optimum")
    axis.set_xscale("log")
    ticks = sorted({b for per in by_algo.values() for b in per})
    axis.set_xticks(ticks, labels=[str(b) for b in ticks])
    axis.minorticks_off()
    axis.set_xlabel("centre budget (max_centres / n_centres)")
    axis.set_ylabel("final undiscounted return")
    axis.set_title(f"{env_id}: final return against the centre budget")
    axis.grid(alpha=0.3)
    axis.legend(fontsize="small")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def budget_table(by_algo: dict[str, dict[int, list[Run]]]) -> str:
    """The markdown table of the final undiscounted return (mean ± s.e. and the number of seeds) of
    each controller at each centre budget (paper Figure 5).

    :param by_algo: per controller, runs per budget
    """
    budgets = sorted({b for per in by_algo.values() for b in per})
    lines = ["| controller | " + " | ".join(f"{b} centres" for b in budgets) + " |", "|---|" + "---:|" * len(budgets)]
    for algo in _algo_order(set(by_algo)):
        cells = []
        for b in budgets:
            rs = by_algo[algo].get(b, [])
            cells.append(f"{_pm(mean_se([r.curve.undiscounted[-1] for r in rs]))} ({len(rs)})" if rs else "—")
        lines.append(f"| {algo} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def group_runs(runs: list[Run]) -> tuple[dict[str, dict[str, list[Run]]], dict[str, dict[str, dict[int, list[Run]]]]]:
    """The runs per env and label (env grids), and per env, label and centre budget (budget sweeps).

    :param runs: finished runs (see :func:`load_runs`)
    """
    grids: dict[str, dict[str, list[Run]]] = defaultdict(lambda: defaultdict(list))
    budgets: dict[str, dict[str, dict[int, list[Run]]]] = defaultdict(lambda: defaultdict(lambda: defaultdict(list)))
    for run in runs:
        if run.budget is None:
            grids[run.env_id][run.algo].append(run)
        else:
            budgets[run.env_id][run.algo][run.budget].append(run)
    return grids, budgets


def _seed_text(runs: list[Run]) -> str:
    seeds = sorted({r.seed for r in runs})
    return (
        f"{seeds[0]}–{seeds[-1]}"
        if seeds == list(range(seeds[0], seeds[-1] + 1)) and len(seeds) > 1
        else ", ".join(map(str, seeds))
    )


def _budget_text(runs: list[Run]) -> str:
    return ", ".join(f"{b:,}" for b in sorted({r.timesteps for r in runs}))


def write_report(results: Path) -> str:
    """Write the figures under ``results/figures/`` and ``results/report.md``; return the markdown.

    :param results: the results folder of one or more sweeps
    """
    from sb3_rkhs.envs import REFERENCE_OPTIMA

    results = Path(results)
    if not results.is_dir():
        raise ValueError(f"results folder {results} does not exist")
    runs = load_runs(results)
    if not runs:
        raise ValueError(f"no finished runs (seed_*.csv) under {results}")
    paper, budget = group_runs(runs)

    lines = [
        "# Results",
        "",
        f"Made by `python -m sb3_rkhs.experiments report --results {results}` from {len(runs)} finished runs.",
        "",
        "Returns are of the deterministic policy, averaged over the evaluation episodes of each point; the final "
        "return is the last point (the end of training), one value per seed. Every training env step counts "
        "(line-search episodes included); evaluation episodes do not. IQM: interquartile mean over seeds, with a 95% "
        f"percentile-bootstrap CI ({N_RESAMPLES} resamples, fixed seed). Worst seed: the lowest final return and its "
        f"seed. % of optimum: mean final return over the "
        f"DP optimum. Env steps to {TARGET:.0%}: first evaluation at or above {TARGET:.0%} of the optimum, median over "
        "seeds. Wall seconds: training only (evaluation excluded), mean over seeds.",
    ]
    order = list(ENVS.values())
    for env_id in sorted(paper, key=lambda e: (order.index(e) if e in order else len(order), e)):
        by_algo = paper[env_id]
        optimum = REFERENCE_OPTIMA.get(env_id, {}).get("undiscounted")
        figure = Path("figures") / f"{short_name(env_id)}_curves.png"
        plot_curves(env_id, by_algo, optimum, results / figure)
        env_runs = [r for rs in by_algo.values() for r in rs]
        rows = [summarise(algo, by_algo[algo], optimum) for algo in _algo_order(set(by_algo))]
        lines += [
            "",
            f"## {env_id}",
            "",
            f"Env-step budget per run: {_budget_text(env_runs)}; seeds {_seed_text(env_runs)}; DP optimum "
            + (f"{optimum} (undiscounted)." if optimum is not None else "unknown."),
            "",
            f"![{env_id} learning curves]({figure.as_posix()})",
            "",
            markdown_table(rows),
            "",
            noise_note(rows),
            "",
            *([common, ""] if (common := common_budget_table(by_algo, optimum)) else []),
            "Configs:",
            *[
                f"- {algo}: {by_algo[algo][0].source or 'unknown (no status JSON)'}"
                for algo in _algo_order(set(by_algo))
            ],
        ]
    for env_id, by_budget in sorted(budget.items()):
        optimum = REFERENCE_OPTIMA.get(env_id, {}).get("undiscounted")
        figure = Path("figures") / f"budget_{short_name(env_id)}.png"
        plot_budget(env_id, by_budget, optimum, results / figure)
        env_runs = [r for per in by_budget.values() for rs in per.values() for r in rs]
        lines += [
            "",
            f"## Centre budget on {env_id}",
            "",
            f"Final undiscounted return, mean ± s.e. (seeds). Env-step budget per run: {_budget_text(env_runs)}; "
            f"seeds {_seed_text(env_runs)}.",
            "",
            f"![{env_id} centre budget]({figure.as_posix()})",
            "",
            budget_table(by_budget),
        ]
    text = "\n".join(lines) + "\n"
    with atomic_open(results / "report.md") as f:
        f.write(text)
    return text

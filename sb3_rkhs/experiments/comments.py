"""The measured-curve comment of each config entry, written from a sweep's results.

Every entry of the YAML configs carries a comment with the learning curve it produced. This module
writes that comment from the tidy CSVs and status JSONs of a sweep (the runner's results folder),
so the figures in the YAML are the measured ones: seeds, env steps, evaluation episodes, the
per-seed final undiscounted returns, their median as a share of the DP optimum
(``sb3_rkhs.envs.REFERENCE_OPTIMA``) and the median curve at a few points.

    python -m sb3_rkhs.experiments comments --results results/paper --set paper --algos para,nat,parac,rkhs1
    python -m sb3_rkhs.experiments comments --results results/paper --set paper --algos para,nat,parac,rkhs1 --write

``--write`` puts each block right above its entry in the set's ``<algo>.yml``, replacing the block
that a previous ``--write`` put there (it starts with ``# <env id> measured:`` and runs to the
entry); other comments are kept.
"""

from pathlib import Path

import numpy as np

from sb3_rkhs.envs import REFERENCE_OPTIMA
from sb3_rkhs.experiments.report import read_run
from sb3_rkhs.experiments.runner import read_status


def read_runs(folder: Path) -> list[tuple[dict, np.ndarray, np.ndarray, np.ndarray]]:
    """(status, steps, undiscounted, discounted) of every finished run in one (env, algo) folder.

    The CSVs are read by the report's :func:`~sb3_rkhs.experiments.report.read_run`; the status JSON
    (which holds the evaluation settings) must say done.
    """
    runs = []
    for status_path in sorted(folder.glob("seed_*.json")):
        status = read_status(status_path)
        csv_path = status_path.with_suffix(".csv")
        if status is None or status.get("state") != "done" or not csv_path.is_file():
            continue
        curve = read_run(csv_path).curve
        runs.append((status, np.array(curve.steps), np.array(curve.undiscounted), np.array(curve.discounted)))
    return runs


def _seeds(seeds: list[int]) -> str:
    if seeds == list(range(seeds[0], seeds[-1] + 1)) and len(seeds) > 2:
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(map(str, seeds))


def _k(steps: int) -> str:
    return f"{steps // 1000}k" if steps >= 1000 else str(steps)


def comment(env_id: str, runs: list, source: str, points: int = 6) -> str:
    """The comment block of one entry (lines starting with ``#``).

    :param env_id: the entry's env id
    :param runs: the entry's finished runs, from :func:`read_runs`
    :param source: where the runs are (printed in the block)
    :param points: points of the median curve to quote
    """
    spec = runs[0][0]["spec"]
    seeds = sorted(r[0]["seed"] for r in runs)
    finals = [r[2][-1] for r in runs]
    median = float(np.median(finals))
    optimum = REFERENCE_OPTIMA.get(env_id, {}).get("undiscounted")
    share = f" = {median / optimum:.0%} of the DP optimum {optimum}" if optimum else ""
    text = (
        f"{env_id} measured ({source}): seeds {_seeds(seeds)}; {_k(int(runs[0][1][-1]))} env steps, deterministic "
        f"evaluation on {spec['eval_episodes']} episodes every {_k(spec['eval_every'])} steps: final returns "
        f"{', '.join(f'{v:.2f}' for v in finals)} (mean {np.mean(finals):.2f}, median {median:.2f}{share}; discounted "
        f"{np.median([r[3][-1] for r in runs]):.2f})."
    )
    lengths = {len(r[1]) for r in runs}
    if len(lengths) == 1:
        steps = runs[0][1]
        curve = np.median([r[2] for r in runs], axis=0)
        picks = np.unique(np.linspace(1, len(steps) - 1, min(points, len(steps) - 1)).round().astype(int))
        text += " Median curve: " + ", ".join(f"{curve[i]:.1f} at {_k(int(steps[i]))}" for i in picks) + "."
    return wrap(text)


def wrap(text: str, width: int = 100) -> str:
    """``text`` as ``#`` comment lines of at most ``width`` characters."""
    lines, line = [], "#"
    for word in text.split():
        if len(line) + 1 + len(word) > width:
            lines.append(line)
            line = "#"
        line += " " + word
    return "\n".join([*lines, line])


def write_blocks(path: Path, blocks: dict[str, str]) -> None:
    """Put ``blocks[env_id]`` right above the entry ``env_id:`` of the YAML file, replacing an old block."""
    out, skipping = [], False
    for line in path.read_text().splitlines():
        key = line[:-1] if line.endswith(":") and not line.startswith((" ", "#")) else None
        if any(line.startswith(f"# {env} measured") for env in blocks):
            skipping = True
        if key is not None:
            skipping = False
            if key in blocks:
                out.extend(blocks[key].splitlines())
        if not skipping:
            out.append(line)
    path.write_text("\n".join(out) + "\n")


def curve_comments(results: Path, config_file: Path, label: str, env_ids: list[str], write: bool) -> str:
    """The comment blocks of one algorithm's entries, from ``results/<env>/<label>/``; with ``write``
    they go into ``config_file`` too.

    :param results: the sweep's results folder
    :param config_file: the algorithm's YAML file in its config set
    :param label: the runs' label: the algorithm and its config set
        (:func:`~sb3_rkhs.experiments.configs.run_label`)
    :param env_ids: the entries' env ids
    :param write: write the blocks into ``config_file``
    :return: the blocks, one after the other
    """
    from sb3_rkhs.experiments.configs import short_name

    blocks = {}
    for env_id in env_ids:
        folder = Path(results) / short_name(env_id) / label
        runs = read_runs(folder)
        if runs:
            blocks[env_id] = comment(env_id, runs, str(folder))
        else:
            blocks[env_id] = f"# {env_id} measured: no finished run in {folder}"
    if write:
        write_blocks(config_file, blocks)
    return "\n".join(blocks.values())

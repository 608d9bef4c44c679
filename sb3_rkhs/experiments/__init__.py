"""Reproduce the paper's experiments and race SB3's PPO and SAC: a sweep runner and its reports.

::

    python -m sb3_rkhs.experiments paper --envs toy,mountaincar --seeds 10
    python -m sb3_rkhs.experiments budget --budgets 2,5,10,20 --seeds 10
    python -m sb3_rkhs.experiments report --results results

A sweep is a grid of algorithms × environments × seeds (:mod:`~sb3_rkhs.experiments.grid`); each
run trains one rl-zoo config entry (:mod:`~sb3_rkhs.experiments.configs`) with a fixed seed and
env-step budget and records its learning curve as a tidy CSV
(:mod:`~sb3_rkhs.experiments.runner`, locally in a process pool or as Ray tasks, resumable);
:mod:`~sb3_rkhs.experiments.report` draws the figures and writes the table.
"""

from sb3_rkhs.experiments.configs import ENVS, RunConfig, build_model, parse_python_kwargs, resolve_config
from sb3_rkhs.experiments.curves import Curve, CurveCallback, evaluate
from sb3_rkhs.experiments.grid import Job, budget_grid, env_grid
from sb3_rkhs.experiments.report import write_report
from sb3_rkhs.experiments.runner import RunResult, SweepSummary, execute, run_sweep

__all__ = [
    "ENVS",
    "Curve",
    "CurveCallback",
    "Job",
    "RunConfig",
    "RunResult",
    "SweepSummary",
    "budget_grid",
    "build_model",
    "env_grid",
    "evaluate",
    "execute",
    "parse_python_kwargs",
    "resolve_config",
    "run_sweep",
    "write_report",
]

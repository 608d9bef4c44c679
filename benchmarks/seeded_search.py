"""An Optuna search of a zoo entry in which every trial is scored on several fixed seeds.

rl-zoo's ``-optimize`` (``python -m sb3_rkhs.zoo train ... -optimize``) scores a trial by one
unseeded run. On a task whose runs differ more between seeds than between nearby settings
(rkhs/MountainCar-v0: at one setting, final returns from 12.9 to 19.5 over ten seeds), that score
ranks trials by their luck. Here a trial trains the entry, with the sampled values in place of the
entry's, on each of ``--seeds`` (fixed seeds, by default 100-103, apart from the seeds 0-9 that the
tables use, so that a setting chosen here is then measured on seeds it was not chosen on) and is
scored by the mean final return (the deterministic policy on ``--eval-episodes`` episodes, the
sweep's shared evaluation episodes). After each seed the trial reports its running mean, and the
median pruner stops a trial whose running mean, from its second seed on, is below the median of
earlier trials at the same seed.

The space is local, centred on the ``rkhs2`` MountainCar entry (``--space local``): bandwidth scale
0.6-1.8, σ₀ 1-3 action half-ranges, σ decay per iteration 0.95-0.997, 10-40 episodes per batch,
50-200 centres, the importance or the plain line search, ESS floors 0.2-0.6 and γ in {0.98,
0.99, 0.995}. The entry itself is the study's first trial, so its score on the same seeds is the
bar. ``--space zoo`` uses the zoo's own sampler (:data:`sb3_rkhs.hyperparams.SAMPLERS`), the wide
space of ``-optimize``; the entry's ``policy_kwargs`` are kept and extended by the sampled ones.

``--fixed NAME=VALUE`` (repeatable) holds one of the space's raw parameters at a value in every
trial (Optuna's ``PartialFixedSampler``): ``--space zoo --fixed one_minus_gamma=0.01`` searches
RKHSSAC's space at γ = 0.99, where a setting could be a default for tasks that need that horizon.

Every finished trial is appended to ``RESULTS/trials.jsonl`` (its values, per-seed returns and
training seconds), and the study lives in ``RESULTS/study.db``, so a second process started with
the same ``--results`` shares the study (one process per core) and a rerun resumes it.
``--warm-start OTHER`` enqueues, after the entry, the best ``--warm-start-top`` complete trials of
another search's folder: a search on more seeds can so re-rank the best settings of a cheaper one
before it samples its own.

    python benchmarks/seeded_search.py --algo rkhs2 --env rkhs/MountainCar-v0 --n-trials 20 \\
        --results benchmarks/results/mountaincar_zoo_search/seeded
    python benchmarks/seeded_search.py --algo rkhs_sac --env rkhs/PendulumSwingup-v0 --set defaults \\
        --space zoo --fixed one_minus_gamma=0.01 --seeds 100,101 --eval-episodes 10 --timesteps 10000 --results R
    python benchmarks/seeded_search.py ... --report   # the best trials so far
"""

import argparse
import ast
import inspect
import json
import math
import time
import warnings
from pathlib import Path
from typing import Any

import optuna

from sb3_rkhs.experiments.configs import _as_kwargs, algorithm_class, default_config_dir, resolve_config
from sb3_rkhs.experiments.grid import Job
from sb3_rkhs.experiments.runner import execute
from sb3_rkhs.hyperparams import SAMPLERS, extending_entry_policy_kwargs

#: the local space's choices (see the module docstring)
LOCAL_N_EPISODES = [10, 15, 20, 30, 40]
LOCAL_CENTRES = [50, 100, 200]
LOCAL_GAMMAS = [0.98, 0.99, 0.995]


def sample_local(trial: optuna.Trial) -> dict[str, Any]:
    """The local space around the rkhs2 MountainCar entry, as constructor keyword arguments.

    :param trial: the Optuna trial
    """
    return {
        "policy_kwargs": {
            "bandwidth_scale": trial.suggest_float("bandwidth_scale", 0.6, 1.8, log=True),
            "sigma_init": trial.suggest_float("sigma_init", 1.0, 3.0, log=True),
        },
        "sigma_decay": 1.0 - trial.suggest_float("one_minus_sigma_decay", 0.003, 0.05, log=True),
        "n_episodes": trial.suggest_categorical("n_episodes", LOCAL_N_EPISODES),
        "max_centres": trial.suggest_categorical("max_centres", LOCAL_CENTRES),
        "step_size": trial.suggest_categorical("step_size", ["importance", "line_search"]),
        "min_ess_fraction": trial.suggest_float("min_ess_fraction", 0.2, 0.6),
        "gamma": trial.suggest_categorical("gamma", LOCAL_GAMMAS),
    }


def entry_as_local_params(entry: dict[str, Any], algo: str) -> dict[str, Any]:
    """The local space's raw values that reproduce ``entry`` (for enqueueing it as the first trial).

    :param entry: the zoo entry's hyperparameters (``policy_kwargs`` a dict or a ``dict(...)`` string)
    :param algo: the algorithm key, whose constructor's defaults stand for what the entry leaves out
    :raises ValueError: if the entry lies outside the local space's categorical choices
    """
    policy_kwargs = _as_kwargs(entry.get("policy_kwargs") or {})
    params = {
        "bandwidth_scale": float(policy_kwargs.get("bandwidth_scale", 1.0)),
        "sigma_init": float(policy_kwargs["sigma_init"]),
        "one_minus_sigma_decay": 1.0 - float(entry["sigma_decay"]),
        "n_episodes": int(entry["n_episodes"]),
        "max_centres": int(entry["max_centres"]),
        "step_size": str(entry["step_size"]),
        "min_ess_fraction": float(entry["min_ess_fraction"]),
        "gamma": float(entry.get("gamma", inspect.signature(algorithm_class(algo)).parameters["gamma"].default)),
    }
    for name, choices in (("n_episodes", LOCAL_N_EPISODES), ("max_centres", LOCAL_CENTRES), ("gamma", LOCAL_GAMMAS)):
        if params[name] not in choices:
            raise ValueError(f"the entry's {name}={params[name]} is not among the local space's choices {choices}")
    return params


def with_sampled(entry: dict[str, Any], sampled: dict[str, Any]) -> dict[str, Any]:
    """The entry with the sampled values in place of its own; sampled ``policy_kwargs`` extend the entry's.

    :param entry: the zoo entry's hyperparameters
    :param sampled: constructor keyword arguments from a sampler
    """
    return {**entry, **extending_entry_policy_kwargs(sampled, _as_kwargs(entry.get("policy_kwargs") or {}))}


def parse_fixed(items: list[str]) -> dict[str, Any]:
    """``NAME=VALUE`` items as a dict of raw parameter values (Python literals, else strings).

    :param items: the ``--fixed`` arguments
    :raises ValueError: on an item without ``=`` or a name given twice
    """
    fixed: dict[str, Any] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name:
            raise ValueError(f"--fixed takes NAME=VALUE, got {item!r}")
        if name in fixed:
            raise ValueError(f"--fixed gives {name} twice")
        try:
            fixed[name] = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            fixed[name] = text
    return fixed


def check_fixed_names(fixed: dict[str, Any], sampled_names: set[str]) -> None:
    """Raise a ValueError naming the ``--fixed`` names that the space does not sample (they would hold nothing).

    :param fixed: the ``--fixed`` values
    :param sampled_names: the raw parameter names of a sampled trial
    """
    unknown = sorted(set(fixed) - sampled_names)
    if unknown:
        raise ValueError(f"--fixed names {unknown} that the space does not sample; it samples {sorted(sampled_names)}")


def objective(args: argparse.Namespace, entry: dict[str, Any], source: str, log: Path, fixed: dict[str, Any]) -> Any:
    """The trial's objective: the mean final return over ``args.seeds``, pruned after each seed."""

    def score(trial: optuna.Trial) -> float:
        sampled = sample_local(trial) if args.space == "local" else SAMPLERS[args.algo][0](trial, 1, 1, {})
        check_fixed_names(fixed, set(trial.params))
        hyperparams = with_sampled(entry, sampled)
        returns: list[float] = []
        seconds: list[float] = []
        for k, seed in enumerate(args.seeds):
            job = Job(
                args.algo, args.env, seed, hyperparams, source, int(hyperparams["n_timesteps"]), args.eval_episodes
            )
            result = execute(job)
            if result.state != "done" or result.final_return is None:
                raise RuntimeError(f"trial {trial.number}, seed {seed} failed: {result.error}\n{result.traceback}")
            returns.append(result.final_return)
            seconds.append(float(result.train_seconds or 0.0))
            trial.set_user_attr("returns", returns)
            trial.report(sum(returns) / len(returns), k)
            if k + 1 < len(args.seeds) and trial.should_prune():
                _append(log, trial.number, "pruned", trial.params, args.seeds, returns, seconds)
                raise optuna.TrialPruned()
        _append(log, trial.number, "complete", trial.params, args.seeds, returns, seconds)
        return sum(returns) / len(returns)

    return score


def _append(
    log: Path,
    number: int,
    state: str,
    params: dict[str, Any],
    seeds: list[int],
    returns: list[float],
    seconds: list[float],
) -> None:
    """Append one trial's record to the JSON-lines log."""
    record = {
        "trial": number,
        "state": state,
        "params": params,
        "seeds": seeds[: len(returns)],
        "returns": returns,
        "mean": sum(returns) / len(returns),
        "train_seconds": seconds,
        "finished": time.time(),
    }
    with log.open("a") as handle:
        handle.write(json.dumps(record) + "\n")


def read_log(log: Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Every record of a trials log, and its complete trials best first (both empty without a log)."""
    records = [json.loads(line) for line in log.read_text().splitlines() if line.strip()] if log.exists() else []
    return records, sorted((r for r in records if r["state"] == "complete"), key=lambda r: -r["mean"])


def first_trials(entry: dict[str, Any], algo: str, warm_start: Path | None, top: int) -> list[dict[str, Any]]:
    """The local space's trials a new study starts with: the entry, then another search's best.

    :param entry: the zoo entry's hyperparameters
    :param algo: the algorithm key
    :param warm_start: another search's results folder, or ``None`` for the entry alone
    :param top: how many of its best complete trials to take (the entry's own trial is not repeated)
    """
    first = entry_as_local_params(entry, algo)
    if warm_start is None:
        return [first]
    best = [record["params"] for record in read_log(warm_start / "trials.jsonl")[1] if record["params"] != first]
    return [first, *best[:top]]


def report(log: Path, top: int) -> None:
    """Print the best complete trials of the log, best first, and a count of the rest."""
    records, complete = read_log(log)
    print(f"{len(records)} trials logged: {len(complete)} complete, {len(records) - len(complete)} pruned")
    for record in complete[:top]:
        returns = ", ".join(f"{x:.2f}" for x in record["returns"])
        params = ", ".join(
            f"{key}={value:.4g}" if isinstance(value, float) else f"{key}={value}"
            for key, value in record["params"].items()
        )
        print(f"  trial {record['trial']}: mean {record['mean']:.2f} ({returns}) | {params}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algo", default="rkhs2")
    parser.add_argument("--env", default="rkhs/MountainCar-v0")
    parser.add_argument("--set", default="zoo", help="the config set of the entry (default zoo)")
    parser.add_argument("--space", choices=["local", "zoo"], default="local")
    parser.add_argument("--seeds", type=lambda s: [int(x) for x in s.split(",")], default=[100, 101, 102, 103])
    parser.add_argument("--n-trials", type=int, default=20, help="trials this process runs")
    parser.add_argument("--timesteps", type=int, default=None, help="env steps per run (default: the entry's)")
    parser.add_argument("--eval-episodes", type=int, default=1000)
    parser.add_argument("--n-startup-trials", type=int, default=8)
    parser.add_argument("--sampler-seed", type=int, default=None)
    parser.add_argument("--results", type=Path, required=True)
    parser.add_argument(
        "--warm-start",
        type=Path,
        default=None,
        help="another search's results folder: its --warm-start-top best complete trials are enqueued after the entry",
    )
    parser.add_argument("--warm-start-top", type=int, default=4)
    parser.add_argument(
        "--fixed",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="hold a raw parameter of the space at a value in every trial (repeatable)",
    )
    parser.add_argument("--report", action="store_true", help="print the best trials and exit")
    parser.add_argument("--top", type=int, default=8)
    args = parser.parse_args()
    if args.n_trials < 1 or not args.seeds or args.eval_episodes < 1 or args.warm_start_top < 1:
        raise ValueError("--n-trials, --seeds, --eval-episodes and --warm-start-top must be positive")
    if args.warm_start is not None and args.space != "local":
        raise ValueError("--warm-start enqueues trials of the local space; it needs --space local")
    if args.warm_start is not None and not (args.warm_start / "trials.jsonl").exists():
        raise ValueError(f"--warm-start {args.warm_start} has no trials.jsonl")
    fixed = parse_fixed(args.fixed)
    args.results.mkdir(parents=True, exist_ok=True)
    log = args.results / "trials.jsonl"
    if args.report:
        report(log, args.top)
        return
    config = resolve_config(args.algo, args.env, default_config_dir(), args.timesteps, config_set=args.set)
    entry = config.hyperparams
    if not math.isfinite(float(entry["n_timesteps"])):
        raise ValueError("the entry has no finite n_timesteps")
    storage = optuna.storages.RDBStorage(
        f"sqlite:///{args.results / 'study.db'}", engine_kwargs={"connect_args": {"timeout": 60}}
    )
    sampler: optuna.samplers.BaseSampler = optuna.samplers.TPESampler(
        n_startup_trials=args.n_startup_trials, seed=args.sampler_seed
    )
    if fixed:
        with warnings.catch_warnings():  # experimental in name only: stable since Optuna 2.4
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            sampler = optuna.samplers.PartialFixedSampler(fixed, sampler)
    study = optuna.create_study(
        study_name="seeded",
        storage=storage,
        load_if_exists=True,
        direction="maximize",
        sampler=sampler,
        pruner=optuna.pruners.MedianPruner(n_startup_trials=args.n_startup_trials, n_warmup_steps=1),
    )
    if args.space == "local" and not study.trials:
        for params in first_trials(entry, args.algo, args.warm_start, args.warm_start_top):
            study.enqueue_trial(params)
    held = f"; fixed {fixed}" if fixed else ""
    episodes = f"{args.eval_episodes} evaluation episodes"
    print(f"{args.algo} on {args.env} ({config.source}); seeds {args.seeds}; {episodes}{held}")
    study.optimize(objective(args, entry, config.source, log, fixed), n_trials=args.n_trials)
    report(log, args.top)


if __name__ == "__main__":
    main()

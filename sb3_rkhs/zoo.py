"""rl-baselines3-zoo entry points with the sb3-rkhs algorithms, envs and Optuna samplers registered.

Usage::

    python -m sb3_rkhs.zoo train --algo rkhs_ac --env rkhs/Toy-v0 -tb runs/
    python -m sb3_rkhs.zoo train --algo rkhs_ac --env rkhs/Toy-v0 -conf zoo_configs/rkhs_ac.yml -tb runs/
    python -m sb3_rkhs.zoo train --algo rkhs_ac --env rkhs/Toy-v0 -conf zoo_configs/rkhs_ac.yml \\
        -i logs/rkhs_ac/rkhs-Toy-v0_1/rkhs-Toy-v0.zip -n 5000
    python -m sb3_rkhs.zoo train --algo rkhs_ac --env rkhs/Toy-v0 -conf zoo_configs/rkhs_ac.yml \\
        -optimize --n-trials 20 --storage sqlite:///study.db --study-name toy
    python -m sb3_rkhs.zoo enjoy --algo rkhs_ac --env rkhs/Toy-v0 -f logs/ --no-render -n 1000
    python -m sb3_rkhs.zoo record_video --algo rkhs_ac --env rkhs/Toy-v0 -f logs/ -n 200

Every flag after the subcommand is rl_zoo3's own (``python -m sb3_rkhs.zoo train -h`` lists them).
Without ``-conf``/``--conf-file``, ``train`` of one of the package's algorithms reads the package's
own ``zoo_configs/<algo>.yml`` (installed inside the package), or, for the paper's comparators,
which have only the paper's settings, ``zoo_configs/paper/<algo>.yml``, from any working directory.
The ``rkhs/*`` envs are registered on import, so ``--gym-packages`` is not needed (and
``record_video`` has no such flag). Several ``-optimize`` workers given the same ``--storage`` and
``--study-name`` share one study. The zoo's code runs unchanged but for one change to ``-optimize``
(:class:`ExperimentManager`): a trial's sampled ``policy_kwargs`` update the entry's instead of
replacing them. Otherwise this module only adds entries to ``rl_zoo3.ALGOS`` and to its
hyperparameter sampler and converter tables, then calls the zoo.
"""

import argparse
import functools
import importlib
import runpy
import sys
from collections.abc import Callable
from typing import Any

try:
    import rl_zoo3
    import rl_zoo3.exp_manager
    import rl_zoo3.hyperparams_opt
    import rl_zoo3.train
except ModuleNotFoundError as exc:  # the [zoo] extra is not installed
    if exc.name != "rl_zoo3":
        raise
    MISSING = "python -m sb3_rkhs.zoo needs rl_zoo3, which is not installed: pip install 'sb3-rkhs[zoo]'"
    if __name__ == "__main__":
        sys.exit(f"error: {MISSING}")
    raise ModuleNotFoundError(MISSING, name="rl_zoo3") from exc

from sb3_rkhs import ALGOS
from sb3_rkhs.experiments.configs import default_config_dir
from sb3_rkhs.hyperparams import SAMPLERS, extending_entry_policy_kwargs

COMMANDS = ("train", "enjoy", "record_video")

#: the ``policy_kwargs`` of the entry being tuned, which the package's samplers extend (set by
#: :meth:`ExperimentManager.hyperparameters_optimization` before any trial starts, read by the trials)
_ENTRY_POLICY_KWARGS: dict[str, Any] = {}


def keeping_entry_policy_kwargs(sampler: Callable[..., dict[str, Any]]) -> Callable[..., dict[str, Any]]:
    """``sampler``, but the ``policy_kwargs`` it returns extend the tuned entry's instead of replacing them.

    rl_zoo3 builds a trial's model from ``{**entry, **sampled}``, so an entry's policy options that
    the search does not sample (``linear=False``, a per-dimension ``bandwidth``) would be dropped
    and the search would tune another model than the entry's. Sampled keys win over the entry's.

    :param sampler: one of the package's Optuna samplers, ``(trial, n_actions, n_envs, additional_args) -> kwargs``
    :return: the wrapped sampler
    """

    @functools.wraps(sampler)
    def sample(*args: Any, **kwargs: Any) -> dict[str, Any]:
        return extending_entry_policy_kwargs(sampler(*args, **kwargs), _ENTRY_POLICY_KWARGS)

    return sample


class ExperimentManager(rl_zoo3.exp_manager.ExperimentManager):
    """rl_zoo3's experiment manager; in ``-optimize`` the trials keep the entry's policy options.

    Each trial's ``policy_kwargs`` are the entry's updated with the sampled ones (see
    :func:`keeping_entry_policy_kwargs`). ``--trial-id`` (train the study's trial again) still
    takes the trial's ``policy_kwargs`` as the zoo does: give the entry's other policy options with
    ``--hyperparams policy_kwargs:"dict(...)"``.
    """

    def hyperparameters_optimization(self) -> None:
        """Run the zoo's study with the entry's ``policy_kwargs`` made visible to the samplers."""
        entry = self._hyperparams.get("policy_kwargs") or {}
        if not isinstance(entry, dict):
            raise ValueError(f"the entry's policy_kwargs must be a dict (or a string of one), got {entry!r}")
        _ENTRY_POLICY_KWARGS.clear()
        _ENTRY_POLICY_KWARGS.update(entry)
        try:
            super().hyperparameters_optimization()
        finally:
            _ENTRY_POLICY_KWARGS.clear()


def register() -> None:
    """Add the package's algorithms to ``rl_zoo3.ALGOS``, their samplers to the zoo's Optuna tables, and
    make ``train`` use :class:`ExperimentManager`."""
    rl_zoo3.ALGOS.update(ALGOS)
    rl_zoo3.train.ExperimentManager = ExperimentManager  # type: ignore[misc]  # the name train() builds
    for key, (sampler, converter) in SAMPLERS.items():
        rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER[key] = keeping_entry_policy_kwargs(sampler)
        rl_zoo3.hyperparams_opt.HYPERPARAMS_CONVERTER[key] = converter  # type: ignore[assignment]  # a plain dict of functions


def with_default_config(args: list[str]) -> list[str]:
    """``train`` arguments, with ``-conf`` naming the package's YAML when none is given and the algo is ours
    (``<algo>.yml``, else the paper set's ``paper/<algo>.yml``).

    rl_zoo3 would otherwise look for ``hyperparams/<algo>.yml`` inside rl_zoo3 itself.

    :param args: the flags after ``train``
    """
    parser = argparse.ArgumentParser(add_help=False, exit_on_error=False)
    parser.add_argument("--algo", default="ppo")
    parser.add_argument("-conf", "--conf-file", default=None)
    try:
        known, _ = parser.parse_known_args(args)
    except argparse.ArgumentError:  # malformed flags: rl_zoo3's own parser reports them
        return args
    if known.conf_file is not None or known.algo not in ALGOS:
        return args
    for packaged in (default_config_dir() / f"{known.algo}.yml", default_config_dir() / "paper" / f"{known.algo}.yml"):
        if packaged.is_file():
            return [*args, "-conf", str(packaged)]
    return args


def main(argv: list[str] | None = None) -> None:
    """Run ``train``, ``enjoy`` or ``record_video`` of rl_zoo3 with the remaining arguments.

    :param argv: the subcommand and its rl_zoo3 flags (defaults to ``sys.argv[1:]``)
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in ("-h", "--help"):
        print(__doc__)
        return
    if not argv or argv[0] not in COMMANDS:
        given = repr(argv[0]) if argv else "nothing"
        print(f"{__doc__}\nerror: expected a subcommand in {COMMANDS}, got {given}", file=sys.stderr)
        raise SystemExit(2)
    command = argv[0]
    register()
    args = with_default_config(argv[1:]) if command == "train" else argv[1:]
    sys.argv = [f"python -m sb3_rkhs.zoo {command}", *args]  # argv[0] is argparse's program name
    if command == "record_video":  # its code lives under `if __name__ == "__main__"`, not in a function
        runpy.run_module("rl_zoo3.record_video", run_name="__main__")
    else:
        getattr(importlib.import_module(f"rl_zoo3.{command}"), command)()


if __name__ == "__main__":
    main()

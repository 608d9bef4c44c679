"""Optuna search spaces for rl_zoo3's ``-optimize``, one sampler and one converter per zoo key.

rl_zoo3 2.9 calls ``sampler(trial, n_actions, n_envs, additional_args)`` and updates the config's
hyperparameters with the returned dict, so a sampled ``policy_kwargs`` replaces the config's
``policy_kwargs`` during the search (as for the zoo's own samplers and ``net_arch``). The converter
maps a finished trial's raw ``trial.params`` back to constructor arguments; the zoo uses it to
train from a stored trial (``--storage ... --study-name ... --trial-id N``).
"""

from collections.abc import Callable
from typing import Any

import optuna


def _sample_loop_params(trial: optuna.Trial, centres_name: str) -> dict[str, Any]:
    """The search space every controller shares: bandwidth scale, σ and its decay, episodes per
    iteration, the centre budget (suggested as ``centres_name``, returned as ``max_centres``), the
    step-size mode and the ESS floor of the importance line search (``min_ess_fraction``, which the
    tuning of the zoo configs found decisive).

    :param trial: the Optuna trial
    :param centres_name: the trial's parameter name of the centre budget
    """
    return {
        "bandwidth_scale": trial.suggest_float("bandwidth_scale", 0.25, 4.0, log=True),
        "sigma_init": trial.suggest_float("sigma_init", 0.05, 3.0, log=True),
        "one_minus_sigma_decay": trial.suggest_float("one_minus_sigma_decay", 1e-3, 0.2, log=True),
        "n_episodes": trial.suggest_categorical("n_episodes", [2, 5, 10, 20, 40]),
        "max_centres": trial.suggest_categorical(centres_name, [10, 20, 50, 100, 200]),
        "step_size": trial.suggest_categorical("step_size", ["importance", "line_search"]),
        "min_ess_fraction": trial.suggest_float("min_ess_fraction", 0.2, 0.8),
    }


def convert_rkhs_ac_params(sampled: dict[str, Any]) -> dict[str, Any]:
    """Turn raw sampled values into RKHSActorCritic keyword arguments.

    :param sampled: the values named as in :func:`sample_rkhs_ac_params` (``trial.params``)
    """
    return {
        "policy_kwargs": {
            "bandwidth_scale": float(sampled["bandwidth_scale"]),
            "sigma_init": float(sampled["sigma_init"]),
        },
        "sigma_decay": 1.0 - float(sampled["one_minus_sigma_decay"]),
        "n_episodes": int(sampled["n_episodes"]),
        "max_centres": int(sampled["max_centres"]),
        "tolerance": float(sampled["tolerance"]),
        "step_size": str(sampled["step_size"]),
        "min_ess_fraction": float(sampled["min_ess_fraction"]),
    }


def sample_rkhs_ac_params(
    trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict[str, Any]
) -> dict[str, Any]:
    """Sample RKHSActorCritic hyperparameters: bandwidth scale, σ and its decay, episodes per
    iteration, centre budget and KMP tolerance, the step-size mode and the ESS floor of the importance
    line search (``min_ess_fraction``).

    :param trial: the Optuna trial
    :param n_actions: action dimension (unused; part of rl_zoo3's sampler signature)
    :param n_envs: number of training envs (unused: ``n_episodes`` is rounded up to a multiple of it)
    :param additional_args: rl_zoo3's extra arguments (unused; they concern HER replay buffers)
    :return: keyword arguments for the constructor
    """
    sampled = _sample_loop_params(trial, "max_centres")
    sampled["tolerance"] = trial.suggest_float("tolerance", 1e-6, 1e-2, log=True)
    trial.set_user_attr("sigma_decay", 1.0 - sampled["one_minus_sigma_decay"])
    return convert_rkhs_ac_params(sampled)


def convert_parametric_params(sampled: dict[str, Any]) -> dict[str, Any]:
    """Turn raw sampled values into ParametricActorCritic (Para, Nat, ParaC) keyword arguments.

    The search space is RKHSActorCritic's with the fixed centre count ``n_centres`` (a policy
    option, in ``policy_kwargs``) in place of the centre budget ``max_centres`` and no KMP
    tolerance (the parametric mean is not sparsified).

    :param sampled: the values named as in :func:`sample_rkhs_ac_params` (``trial.params``)
    """
    kwargs = convert_rkhs_ac_params({**sampled, "tolerance": 0.0})
    kwargs["policy_kwargs"]["n_centres"] = kwargs.pop("max_centres")
    del kwargs["tolerance"]
    return kwargs


def sample_parametric_params(
    trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict[str, Any]
) -> dict[str, Any]:
    """Sample Para/Nat/ParaC hyperparameters: the space of :func:`sample_rkhs_ac_params` with
    ``n_centres`` for the centre count and no tolerance.

    :param trial: the Optuna trial
    :param n_actions: action dimension (unused)
    :param n_envs: number of training envs (unused)
    :param additional_args: rl_zoo3's extra arguments (unused)
    """
    return convert_parametric_params(_sample_loop_params(trial, "n_centres"))


def _convert_parametric_trial(params: dict[str, Any]) -> dict[str, Any]:
    """Converter for stored trials, whose centre count is named ``n_centres``."""
    return convert_parametric_params({**params, "max_centres": params["n_centres"]})


#: zoo key -> (sampler, converter); comparators add one line each
SAMPLERS: dict[str, tuple[Callable[..., dict[str, Any]], Callable[[dict[str, Any]], dict[str, Any]]]] = {
    "rkhs_ac": (sample_rkhs_ac_params, convert_rkhs_ac_params),
    "para": (sample_parametric_params, _convert_parametric_trial),
    "nat": (sample_parametric_params, _convert_parametric_trial),
    "parac": (sample_parametric_params, _convert_parametric_trial),
    "rkhs1": (sample_rkhs_ac_params, convert_rkhs_ac_params),
}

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


def extending_entry_policy_kwargs(sampled: dict[str, Any], entry_policy_kwargs: dict[str, Any]) -> dict[str, Any]:
    """``sampled`` with its ``policy_kwargs`` laid over the tuned entry's instead of replacing them.

    A search tunes an entry: the entry's policy options that the space does not sample
    (``linear=False``, a per-dimension ``bandwidth``) stay, and sampled keys win over the entry's.

    :param sampled: constructor keyword arguments from a sampler
    :param entry_policy_kwargs: the entry's ``policy_kwargs``
    :return: ``sampled``, unchanged when it samples no ``policy_kwargs``
    """
    if "policy_kwargs" not in sampled:
        return sampled
    return {**sampled, "policy_kwargs": {**entry_policy_kwargs, **sampled["policy_kwargs"]}}


def _sample_loop_params(trial: optuna.Trial, centres_name: str) -> dict[str, Any]:
    """The search space of the paper's Algorithm 1 loop, which every comparator shares: bandwidth
    scale, σ and its decay, episodes per iteration, the centre budget (suggested as
    ``centres_name``, returned as ``max_centres``), the step-size mode and the ESS floor of the
    importance line search (``min_ess_fraction``, which the tuning of the paper configs found decisive).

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


def convert_loop_params(sampled: dict[str, Any]) -> dict[str, Any]:
    """Turn raw values of the Algorithm 1 space (:func:`_sample_loop_params`, plus ``tolerance``)
    into keyword arguments of a controller that runs the paper's loop (RKHS2, RKHS1).

    :param sampled: the values named as in :func:`_sample_loop_params` (``trial.params``)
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


def sample_loop_params(
    trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict[str, Any]
) -> dict[str, Any]:
    """Sample the Algorithm 1 loop's hyperparameters (RKHS2's and RKHS1's search): bandwidth scale, σ and its
    decay, episodes per iteration, centre budget and KMP tolerance, the step-size mode and the
    ESS floor of the importance line search.

    :param trial: the Optuna trial
    :param n_actions: action dimension (unused; part of rl_zoo3's sampler signature)
    :param n_envs: number of training envs (unused: ``n_episodes`` is rounded up to a multiple of it)
    :param additional_args: rl_zoo3's extra arguments (unused; they concern HER replay buffers)
    :return: keyword arguments for the constructor
    """
    sampled = _sample_loop_params(trial, "max_centres")
    sampled["tolerance"] = trial.suggest_float("tolerance", 1e-6, 1e-2, log=True)
    trial.set_user_attr("sigma_decay", 1.0 - sampled["one_minus_sigma_decay"])
    return convert_loop_params(sampled)


def convert_rkhs_ac_params(sampled: dict[str, Any]) -> dict[str, Any]:
    """Turn raw sampled values into RKHSActorCritic keyword arguments (its default trust-region learner).

    :param sampled: the values named as in :func:`sample_rkhs_ac_params` (``trial.params``)
    """
    return {
        "policy_kwargs": {
            "bandwidth_scale": float(sampled["bandwidth_scale"]),
            "sigma_init": float(sampled["sigma_init"]),
        },
        "n_episodes": None,  # batches of n_steps env steps, whatever the config entry being tuned says
        "gamma": 1.0 - float(sampled["one_minus_gamma"]),
        "gae_lambda": float(sampled["gae_lambda"]),
        "n_steps": int(sampled["n_steps"]),
        "n_epochs": int(sampled["n_epochs"]),
        "step_kl": float(sampled["step_kl"]),
        "target_kl": float(sampled["target_kl"]),
        "sigma_lr": float(sampled["sigma_lr"]),
        "max_centres": int(sampled["max_centres"]),
        **({"value_batches": int(sampled["value_batches"])} if "value_batches" in sampled else {}),
        **({"advantage_scale": str(sampled["advantage_scale"])} if "advantage_scale" in sampled else {}),
    }


def sample_rkhs_ac_params(
    trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict[str, Any]
) -> dict[str, Any]:
    """Sample the hyperparameters of RKHSActorCritic's trust-region learner: γ, GAE's λ, the batch
    (env steps per env), the epochs per batch, the KL of each natural step and of the trust
    region, σ₀ and the step on log σ, the bandwidth scale, the centre budget and how many batches the
    value function is fitted on. The ranges are
    centred on the constructor's defaults, which were chosen on a continuous-control suite.

    :param trial: the Optuna trial
    :param n_actions: action dimension (unused; part of rl_zoo3's sampler signature)
    :param n_envs: number of training envs (unused: a batch is ``n_steps`` steps per env)
    :param additional_args: rl_zoo3's extra arguments (unused; they concern HER replay buffers)
    :return: keyword arguments for the constructor
    """
    sampled: dict[str, Any] = {
        "one_minus_gamma": trial.suggest_float("one_minus_gamma", 0.002, 0.1, log=True),
        "gae_lambda": trial.suggest_categorical("gae_lambda", [0.8, 0.9, 0.95, 0.98, 1.0]),
        "n_steps": trial.suggest_categorical("n_steps", [128, 256, 512, 1024, 2048]),
        "n_epochs": trial.suggest_categorical("n_epochs", [5, 10, 20]),
        "step_kl": trial.suggest_float("step_kl", 1e-3, 2e-2, log=True),
        "target_kl": trial.suggest_float("target_kl", 5e-3, 0.1, log=True),
        "sigma_init": trial.suggest_float("sigma_init", 0.1, 2.0, log=True),
        "sigma_lr": trial.suggest_float("sigma_lr", 0.02, 1.0, log=True),
        "bandwidth_scale": trial.suggest_float("bandwidth_scale", 0.25, 4.0, log=True),
        "max_centres": trial.suggest_categorical("max_centres", [100, 200, 400, 800]),
        "value_batches": trial.suggest_categorical("value_batches", [1, 2, 4]),
        "advantage_scale": trial.suggest_categorical("advantage_scale", ["batch", "running"]),
    }
    trial.set_user_attr("gamma", 1.0 - sampled["one_minus_gamma"])
    return convert_rkhs_ac_params(sampled)


def convert_parametric_params(sampled: dict[str, Any]) -> dict[str, Any]:
    """Turn raw sampled values into ParametricActorCritic (Para, Nat, ParaC) keyword arguments.

    The search space is the Algorithm 1 loop's (:func:`sample_loop_params`) with the fixed centre
    count ``n_centres`` (a policy option, in ``policy_kwargs``) in place of the centre budget
    ``max_centres`` and no KMP tolerance (the parametric mean is not sparsified).

    :param sampled: the values named as in :func:`sample_loop_params` (``trial.params``)
    """
    kwargs = convert_loop_params({**sampled, "tolerance": 0.0})
    kwargs["policy_kwargs"]["n_centres"] = kwargs.pop("max_centres")
    del kwargs["tolerance"]
    return kwargs


def sample_parametric_params(
    trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict[str, Any]
) -> dict[str, Any]:
    """Sample Para/Nat/ParaC hyperparameters: the space of :func:`sample_loop_params` with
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


def convert_rkhs_sac_params(sampled: dict[str, Any]) -> dict[str, Any]:
    """Turn raw sampled values into RKHSSAC keyword arguments.

    A sampled ``random_steps`` at most ``learning_starts`` becomes 0: the warm-up's actions are
    uniformly random already, so such a value would change nothing (and RKHSSAC warns about it).
    Likewise a sampled ``early_steps`` at most ``learning_starts`` becomes 0 with
    ``early_learning_rate`` None: no update is made in those steps. A trial of a study from before
    these values were sampled gets 0 for both steps counts.

    :param sampled: the values named as in :func:`sample_rkhs_sac_params` (``trial.params``)
    """
    learning_starts = int(sampled["learning_starts"])
    random_steps = int(sampled.get("random_steps", 0))
    early_steps = int(sampled.get("early_steps", 0))
    early = early_steps > learning_starts
    return {
        "policy_kwargs": {
            "bandwidth_scale": float(sampled["bandwidth_scale"]),
            "sigma_init": float(sampled["sigma_init"]),
            "state_dependent_std": bool(sampled["state_dependent_std"]),
        },
        "gamma": 1.0 - float(sampled["one_minus_gamma"]),
        "learning_rate": float(sampled["learning_rate"]),
        "early_learning_rate": float(sampled["early_learning_rate"]) if early else None,
        "early_steps": early_steps if early else 0,
        "actor_lr": float(sampled["actor_lr"]),
        "max_centres": int(sampled["max_centres"]),
        "centre_interval": int(sampled["centre_interval"]),
        "batch_size": int(sampled["batch_size"]),
        "learning_starts": learning_starts,
        "random_steps": random_steps if random_steps > learning_starts else 0,
        "refresh_interval": int(sampled["refresh_interval"]),
    }


def sample_rkhs_sac_params(
    trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict[str, Any]
) -> dict[str, Any]:
    """Sample RKHSSAC's hyperparameters: γ, the critics' and the actor's steps, the critics' step in
    the first env steps and for how many (``early_learning_rate``, ``early_steps``), the dictionary's budget
    and growth, the minibatch, the random warm-up, the random actions beyond it (``random_steps``,
    while the learners already train), the bandwidth scale, the initial σ, whether σ depends on the
    state and how often the actor is refreshed (0: never).

    :param trial: the Optuna trial
    :param n_actions: action dimension (unused; part of rl_zoo3's sampler signature)
    :param n_envs: number of training envs (unused)
    :param additional_args: rl_zoo3's extra arguments (unused; they concern HER replay buffers)
    :return: keyword arguments for the constructor
    """
    sampled = {
        "one_minus_gamma": trial.suggest_float("one_minus_gamma", 0.002, 0.1, log=True),
        "learning_rate": trial.suggest_float("learning_rate", 1e-4, 3e-3, log=True),
        "actor_lr": trial.suggest_float("actor_lr", 3e-4, 3e-2, log=True),
        "max_centres": trial.suggest_categorical("max_centres", [100, 250, 500, 1000]),
        "centre_interval": trial.suggest_categorical("centre_interval", [1, 5, 20, 100]),
        "batch_size": trial.suggest_categorical("batch_size", [64, 128, 256, 512]),
        "learning_starts": trial.suggest_categorical("learning_starts", [100, 1000, 5000]),
        "random_steps": trial.suggest_categorical("random_steps", [0, 2000, 5000, 10000]),
        "bandwidth_scale": trial.suggest_float("bandwidth_scale", 0.25, 4.0, log=True),
        "sigma_init": trial.suggest_float("sigma_init", 0.1, 2.0, log=True),
        "state_dependent_std": trial.suggest_categorical("state_dependent_std", [False, True]),
        "refresh_interval": trial.suggest_categorical("refresh_interval", [0, 5000, 20000]),
        # last, so that the values above are drawn as in the studies made before these two were sampled
        "early_learning_rate": trial.suggest_float("early_learning_rate", 3e-4, 3e-3, log=True),
        "early_steps": trial.suggest_categorical("early_steps", [0, 10000, 20000, 40000]),
    }
    trial.set_user_attr("gamma", 1.0 - sampled["one_minus_gamma"])
    return convert_rkhs_sac_params(sampled)


#: zoo key -> (sampler, converter); comparators add one line each
SAMPLERS: dict[str, tuple[Callable[..., dict[str, Any]], Callable[[dict[str, Any]], dict[str, Any]]]] = {
    "rkhs_ac": (sample_rkhs_ac_params, convert_rkhs_ac_params),
    "rkhs2": (sample_loop_params, convert_loop_params),
    "rkhs_sac": (sample_rkhs_sac_params, convert_rkhs_sac_params),
    "para": (sample_parametric_params, _convert_parametric_trial),
    "nat": (sample_parametric_params, _convert_parametric_trial),
    "parac": (sample_parametric_params, _convert_parametric_trial),
    "rkhs1": (sample_loop_params, convert_loop_params),
}

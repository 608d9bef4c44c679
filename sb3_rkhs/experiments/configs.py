"""Names, config entries and model construction for the sweep runner.

A run trains one config entry with a fixed seed and env-step budget. The entry is read as rl_zoo3
reads it (``yaml.safe_load``; ``n_timesteps``, ``n_envs``, ``normalize``, ``env_kwargs``,
``env_wrapper``, ``callback`` and the schedule strings handled by rl_zoo3's own helpers), except
that the Python-expression strings (``policy_kwargs``, a ``normalize`` dict, ...) are parsed by
:func:`parse_python_kwargs`, which accepts only a ``dict(...)`` call or a dict display of literal
values (plus ``nn.<Name>`` torch modules), instead of the zoo's bare ``eval``.

Each algorithm runs with one of three config sets (:data:`CONFIG_SETS`), chosen per algorithm on
the command line as ``algo:set``:

- ``zoo``: the tuned entries of ``zoo_configs/<algo>.yml``;
- ``paper``: the paper's Algorithm 1 settings, ``zoo_configs/paper/<algo>.yml``;
- ``defaults``: the constructor's defaults (only the policy, the env and the seed).

Where a set's file has no entry for the env (:func:`resolve_config`): the package's comparators
take the reference entry of the same set (:data:`BUDGET_ALGOS`: ``rkhs2``'s in the paper set,
``rkhs_ac``'s otherwise) with the comparator's policy and centre budget (the paper's fairness: the
same kernel, budget, episodes and line search); PPO and SAC take rl_zoo3's
tuned entry for the env or for the most similar task (:data:`ZOO_SIMILAR_TASK`), else SB3's
defaults.

Every algorithm gets the same env-step budget on an env: ``--timesteps`` or the reference entry's
``n_timesteps`` in the set's folder (the ``zoo`` folder for the ``defaults`` set).
"""

import ast
import copy
import inspect
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml
from stable_baselines3.common.base_class import BaseAlgorithm

#: short name -> Gymnasium id of the paper's four tasks
ENVS: dict[str, str] = {
    "toy": "rkhs/Toy-v0",
    "mountaincar": "rkhs/MountainCar-v0",
    "pendulum": "rkhs/PendulumSwingup-v0",
    "quadcopter": "rkhs/Quadcopter-v0",
}

#: the paper's five controllers, in its order (RKHS2 is its Algorithm 1, PaperRKHSActorCritic)
PAPER_CONTROLLERS: tuple[str, ...] = ("rkhs2", "para", "nat", "parac", "rkhs1")

#: every controller of the package: the default learner (RKHSActorCritic) and the paper's five
CONTROLLERS: tuple[str, ...] = ("rkhs_ac", *PAPER_CONTROLLERS)

#: SB3 algorithms raced against the controllers
BASELINES: tuple[str, ...] = ("ppo", "sac")

#: the package's off-policy kernel learner (its configs are its own: it takes no comparator's entry)
OFF_POLICY: tuple[str, ...] = ("rkhs_sac",)

#: every algorithm key the runner knows
ALL_ALGOS: tuple[str, ...] = CONTROLLERS + OFF_POLICY + BASELINES

#: where each controller's centre budget lives (Figure 5 sweeps it): the RKHS methods' KMP budget
#: ``max_centres`` is a constructor argument, the parametric controllers' number of centres
#: ``n_centres`` a policy option (in ``policy_kwargs``)
CENTRE_PARAMETER: dict[str, str] = {
    "rkhs_ac": "max_centres",
    "rkhs2": "max_centres",
    "rkhs1": "max_centres",
    "para": "policy_kwargs.n_centres",
    "nat": "policy_kwargs.n_centres",
    "parac": "policy_kwargs.n_centres",
}

#: the config sets (see the module docstring)
CONFIG_SETS: tuple[str, ...] = ("zoo", "paper", "defaults")

#: the subfolder of the config folder that holds each set's YAML files (None: no files)
CONFIG_SET_FOLDERS: dict[str, str | None] = {"zoo": ".", "paper": "paper", "defaults": None}

#: env -> rl_zoo3 hyperparameter entry of the most similar task, used for PPO and SAC when rl_zoo3
#: has no entry for the env itself (the MuJoCo v5 tasks' entries are for older versions of the same task)
ZOO_SIMILAR_TASK: dict[str, str] = {
    "rkhs/MountainCar-v0": "MountainCarContinuous-v0",
    "rkhs/PendulumSwingup-v0": "Pendulum-v1",
    "InvertedDoublePendulum-v5": "InvertedDoublePendulum-v2",
    "InvertedPendulum-v5": "InvertedPendulum-v2",
    "Reacher-v5": "Reacher-v2",
    "Swimmer-v5": "Swimmer-v4",
}

#: the reference algorithm of each config set: its entry sets each env's env-step budget, and the
#: comparators without an entry of their own take its entry (the paper's set: the paper's learner)
BUDGET_ALGOS: dict[str, str] = {"zoo": "rkhs_ac", "defaults": "rkhs_ac", "paper": "rkhs2"}

#: the keys of a zoo entry that configure the run, not the algorithm's constructor
ZOO_KEYS = ("n_timesteps", "n_envs", "env_kwargs", "normalize", "env_wrapper", "callback", "monitor_kwargs", "policy")

#: zoo keys the runner does not support (it raises instead of silently ignoring them)
UNSUPPORTED_KEYS = ("frame_stack", "vec_env_wrapper", "noise_type", "noise_std", "replay_buffer_class")


def default_config_dir() -> Path:
    """The package's zoo configs: ``sb3_rkhs/zoo_configs`` installed, the repository's ``zoo_configs``
    folder (beside the package) in a source tree or an editable install, else ``./zoo_configs``."""
    package = Path(__file__).resolve().parents[1]
    for candidate in (package / "zoo_configs", package.parent / "zoo_configs"):
        if candidate.is_dir():
            return candidate
    return Path("zoo_configs")


def display_path(path: Path) -> str:
    """``path`` relative to the working directory when it is below it, else as it is.

    :param path: a file
    """
    try:
        return str(Path(path).resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def resolve_env(name: str) -> str:
    """Gymnasium id of a short name (``toy``) or of any registered id (``rkhs/Toy-v0``, ``Pendulum-v1``).

    :param name: the name given on the command line
    """
    if name in ENVS:
        return ENVS[name]
    if name in gym.registry:
        return name
    valid = ", ".join(f"{short} ({env_id})" for short, env_id in ENVS.items())
    raise ValueError(f"unknown env {name!r}: neither a short name ({valid}) nor a registered Gymnasium id")


def short_name(env_id: str) -> str:
    """Short name of an env id (the id itself, made path-safe, if it is not one of the four).

    :param env_id: Gymnasium id
    """
    for short, full in ENVS.items():
        if full == env_id:
            return short
    return env_id.replace("/", "_")


def algorithm_classes() -> dict[str, type[BaseAlgorithm]]:
    """Every algorithm available now: ``sb3_rkhs.ALGOS`` plus SB3's PPO and SAC."""
    from stable_baselines3 import PPO, SAC

    import sb3_rkhs

    return {**sb3_rkhs.ALGOS, "ppo": PPO, "sac": SAC}


def algorithm_class(algo: str) -> type[BaseAlgorithm]:
    """The class of an algorithm key.

    :param algo: a key of :func:`algorithm_classes`
    """
    available = algorithm_classes()
    if algo not in available:
        raise ValueError(f"unknown algorithm {algo!r}; available: {', '.join(available)}")
    return available[algo]


def parse_algo_spec(text: str, default_set: str) -> tuple[str, str]:
    """``(algo, config set)`` of a command-line spec ``algo`` or ``algo:set``.

    :param text: the spec, e.g. ``rkhs_ac`` or ``ppo:defaults``
    :param default_set: the set of a spec without one
    """
    algo, _, config_set = text.partition(":")
    config_set = config_set or default_set
    if config_set not in CONFIG_SETS:
        raise ValueError(f"unknown config set {config_set!r} in {text!r}; valid: {', '.join(CONFIG_SETS)}")
    return algo, config_set


def run_label(algo: str, config_set: str) -> str:
    """The name of an (algorithm, config set) in result paths and tables: ``algo`` for the zoo set,
    else ``algo-set`` (``rkhs_ac-defaults``, ``para-paper``).

    :param algo: algorithm key
    :param config_set: one of :data:`CONFIG_SETS`
    """
    return algo if config_set == "zoo" else f"{algo}-{config_set}"


def resolve_algos(specs: list[str], default_set: str = "zoo") -> tuple[list[tuple[str, str]], list[str]]:
    """Check algorithm specs (``algo`` or ``algo:set``); split off the paper's controllers that
    ``sb3_rkhs.ALGOS`` lacks.

    :param specs: algorithm specs (repeats are dropped)
    :param default_set: the config set of a spec without one
    :return: the available (algo, set) pairs, and one message per skipped spec
    """
    pairs = list(dict.fromkeys(parse_algo_spec(spec, default_set) for spec in specs))
    available = algorithm_classes()
    unknown = [algo for algo, _ in pairs if algo not in ALL_ALGOS and algo not in available]
    if unknown:
        raise ValueError(f"unknown algorithm(s) {unknown}; valid: {', '.join(dict.fromkeys([*ALL_ALGOS, *available]))}")
    keep = [pair for pair in pairs if pair[0] in available]
    skipped = [f"skipping {algo}: not in sb3_rkhs.ALGOS yet" for algo, _ in pairs if algo not in available]
    return keep, skipped


def parse_python_kwargs(text: str) -> dict[str, Any]:
    """Parse a zoo Python-expression string such as ``"dict(net_arch=[64, 64], log_std_init=-3)"``.

    Accepted: a ``dict(key=value, ...)`` call or a ``{...}`` display whose values are Python
    literals (numbers, strings, booleans, None, lists, tuples, dicts), nested ``dict(...)`` calls
    of such values, or ``nn.<Name>`` /
    ``th.nn.<Name>`` / ``torch.nn.<Name>`` (a torch module class, e.g. an activation). Nothing is
    evaluated: anything else raises a ValueError.

    :param text: the expression
    """
    try:
        tree = ast.parse(text.strip(), mode="eval").body
    except SyntaxError as exc:
        raise ValueError(f"cannot parse {text!r}: {exc.msg}") from exc
    if isinstance(tree, (ast.Call, ast.Dict)):
        value = _literal(tree, text)
        if isinstance(value, dict) and all(isinstance(key, str) for key in value):
            return value
    raise ValueError(f"expected dict(key=value, ...) or a dict of literals with string keys, got {text!r}")


def _literal(node: ast.expr, text: str) -> Any:
    """Value of a literal node, a ``dict(key=value, ...)`` call of such values, or the torch.nn
    class an ``nn.<Name>`` attribute names."""
    if isinstance(node, ast.Call):
        if not (isinstance(node.func, ast.Name) and node.func.id == "dict" and not node.args):
            raise ValueError(f"{text!r}: {ast.unparse(node)} is a call; only dict(key=value, ...) is accepted")
        if any(keyword.arg is None for keyword in node.keywords):
            raise ValueError(f"{text!r}: ** unpacking is not supported")
        return {keyword.arg: _literal(keyword.value, text) for keyword in node.keywords}
    if isinstance(node, ast.Attribute):
        dotted = ast.unparse(node)
        prefix, _, name = dotted.rpartition(".")
        if prefix in ("nn", "th.nn", "torch.nn"):
            import torch.nn

            module = getattr(torch.nn, name, None)
            if isinstance(module, type):
                return module
        raise ValueError(f"{text!r}: {dotted} is neither a literal nor a torch.nn class")
    if isinstance(node, (ast.List, ast.Tuple)):
        items = [_literal(item, text) for item in node.elts]
        return items if isinstance(node, ast.List) else tuple(items)
    if isinstance(node, ast.Dict):
        keys = [key for key in node.keys if key is not None]
        if len(keys) != len(node.keys):
            raise ValueError(f"{text!r}: ** unpacking is not supported")
        return {_literal(key, text): _literal(value, text) for key, value in zip(keys, node.values, strict=True)}
    try:
        return ast.literal_eval(node)
    except ValueError as exc:
        raise ValueError(f"{text!r}: {ast.unparse(node)} is not a literal") from exc


def load_entries(path: Path) -> dict[str, dict[str, Any]]:
    """The entries of a zoo YAML file (env id -> hyperparameters), ``{}`` when the file does not exist.

    :param path: the YAML file
    """
    if not path.is_file():
        return {}
    with open(path) as f:
        entries = yaml.safe_load(f) or {}
    if not isinstance(entries, dict):
        raise ValueError(f"{path}: expected a mapping of env ids to hyperparameters")
    return entries


@dataclass(frozen=True)
class RunConfig:
    """The hyperparameters of one algorithm on one env, and where they came from.

    :param algo: algorithm key
    :param env_id: Gymnasium id
    :param hyperparams: the config entry (``n_timesteps`` set to the budget), as plain YAML values
    :param source: a human-readable origin of ``hyperparams``
    """

    algo: str
    env_id: str
    hyperparams: dict[str, Any]
    source: str


def set_folder(config_dir: Path, config_set: str) -> Path | None:
    """The folder of a config set's YAML files (None for the ``defaults`` set, which has none).

    :param config_dir: the config folder (``zoo_configs``)
    :param config_set: one of :data:`CONFIG_SETS`
    """
    folder = CONFIG_SET_FOLDERS[config_set]
    return None if folder is None else Path(config_dir) / folder


def env_budget(env_id: str, config_dir: Path, config_set: str = "zoo") -> int:
    """The env-step budget of an env: the ``n_timesteps`` of the set's reference entry
    (:data:`BUDGET_ALGOS`) in the set's folder (the ``zoo`` folder for the ``defaults`` set).

    :param env_id: Gymnasium id
    :param config_dir: the config folder
    :param config_set: one of :data:`CONFIG_SETS`
    """
    folder = set_folder(config_dir, config_set) or set_folder(config_dir, "zoo")
    assert folder is not None
    path = folder / f"{BUDGET_ALGOS[config_set]}.yml"
    entries = load_entries(path)
    if env_id not in entries:
        raise ValueError(f"{path} has no entry for {env_id} to take the env-step budget from; pass --timesteps")
    return int(float(entries[env_id]["n_timesteps"]))


def with_centre_budget(algo: str, hyperparams: dict[str, Any], budget: int) -> dict[str, Any]:
    """``hyperparams`` with the controller's centre budget set to ``budget`` where it lives
    (:data:`CENTRE_PARAMETER`): a constructor argument, or a key of ``policy_kwargs``.

    :param algo: a controller key
    :param hyperparams: a config entry (not changed)
    :param budget: the centre budget
    """
    hyperparams = copy.deepcopy(hyperparams)
    key = CENTRE_PARAMETER[algo]
    if key.startswith("policy_kwargs."):
        policy_kwargs = _as_kwargs(hyperparams.get("policy_kwargs") or {})
        policy_kwargs[key.split(".", 1)[1]] = int(budget)
        hyperparams["policy_kwargs"] = policy_kwargs
    else:
        hyperparams[key] = int(budget)
    return hyperparams


def resolve_config(
    algo: str,
    env_id: str,
    config_dir: Path,
    timesteps: int | None = None,
    overrides: dict[str, Any] | None = None,
    config_set: str = "zoo",
) -> RunConfig:
    """The config entry of ``algo`` on ``env_id`` in a config set (see the module docstring for the
    order of sources).

    :param algo: algorithm key
    :param env_id: Gymnasium id
    :param config_dir: the config folder (``zoo_configs``)
    :param timesteps: env-step budget (None: the env's budget, :func:`env_budget`)
    :param overrides: hyperparameters replacing the entry's
    :param config_set: one of :data:`CONFIG_SETS`
    """
    if config_set not in CONFIG_SETS:
        raise ValueError(f"unknown config set {config_set!r}; valid: {', '.join(CONFIG_SETS)}")
    budget = int(timesteps) if timesteps is not None else env_budget(env_id, config_dir, config_set)
    folder = set_folder(config_dir, config_set)
    if folder is None:
        cls = algorithm_class(algo)
        policy = "MlpPolicy" if "MlpPolicy" in cls.policy_aliases else next(iter(cls.policy_aliases))
        hyperparams: dict[str, Any] = {"policy": policy}
        source = f"{cls.__name__}'s constructor defaults"
    else:
        hyperparams, source = _set_entry(algo, env_id, folder, config_set)
    hyperparams["n_timesteps"] = budget
    if overrides:
        hyperparams.update(overrides)
        source += f", overriding {overrides}"
    return RunConfig(algo, env_id, hyperparams, source)


def _set_entry(algo: str, env_id: str, folder: Path, config_set: str) -> tuple[dict[str, Any], str]:
    """An algorithm's entry for an env from a set's folder, with the fallbacks of the module docstring."""
    own_path = folder / f"{algo}.yml"
    own = load_entries(own_path)
    if env_id in own:
        return copy.deepcopy(own[env_id]), f"{display_path(own_path)}[{env_id}]"
    if algo in OFF_POLICY:
        cls = algorithm_class(algo)
        return {"policy": next(iter(cls.policy_aliases))}, f"{cls.__name__}'s defaults (no {own_path.name} entry)"
    if algo not in CONTROLLERS:
        return _zoo_baseline_entry(algo, env_id)
    reference_path = folder / f"{BUDGET_ALGOS[config_set]}.yml"
    reference = load_entries(reference_path)
    if env_id not in reference:
        raise ValueError(
            f"no {config_set} config for {algo} on {env_id}: neither {own_path} nor {reference_path} has an entry"
        )
    hyperparams = copy.deepcopy(reference[env_id])
    cls = algorithm_class(algo)
    policy_name, policy_class = next(iter(cls.policy_aliases.items()))
    hyperparams["policy"] = policy_name
    budget = hyperparams.pop("max_centres", None)
    # the options that the comparator (or its policy) does not have: RKHSPolicy's linear part, ...
    dropped = sorted(key for key in hyperparams if key not in ZOO_KEYS and key not in inspect.signature(cls).parameters)
    if "policy_kwargs" in hyperparams:
        policy_kwargs = _as_kwargs(hyperparams["policy_kwargs"])
        accepted = inspect.signature(policy_class).parameters
        dropped += sorted(f"policy_kwargs.{key}" for key in policy_kwargs if key not in accepted)
        hyperparams["policy_kwargs"] = {key: value for key, value in policy_kwargs.items() if key in accepted}
    for key in dropped:
        hyperparams.pop(key, None)
    if budget is not None:
        hyperparams = with_centre_budget(algo, hyperparams, budget)
    source = f"{display_path(reference_path)}[{env_id}] with policy {policy_name} (no {own_path.name} entry)"
    return hyperparams, source + (f", without {dropped}" if dropped else "")


def _zoo_baseline_entry(algo: str, env_id: str) -> tuple[dict[str, Any], str]:
    """rl_zoo3's own entry for the env or for the most similar task, else SB3's defaults (``MlpPolicy``)."""
    import rl_zoo3

    path = Path(rl_zoo3.__file__).parent / "hyperparams" / f"{algo}.yml"
    entries = load_entries(path)
    if env_id in entries:
        return copy.deepcopy(entries[env_id]), f"rl_zoo3 hyperparams/{algo}.yml[{env_id}]"
    similar = ZOO_SIMILAR_TASK.get(env_id)
    if similar is not None and similar in entries:
        return copy.deepcopy(entries[similar]), f"rl_zoo3 hyperparams/{algo}.yml[{similar}] (tuned for a similar task)"
    return {"policy": "MlpPolicy"}, "SB3 defaults (rl_zoo3 has no similar task)"


@dataclass
class BuiltModel:
    """A model ready to learn and what its evaluation env needs.

    :param model: the constructed model (its training env attached)
    :param n_timesteps: env-step budget
    :param env_kwargs: keyword arguments of the env
    :param wrapper: the entry's ``env_wrapper`` (None: none)
    :param callbacks: the entry's ``callback`` instances
    """

    model: BaseAlgorithm
    n_timesteps: int
    env_kwargs: dict[str, Any]
    wrapper: Callable[[gym.Env], gym.Env] | None
    callbacks: list[Any]


def build_model(config: RunConfig, seed: int) -> BuiltModel:
    """Construct the model of a config entry with a fixed seed, as rl_zoo3's ExperimentManager would.

    :param config: the entry
    :param seed: seed of the model and of the training envs
    """
    from rl_zoo3.exp_manager import ExperimentManager
    from rl_zoo3.utils import get_callback_list, get_class_by_name, get_wrapper_class
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    hyperparams = copy.deepcopy(config.hyperparams)
    unsupported = sorted(set(UNSUPPORTED_KEYS) & set(hyperparams))
    if unsupported:
        raise ValueError(f"{config.source}: the sweep runner does not support the zoo keys {unsupported}")
    if "n_timesteps" not in hyperparams:
        raise ValueError(f"{config.source}: n_timesteps is required")
    n_timesteps = int(float(hyperparams.pop("n_timesteps")))
    n_envs = int(hyperparams.pop("n_envs", 1))
    env_kwargs = _as_kwargs(hyperparams.pop("env_kwargs", None) or {})
    normalize = hyperparams.pop("normalize", False)
    hyperparams.pop("monitor_kwargs", None)  # the runner records its own curves
    wrapper = get_wrapper_class(hyperparams)
    hyperparams.pop("env_wrapper", None)
    callbacks = get_callback_list(hyperparams)
    hyperparams.pop("callback", None)
    hyperparams = ExperimentManager._preprocess_schedules(hyperparams)
    if isinstance(hyperparams.get("train_freq"), list):
        hyperparams["train_freq"] = tuple(hyperparams["train_freq"])
    for key in ("policy_kwargs", "replay_buffer_kwargs"):
        if key in hyperparams:
            hyperparams[key] = _as_kwargs(hyperparams[key])
    if isinstance(hyperparams.get("policy"), str) and "." in hyperparams["policy"]:
        hyperparams["policy"] = get_class_by_name(hyperparams["policy"])

    env = make_vec_env(config.env_id, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs, wrapper_class=wrapper)
    if normalize:
        normalize_kwargs = {} if normalize is True else _as_kwargs(normalize)
        if "gamma" in hyperparams:
            normalize_kwargs["gamma"] = hyperparams["gamma"]
        env = VecNormalize(env, **normalize_kwargs)
    cls = algorithm_class(config.algo)
    model = cls(env=env, seed=seed, verbose=0, device="cpu", **hyperparams)
    return BuiltModel(model, n_timesteps, env_kwargs, wrapper, callbacks)


def _as_kwargs(value: Any) -> dict[str, Any]:
    """A dict from a YAML mapping or a zoo Python-expression string."""
    if isinstance(value, str):
        return parse_python_kwargs(value)
    if isinstance(value, dict):
        return dict(value)
    raise ValueError(f"expected a mapping or a dict(...) string, got {value!r}")

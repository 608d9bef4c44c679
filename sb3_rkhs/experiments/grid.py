"""The jobs of a sweep: (algorithm, config set) × environments × seeds (× centre budgets), and where
each run's files go.

Layout under the results folder, with ``<label>`` the algorithm key for its ``zoo`` config set and
``<algo>-<set>`` for the others (:func:`~sb3_rkhs.experiments.configs.run_label`)::

    <env>/<label>/seed_<k>.csv                      # the env grid (Figures 1-4, the suite)
    <env>/<label>/seed_<k>.json                     # its run status
    budget/<env>/<label>/centres_<b>/seed_<k>.csv   # the centre-budget sweep (Figure 5)
"""

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from sb3_rkhs.experiments.configs import (
    CENTRE_PARAMETER,
    RunConfig,
    resolve_config,
    run_label,
    short_name,
    with_centre_budget,
)

#: discount of the discounted evaluation return
EVAL_GAMMA = 0.99

#: seed of the first evaluation episode (episode i of an evaluation is reset with EVAL_SEED + i, or
#: with EVAL_SEED + seed + i under the ``per_seed`` convention)
EVAL_SEED = 10_000

#: evaluation-seed conventions: ``shared`` evaluates every run on the same episodes (seeds EVAL_SEED,
#: EVAL_SEED + 1, ...), so that runs are compared on equal start states and noise; ``per_seed``
#: evaluates the run of training seed k on episodes EVAL_SEED + k, EVAL_SEED + k + 1, ..., so that
#: each seed meets episodes of its own (the convention of the Toy benchmarks)
EVAL_SEEDINGS: tuple[str, ...] = ("shared", "per_seed")

#: evaluation points per run when ``--eval-every`` is not given
DEFAULT_EVAL_POINTS = 50


@dataclass(frozen=True)
class Job:
    """One training run: a config entry, a seed, and how to evaluate it.

    :param algo: algorithm key
    :param env_id: Gymnasium id
    :param seed: seed of the model and its training envs
    :param hyperparams: the config entry (``n_timesteps`` is the budget)
    :param source: where the entry came from
    :param eval_every: env steps between evaluations
    :param eval_episodes: evaluation episodes per point
    :param budget: the overridden centre budget (None: the entry's own)
    :param config_set: the config set the entry came from (see :data:`~sb3_rkhs.experiments.configs.CONFIG_SETS`)
    :param eval_seeding: the evaluation-seed convention, one of :data:`EVAL_SEEDINGS`
    """

    algo: str
    env_id: str
    seed: int
    hyperparams: dict[str, Any] = field(hash=False, compare=False)
    source: str
    eval_every: int
    eval_episodes: int
    budget: int | None = None
    config_set: str = "zoo"
    eval_seeding: str = "shared"

    @property
    def config(self) -> RunConfig:
        """The run's config entry."""
        return RunConfig(self.algo, self.env_id, self.hyperparams, self.source)

    @property
    def timesteps(self) -> int:
        """The env-step budget."""
        return int(float(self.hyperparams["n_timesteps"]))

    @property
    def label(self) -> str:
        """The algorithm and its config set as results and tables name them (``rkhs_ac``, ``ppo-defaults``)."""
        return run_label(self.algo, self.config_set)

    @property
    def eval_seed(self) -> int:
        """Seed of the run's first evaluation episode, by its convention (:data:`EVAL_SEEDINGS`)."""
        return EVAL_SEED + (self.seed if self.eval_seeding == "per_seed" else 0)

    @property
    def name(self) -> str:
        """A short label, e.g. ``toy/rkhs_ac/seed_0`` or ``budget/toy/para-paper/centres_5/seed_0``."""
        parts = [short_name(self.env_id), self.label]
        if self.budget is not None:
            parts = ["budget", *parts, f"centres_{self.budget}"]
        return "/".join([*parts, f"seed_{self.seed}"])

    def csv_path(self, results: Path) -> Path:
        """The run's learning-curve CSV under ``results``.

        :param results: the results folder
        """
        return Path(results) / f"{self.name}.csv"

    def status_path(self, results: Path) -> Path:
        """The run's status JSON under ``results``.

        :param results: the results folder
        """
        return Path(results) / f"{self.name}.json"

    def spec(self) -> dict[str, Any]:
        """Everything that determines the run's result, as JSON values (resume compares it)."""
        spec = asdict(self)
        spec.pop("source")
        spec["eval_gamma"] = EVAL_GAMMA
        spec["eval_seed"] = self.eval_seed
        return json.loads(json.dumps(spec))


def eval_interval(timesteps: int, eval_every: int | None) -> int:
    """``eval_every``, or the budget over :data:`DEFAULT_EVAL_POINTS`.

    :param timesteps: env-step budget
    :param eval_every: the requested interval (None: default)
    """
    if eval_every is not None:
        if eval_every < 1:
            raise ValueError(f"--eval-every must be a positive number of env steps, got {eval_every}")
        return int(eval_every)
    return max(1, timesteps // DEFAULT_EVAL_POINTS)


def _check_counts(
    seeds: int, eval_episodes: int, timesteps: int | None, eval_seeding: str, first_seed: int = 0
) -> None:
    if seeds < 1:
        raise ValueError(f"--seeds must be at least 1, got {seeds}")
    if first_seed < 0:
        raise ValueError(f"--first-seed must be a non-negative integer, got {first_seed}")
    if eval_episodes < 1:
        raise ValueError(f"--eval-episodes must be at least 1, got {eval_episodes}")
    if timesteps is not None and timesteps < 1:
        raise ValueError(f"--timesteps must be positive, got {timesteps}")
    if eval_seeding not in EVAL_SEEDINGS:
        raise ValueError(f"--eval-seeding must be one of {EVAL_SEEDINGS}, got {eval_seeding!r}")


def env_grid(
    env_ids: list[str],
    algos: list[tuple[str, str]],
    seeds: int,
    config_dir: Path,
    timesteps: int | None = None,
    eval_every: int | None = None,
    eval_episodes: int = 10,
    eval_seeding: str = "shared",
    first_seed: int = 0,
) -> list[Job]:
    """Every (algorithm, config set) on every env with seeds ``first_seed .. first_seed+seeds-1``, all at the
    env's budget.

    :param env_ids: Gymnasium ids
    :param algos: (algorithm key, config set) pairs (see :func:`~sb3_rkhs.experiments.configs.resolve_algos`)
    :param seeds: number of seeds
    :param config_dir: the config folder
    :param timesteps: env-step budget of every run (None: each env's, from the ``rkhs_ac`` entry of each set)
    :param eval_every: env steps between evaluations (None: 1/50 of the budget)
    :param eval_episodes: evaluation episodes per point
    :param eval_seeding: the evaluation-seed convention, one of :data:`EVAL_SEEDINGS`
    :param first_seed: the first seed (later seeds extend a sweep without rerunning its first ones)
    """
    _check_counts(seeds, eval_episodes, timesteps, eval_seeding, first_seed)
    jobs = []
    for env_id in env_ids:
        for algo, config_set in algos:
            config = resolve_config(algo, env_id, config_dir, timesteps, config_set=config_set)
            every = eval_interval(int(config.hyperparams["n_timesteps"]), eval_every)
            jobs += [
                Job(
                    algo,
                    env_id,
                    seed,
                    config.hyperparams,
                    config.source,
                    every,
                    eval_episodes,
                    None,
                    config_set,
                    eval_seeding,
                )
                for seed in range(first_seed, first_seed + seeds)
            ]
    return jobs


def budget_grid(
    budgets: list[int],
    algos: list[tuple[str, str]],
    seeds: int,
    config_dir: Path,
    env_id: str = "rkhs/Toy-v0",
    timesteps: int | None = None,
    eval_every: int | None = None,
    eval_episodes: int = 10,
    eval_seeding: str = "shared",
    first_seed: int = 0,
) -> list[Job]:
    """The centre-budget sweep (paper Figure 5): each controller with each budget and seed.

    :param budgets: centre budgets (``max_centres`` or the policy's ``n_centres``, see
        :data:`~sb3_rkhs.experiments.configs.CENTRE_PARAMETER`)
    :param algos: (controller key, config set) pairs
    :param seeds: number of seeds
    :param config_dir: the config folder
    :param env_id: Gymnasium id (Toy in the paper)
    :param timesteps: env-step budget (None: the env's)
    :param eval_every: env steps between evaluations (None: 1/50 of the budget)
    :param eval_episodes: evaluation episodes per point
    :param eval_seeding: the evaluation-seed convention, one of :data:`EVAL_SEEDINGS`
    :param first_seed: the first seed
    """
    _check_counts(seeds, eval_episodes, timesteps, eval_seeding, first_seed)
    bad = [algo for algo, _ in algos if algo not in CENTRE_PARAMETER]
    if bad:
        raise ValueError(f"{bad} have no centre budget; the budget sweep runs {sorted(CENTRE_PARAMETER)}")
    if not budgets or any(b < 1 for b in budgets):
        raise ValueError(f"budgets must be positive integers, got {budgets}")
    jobs = []
    for budget in budgets:
        for algo, config_set in algos:
            config = resolve_config(algo, env_id, config_dir, timesteps, config_set=config_set)
            hyperparams = with_centre_budget(algo, config.hyperparams, int(budget))
            source = f"{config.source}, with {CENTRE_PARAMETER[algo]}={int(budget)}"
            every = eval_interval(int(hyperparams["n_timesteps"]), eval_every)
            jobs += [
                Job(
                    algo, env_id, seed, hyperparams, source, every, eval_episodes, int(budget), config_set, eval_seeding
                )
                for seed in range(first_seed, first_seed + seeds)
            ]
    return jobs

"""The jobs of a sweep: algorithms × environments × seeds (× centre budgets), and where each run's files go.

Layout under the results folder::

    <env>/<algo>/seed_<k>.csv                      # the paper grid (Figures 1-4)
    <env>/<algo>/seed_<k>.json                     # its run status
    budget/<env>/<algo>/centres_<b>/seed_<k>.csv   # the centre-budget sweep (Figure 5)
"""

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from sb3_rkhs.experiments.configs import CENTRE_PARAMETER, RunConfig, resolve_config, short_name

#: discount of the discounted evaluation return (SPEC §5)
EVAL_GAMMA = 0.99

#: seed of the first evaluation episode: every run is evaluated from the same start states
EVAL_SEED = 10_000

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
    :param budget: the overridden centre budget (None: the entry's own; a paper-grid run)
    """

    algo: str
    env_id: str
    seed: int
    hyperparams: dict[str, Any] = field(hash=False, compare=False)
    source: str
    eval_every: int
    eval_episodes: int
    budget: int | None = None

    @property
    def config(self) -> RunConfig:
        """The run's config entry."""
        return RunConfig(self.algo, self.env_id, self.hyperparams, self.source)

    @property
    def timesteps(self) -> int:
        """The env-step budget."""
        return int(float(self.hyperparams["n_timesteps"]))

    @property
    def name(self) -> str:
        """A short label, e.g. ``toy/rkhs_ac/seed_0`` or ``budget/toy/rkhs_ac/centres_5/seed_0``."""
        parts = [short_name(self.env_id), self.algo]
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
        spec["eval_seed"] = EVAL_SEED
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


def _check_counts(seeds: int, eval_episodes: int, timesteps: int | None) -> None:
    if seeds < 1:
        raise ValueError(f"--seeds must be at least 1, got {seeds}")
    if eval_episodes < 1:
        raise ValueError(f"--eval-episodes must be at least 1, got {eval_episodes}")
    if timesteps is not None and timesteps < 1:
        raise ValueError(f"--timesteps must be positive, got {timesteps}")


def paper_grid(
    env_ids: list[str],
    algos: list[str],
    seeds: int,
    config_dir: Path,
    timesteps: int | None = None,
    eval_every: int | None = None,
    eval_episodes: int = 10,
) -> list[Job]:
    """Every algorithm on every env with seeds ``0 .. seeds-1``, all at the env's budget.

    :param env_ids: Gymnasium ids
    :param algos: algorithm keys (available ones: see :func:`~sb3_rkhs.experiments.configs.resolve_algos`)
    :param seeds: number of seeds
    :param config_dir: the zoo config folder
    :param timesteps: env-step budget of every run (None: each env's from its ``rkhs_ac`` entry)
    :param eval_every: env steps between evaluations (None: 1/50 of the budget)
    :param eval_episodes: evaluation episodes per point
    """
    _check_counts(seeds, eval_episodes, timesteps)
    jobs = []
    for env_id in env_ids:
        for algo in algos:
            config = resolve_config(algo, env_id, config_dir, timesteps)
            every = eval_interval(int(config.hyperparams["n_timesteps"]), eval_every)
            jobs += [
                Job(algo, env_id, seed, config.hyperparams, config.source, every, eval_episodes) for seed in range(seeds)
            ]
    return jobs


def budget_grid(
    budgets: list[int],
    algos: list[str],
    seeds: int,
    config_dir: Path,
    env_id: str = "rkhs/Toy-v0",
    timesteps: int | None = None,
    eval_every: int | None = None,
    eval_episodes: int = 10,
) -> list[Job]:
    """The centre-budget sweep (paper Figure 5): each controller with each budget and seed.

    :param budgets: centre budgets (``max_centres`` or ``n_centres``, see :data:`CENTRE_PARAMETER`)
    :param algos: controller keys
    :param seeds: number of seeds
    :param config_dir: the zoo config folder
    :param env_id: Gymnasium id (Toy in the paper)
    :param timesteps: env-step budget (None: the env's)
    :param eval_every: env steps between evaluations (None: 1/50 of the budget)
    :param eval_episodes: evaluation episodes per point
    """
    _check_counts(seeds, eval_episodes, timesteps)
    bad = [algo for algo in algos if algo not in CENTRE_PARAMETER]
    if bad:
        raise ValueError(f"{bad} have no centre budget; the budget sweep runs {sorted(CENTRE_PARAMETER)}")
    if not budgets or any(b < 1 for b in budgets):
        raise ValueError(f"budgets must be positive integers, got {budgets}")
    jobs = []
    for budget in budgets:
        for algo in algos:
            config = resolve_config(algo, env_id, config_dir, timesteps, {CENTRE_PARAMETER[algo]: int(budget)})
            every = eval_interval(int(config.hyperparams["n_timesteps"]), eval_every)
            jobs += [
                Job(algo, env_id, seed, config.hyperparams, config.source, every, eval_episodes, int(budget))
                for seed in range(seeds)
            ]
    return jobs

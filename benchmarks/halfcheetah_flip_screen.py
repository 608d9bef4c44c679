"""How often a HalfCheetah-v5 setting flips the cheetah onto its back, screened on many seeds early.

HalfCheetah's returns at 100k steps fall into two groups: runs that end upright (above 2500) and
runs whose cheetah has flipped onto its back and learnt to run on it (1000–1500). Which group a
run ends in decides a three-seed median, and it is settled well before the end of the run, so the
share of flipped seeds can be measured at a fraction of a full run's cost. For each seed this
trains the model the sweep runner builds for (algorithm, HalfCheetah-v5, config set, seed) for
``--timesteps`` env steps and records, every ``--every`` env steps, the posture of the training
rollouts (the last ``--every`` transitions of the replay buffer: the stochastic policy's states),
then the posture of the deterministic policy on ``--episodes`` evaluation episodes. A seed is
called flipped when the deterministic policy has its torso upside down on more than half of its
states (:func:`halfcheetah_posture.posture`).

    python benchmarks/halfcheetah_flip_screen.py --algo rkhs_sac --set defaults --seeds 0 1 2 --results flips/defaults
    python benchmarks/halfcheetah_flip_screen.py --report flips/defaults

Each seed's record is written to ``RESULTS/seed_N.json`` when it ends; a seed whose record exists
is not run again, so an interrupted screen resumes where it stopped.
"""

import argparse
import json
from pathlib import Path

import numpy as np
import torch
from halfcheetah_posture import ENV_ID, posture
from rkhs_sac_coverage import visited_states
from stable_baselines3.common.callbacks import BaseCallback
from threadpoolctl import threadpool_limits

from sb3_rkhs.experiments.configs import CONFIG_SETS, build_model, default_config_dir, resolve_config

#: the evaluation episodes' first reset seed (the sweep runner's evaluation uses others)
FIRST_EPISODE_SEED = 10_000


class RolloutPosture(BaseCallback):
    """Every ``every`` env steps, the posture of the last ``every`` transitions in the replay buffer.

    :param every: env steps between two records (a multiple of the number of envs)
    """

    def __init__(self, every: int) -> None:
        super().__init__()
        self.every = every
        self.records: list[dict[str, float]] = []

    def _on_step(self) -> bool:
        if self.num_timesteps % self.every:
            return True
        buffer = self.model.replay_buffer
        end = buffer.pos if buffer.pos > 0 or not buffer.full else buffer.buffer_size
        states = buffer.observations[max(0, end - self.every // buffer.n_envs) : end].reshape(-1, buffer.obs_shape[0])
        found = posture(states)
        episodes = [info["r"] for info in self.model.ep_info_buffer][-3:]
        self.records.append(
            {
                "steps": self.num_timesteps,
                "upside_down": found.upside_down,
                "mean_velocity": found.mean_velocity,
                "episode_return": float(np.mean(episodes)) if episodes else float("nan"),
            }
        )
        return True


def screen_seed(
    algo: str, config_set: str, configs: Path, seed: int, timesteps: int, every: int, episodes: int
) -> dict:
    """Train one seed and return its record (see the module docstring)."""
    config = resolve_config(algo, ENV_ID, configs, timesteps, config_set=config_set)
    built = build_model(config, seed)
    recorder = RolloutPosture(every)
    built.model.learn(built.n_timesteps, callback=[*built.callbacks, recorder])
    states, returns = visited_states(built.model, ENV_ID, episodes, FIRST_EPISODE_SEED)
    found = posture(states)
    return {
        "algo": algo,
        "config_set": config_set,
        "config": str(config.source),
        "seed": seed,
        "timesteps": built.n_timesteps,
        "rollouts": recorder.records,
        "deterministic": {
            "episodes": episodes,
            "return": float(np.mean(returns)),
            "upside_down": found.upside_down,
            "mean_velocity": found.mean_velocity,
            "flipped": found.flipped,
        },
    }


def report(results: Path) -> None:
    """Print one line per seed record in ``results`` and the count of flipped seeds."""
    records = [json.loads(path.read_text()) for path in sorted(results.glob("seed_*.json"))]
    if not records:
        raise SystemExit(f"no seed_*.json records in {results}")
    records.sort(key=lambda record: record["seed"])
    for record in records:
        final = record["deterministic"]
        trace = ", ".join(f"{r['upside_down']:.2f}" for r in record["rollouts"])
        print(
            f"seed {record['seed']}: at {record['timesteps']:,} steps the deterministic policy returns "
            f"{final['return']:.1f}, upside down on {final['upside_down']:.0%} of states, "
            f"{final['mean_velocity']:.2f} m/s: {'flipped' if final['flipped'] else 'upright'}; "
            f"training rollouts upside down every {record['rollouts'][0]['steps']:,} steps: {trace}"
        )
    flipped = sum(record["deterministic"]["flipped"] for record in records)
    print(f"{results}: {flipped} of {len(records)} seeds flipped")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algo", default="rkhs_sac", help="algorithm key of the sweep runner")
    parser.add_argument("--set", default="defaults", choices=CONFIG_SETS, help="config set")
    parser.add_argument("--configs", type=Path, default=None, help="config folder (default: the package's)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--timesteps", type=int, default=40_000, help="env steps per seed")
    parser.add_argument("--every", type=int, default=2000, help="env steps between two rollout records")
    parser.add_argument("--episodes", type=int, default=2, help="deterministic evaluation episodes")
    parser.add_argument("--results", type=Path, help="folder of the seed records")
    parser.add_argument("--report", type=Path, metavar="RESULTS", help="only print the records in RESULTS")
    args = parser.parse_args()
    if args.report is not None:
        report(args.report)
        return
    if args.results is None:
        parser.error("--results is required (or --report RESULTS)")
    for name in ("timesteps", "every", "episodes"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} takes a positive integer, got {getattr(args, name)}")
    if args.timesteps < args.every:
        parser.error(f"--timesteps ({args.timesteps}) must be at least --every ({args.every})")

    torch.set_num_threads(1)  # single-threaded, as the sweep runner's jobs
    threadpool_limits(limits=1)
    configs = args.configs if args.configs is not None else default_config_dir()
    args.results.mkdir(parents=True, exist_ok=True)
    for seed in args.seeds:
        path = args.results / f"seed_{seed}.json"
        if path.exists():
            print(f"seed {seed}: kept ({path})")
            continue
        record = screen_seed(args.algo, args.set, configs, seed, args.timesteps, args.every, args.episodes)
        path.write_text(json.dumps(record, indent=1))
        final = record["deterministic"]
        print(f"seed {seed}: return {final['return']:.1f}, upside down {final['upside_down']:.0%}", flush=True)
    report(args.results)


if __name__ == "__main__":
    main()

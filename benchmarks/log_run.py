"""Train one run of a sweep with SB3's logger on, to see why a seed of a results table fails.

The sweep runner records only the evaluation curve. This script builds the same model the runner
builds for (algorithm, env, config set, seed) and trains it with SB3's CSV (and optionally
TensorBoard) logger, one row per iteration: the ``train/*`` keys (σ, the critic's R², the step
size, the ESS of the importance line search, the dictionary size, ...), ``rollout/*`` and
``time/*``. The model is the one the runner builds (same entry, budget and seed); the runner's
evaluation callback is not attached, so no evaluation curve is recorded here.

    python benchmarks/log_run.py --env rkhs/MountainCar-v0 --algo rkhs2 --seed 6 --out logs/mc_seed6
    python benchmarks/log_run.py --env Hopper-v5 --algo rkhs_ac --set defaults --seed 9 --out logs/hopper9 --tensorboard

``--checkpoint-every N`` also saves the model every N env steps (SB3's ``CheckpointCallback``, as
``OUT/checkpoints/model_<steps>_steps.zip``), so that what a policy does can be looked at along the
run; saving does not change the run. (SB3 calls the callback after each env step, before that
step's gradient update, so an off-policy checkpoint at N steps precedes the update of step N.)
"""

import argparse
from pathlib import Path

import torch
from stable_baselines3.common.callbacks import CheckpointCallback
from stable_baselines3.common.logger import configure
from threadpoolctl import threadpool_limits

from sb3_rkhs.experiments.configs import CONFIG_SETS, build_model, default_config_dir, resolve_config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", required=True, help="Gymnasium id")
    parser.add_argument("--algo", default="rkhs_ac", help="algorithm key of the sweep runner")
    parser.add_argument("--set", default="zoo", choices=CONFIG_SETS, help="config set")
    parser.add_argument("--configs", type=Path, default=None, help="config folder (default: the package's)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timesteps", type=int, default=None, help="env steps (default: the entry's budget)")
    parser.add_argument("--out", type=Path, required=True, help="folder of progress.csv (and the saved model)")
    parser.add_argument("--tensorboard", action="store_true", help="also write TensorBoard event files")
    parser.add_argument(
        "--checkpoint-every", type=int, default=0, metavar="N", help="also save the model every N env steps (0: never)"
    )
    args = parser.parse_args()
    if args.checkpoint_every < 0:
        parser.error(f"--checkpoint-every takes a number of env steps >= 0, got {args.checkpoint_every}")

    torch.set_num_threads(1)  # single-threaded, as the sweep runner's jobs
    threadpool_limits(limits=1)
    config_dir = args.configs if args.configs is not None else default_config_dir()
    config = resolve_config(args.algo, args.env, config_dir, args.timesteps, config_set=args.set)
    built = build_model(config, args.seed)
    formats = ["csv", "tensorboard"] if args.tensorboard else ["csv"]
    built.model.set_logger(configure(str(args.out), formats))
    print(f"{args.algo} on {args.env}, seed {args.seed}, {built.n_timesteps:,} env steps; config: {config.source}")
    callbacks = list(built.callbacks)
    if args.checkpoint_every:
        n_envs = built.model.n_envs  # CheckpointCallback counts calls, one per vectorised step
        save_freq = max(1, args.checkpoint_every // n_envs)
        callbacks.append(CheckpointCallback(save_freq, str(args.out / "checkpoints"), name_prefix="model"))
    built.model.learn(built.n_timesteps, callback=callbacks or None, log_interval=1)
    built.model.save(args.out / "model.zip")
    print(f"logged every iteration to {args.out / 'progress.csv'}; model saved to {args.out / 'model.zip'}")


if __name__ == "__main__":
    main()

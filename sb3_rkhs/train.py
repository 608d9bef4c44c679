"""The README's main job: train RKHSActorCritic on ``rkhs/Toy-v0`` and report the result.

``python -m sb3_rkhs.train`` (or ``make train``) trains with the constructor's defaults, shows SB3's
progress bar, writes TensorBoard logs and the saved model under ``runs/<env>-<time>/``, then prints
the evaluated mean return of the deterministic policy, the task's optimum and their ratio.
"""

import argparse
import time
from pathlib import Path

import gymnasium as gym
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

from sb3_rkhs import RKHSActorCritic
from sb3_rkhs.envs import COARSE_OPTIMA, REFERENCE_OPTIMA


def main(argv: list[str] | None = None) -> None:
    """Parse the command line, train, save, evaluate and print.

    :param argv: command-line arguments (defaults to ``sys.argv``)
    """
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="rkhs/Toy-v0", help="Gymnasium id (Box observations and actions)")
    parser.add_argument("--timesteps", type=int, default=10_000, help="env steps to train for (every step counts)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-episodes", type=int, default=100)
    parser.add_argument("--run-dir", default="runs", help="folder for TensorBoard logs and the saved model")
    parser.add_argument("--no-progress-bar", action="store_true")
    args = parser.parse_args(argv)

    run = Path(args.run_dir) / f"{args.env.replace('/', '_')}-{time.strftime('%Y%m%d-%H%M%S')}"
    run.mkdir(parents=True, exist_ok=True)
    print(f"Training RKHSActorCritic on {args.env} for {args.timesteps} env steps (seed {args.seed}); run folder {run}")
    start = time.perf_counter()
    model = RKHSActorCritic("RKHSPolicy", args.env, seed=args.seed, verbose=1, tensorboard_log=str(run))
    model.learn(args.timesteps, progress_bar=not args.no_progress_bar, log_interval=5)
    seconds = time.perf_counter() - start
    model.save(run / "model")

    eval_env = Monitor(gym.make(args.env))
    eval_env.reset(seed=args.seed + 10_000)
    mean, std = evaluate_policy(model, eval_env, n_eval_episodes=args.eval_episodes, deterministic=True)
    print(f"\nTrained {model.num_timesteps} env steps in {seconds:.1f} s; policy has {model.policy.n_centres} centres")
    print(f"Saved model: {run / 'model.zip'}   TensorBoard: tensorboard --logdir {args.run_dir}")
    line = f"Evaluated mean return (deterministic, {args.eval_episodes} episodes): {mean:.3f} ± {std:.3f}"
    optimum = REFERENCE_OPTIMA.get(args.env, {}).get("undiscounted")
    if optimum is not None:
        line += f"\nOptimum {optimum:.2f} (fine-grid DP, benchmarks/optimum_dp.py): ratio {mean / optimum:.1%}"
        coarse = COARSE_OPTIMA.get(args.env, {}).get("undiscounted")
        if coarse is not None:
            line += f"; a coarser grid's optimum {coarse:.2f}: ratio {mean / coarse:.1%}"
    print(line)


if __name__ == "__main__":
    main()

"""The paper configs' learning targets on the paper's four tasks, through the sweep runner.

Trains each ``zoo_configs/paper/rkhs_ac.yml`` entry (the paper's Algorithm 1 settings, tuned per
task) over several seeds (every env step counted, line search included), evaluates the
deterministic policy on ``--eval-episodes`` episodes every budget/``--evals`` steps, and prints
each target with PASS, FAIL or NOT RUN:

- Toy: median steps to 95% of the undiscounted optimum <= 10k;
- MountainCar: median steps to 90% of the undiscounted optimum <= 200k;
- PendulumSwingup: median final discounted return >= 60 within 1M steps;
- Quadcopter: mean final return >= that of SB3's PPO and of SAC at the same budget, same run.

    python benchmarks/paper_targets.py --envs toy,mountaincar --seeds 5

Evaluation episodes (``--eval-episodes`` overrides, for every env): 1000 on MountainCar, 50
elsewhere. MountainCar is very noisy: one episode's return has a standard deviation of about 13
(the optimum is 20.7), so 50 episodes estimate a policy's expected return only to about +-1.8, 9%
of the optimum, and the fixed 50 episodes of seeds 10000-10049 are hard ones (the DP-optimal policy
scores 18.9 on them, 20.35 on seeds 10000-10999). With 1000 episodes the standard error is about
0.4. The MountainCar line also gives the return of the DP's greedy policy on the same evaluation
episodes (``benchmarks/optimum_dp.py``), the optimum measured on the same noise.
"""

import argparse
from pathlib import Path

import numpy as np

from sb3_rkhs.envs import REFERENCE_OPTIMA
from sb3_rkhs.experiments import env_grid, run_sweep
from sb3_rkhs.experiments.configs import ENVS, default_config_dir, run_label, short_name
from sb3_rkhs.experiments.grid import EVAL_SEED
from sb3_rkhs.experiments.report import Run, read_run

#: env -> (target kind, fraction or threshold, budget)
TARGETS = {
    "rkhs/Toy-v0": ("steps_to_fraction", 0.95, 10_000),
    "rkhs/MountainCar-v0": ("steps_to_fraction", 0.90, 200_000),
    "rkhs/PendulumSwingup-v0": ("final_discounted", 60.0, 1_000_000),
    "rkhs/Quadcopter-v0": ("beats_ppo_and_sac", None, None),
}
#: evaluation episodes per point, per env (see the module docstring)
EVAL_EPISODES = {"rkhs/MountainCar-v0": 1000}
DEFAULT_EVAL_EPISODES = 50
#: the config set of the targets
CONFIG_SET = "paper"


def dp_reference(env_id: str, n_episodes: int) -> str:
    """The DP greedy policy's mean undiscounted return on the evaluation episodes (seeds EVAL_SEED, ...)."""
    import optimum_dp

    name = short_name(env_id)
    problem = optimum_dp.BUILDERS[name](*optimum_dp.DEFAULTS[name])
    values = optimum_dp.value_iteration(problem, optimum_dp.transition_matrix(problem), 1.0)
    returns = optimum_dp.greedy_returns(problem, values, 1.0, n_episodes, EVAL_SEED)[:, 0]
    se = returns.std(ddof=1) / np.sqrt(n_episodes)
    return f"the DP greedy policy scores {returns.mean():.2f} +- {se:.2f} on the same {n_episodes} episodes"


def runs_of(results: Path, env_id: str, algo: str) -> list[Run]:
    """The finished runs of one (env, algorithm) of the sweep, read by the report's reader."""
    folder = results / short_name(env_id) / run_label(algo, CONFIG_SET)
    return [read_run(path) for path in sorted(folder.glob("seed_*.csv"))]


def verdict(env_id: str, results: Path) -> str:
    kind, value, budget = TARGETS[env_id]
    runs = runs_of(results, env_id, "rkhs_ac")
    if not runs:
        return f"{env_id}: NOT RUN"
    finals = [run.curve.undiscounted[-1] for run in runs]
    disc = [run.curve.discounted[-1] for run in runs]
    share = ""
    if kind == "steps_to_fraction":
        share = f" = {np.median(finals) / REFERENCE_OPTIMA[env_id]['undiscounted']:.0%} of the optimum"
    head = (
        f"{env_id}: {len(runs)} seeds, final return {np.median(finals):.2f} (median{share}), "
        f"discounted {np.median(disc):.2f}"
    )
    if kind == "steps_to_fraction":
        optimum = REFERENCE_OPTIMA[env_id]["undiscounted"]
        reached = [run.curve.steps_to(value * optimum) for run in runs]
        steps = np.median([np.inf if r is None else r for r in reached])
        ok = steps <= budget
        line = (
            f"{head}; median steps to {value:.0%} of {optimum}: "
            f"{steps:.0f} (target <= {budget}): {'PASS' if ok else 'FAIL'}"
        )
        if env_id in EVAL_EPISODES:
            n_eval = EVAL_EPISODES[env_id]
            line += f"\n    ({n_eval} evaluation episodes per point; {dp_reference(env_id, n_eval)})"
        return line
    if kind == "final_discounted":
        ok = np.median(disc) >= value and all(run.curve.steps[-1] <= budget for run in runs)
        return f"{head}; target discounted >= {value} within {budget} steps: {'PASS' if ok else 'FAIL'}"
    others = {algo: runs_of(results, env_id, algo) for algo in ("ppo", "sac")}
    if not all(others.values()):
        return f"{head}; PPO/SAC not run: NOT RUN"
    means = {algo: np.mean([run.curve.undiscounted[-1] for run in runs]) for algo, runs in others.items()}
    mine = float(np.mean(finals))
    ok = all(mine >= m for m in means.values())
    return f"{head}; mean {mine:.2f} vs PPO {means['ppo']:.2f}, SAC {means['sac']:.2f}: {'PASS' if ok else 'FAIL'}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs", default="toy,mountaincar,pendulum,quadcopter")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--results", default="results/paper_targets")
    parser.add_argument(
        "--eval-episodes",
        type=int,
        default=None,
        help=f"evaluation episodes per point (default: {EVAL_EPISODES}, else {DEFAULT_EVAL_EPISODES})",
    )
    parser.add_argument("--evals", type=int, default=20, help="evaluation points per run")
    parser.add_argument("--quadcopter-steps", type=int, default=100_000, help="the quadcopter race's budget")
    parser.add_argument("--engine", default="process")
    parser.add_argument("--report-only", action="store_true", help="print the verdicts of existing results")
    args = parser.parse_args()
    results = Path(args.results)
    env_ids = [ENVS.get(name, name) for name in args.envs.split(",")]
    if not args.report_only:
        for env_id in env_ids:
            algos = ["rkhs_ac", "ppo", "sac"] if env_id == "rkhs/Quadcopter-v0" else ["rkhs_ac"]
            budget = args.quadcopter_steps if env_id == "rkhs/Quadcopter-v0" else TARGETS[env_id][2]
            jobs = env_grid(
                [env_id],
                [(algo, CONFIG_SET) for algo in algos],
                args.seeds,
                default_config_dir(),
                timesteps=budget,
                eval_every=max(1, budget // args.evals),
                eval_episodes=args.eval_episodes or EVAL_EPISODES.get(env_id, DEFAULT_EVAL_EPISODES),
            )
            run_sweep(jobs, results, engine=args.engine)
    print()
    for env_id in TARGETS:
        print(verdict(env_id, results))


if __name__ == "__main__":
    main()

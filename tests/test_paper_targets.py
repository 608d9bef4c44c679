"""The paper targets' verdicts: the IQM of each target's statistic over the seeds and 80% of the seeds."""

import csv
from pathlib import Path

import numpy as np
import pytest
from benchmark_scripts import load_benchmark

from sb3_rkhs.experiments.configs import run_label, short_name
from sb3_rkhs.experiments.runner import COLUMNS

TOY = "rkhs/Toy-v0"
PENDULUM = "rkhs/PendulumSwingup-v0"
QUADCOPTER = "rkhs/Quadcopter-v0"


@pytest.fixture(scope="module")
def targets():
    return load_benchmark("paper_targets")


def write_run(results: Path, env_id: str, algo: str, seed: int, curve: list[tuple[int, float, float]]) -> None:
    """One run's CSV as the sweep writes it: (steps, undiscounted, discounted) per evaluation point."""
    folder = results / short_name(env_id) / run_label(algo, "paper")
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / f"seed_{seed}.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        for i, (steps, undiscounted, discounted) in enumerate(curve):
            writer.writerow(
                dict(
                    algo=algo,
                    env=env_id,
                    seed=seed,
                    budget="",
                    steps=steps,
                    iteration=i,
                    seconds=float(i),
                    return_undiscounted=undiscounted,
                    return_discounted=discounted,
                )
            )


def test_steps_target_counts_seeds_that_never_reach_it_as_misses(targets, tmp_path):
    # 95% of the Toy's optimum 16.9 is 16.055; seeds 0-7 reach it at 2000 steps, seeds 8-9 never
    for seed in range(10):
        final = 16.5 if seed < 8 else 10.0
        write_run(
            tmp_path, TOY, targets.LEARNER, seed, [(0, 2.0, 1.8), (2000, final, 0.9 * final), (10000, final, 15.0)]
        )
    line = targets.verdict(TOY, tmp_path)
    assert "never, never" in line
    assert "IQM 2000" in line  # the middle six of 2000 x 8, inf x 2
    assert "8/10 seeds meet it" in line and line.endswith("PASS")
    assert "worst 10.00 (seed 8)" in line
    write_run(tmp_path, TOY, targets.LEARNER, 7, [(0, 2.0, 1.8), (10000, 10.0, 9.0)])
    line = targets.verdict(TOY, tmp_path)
    assert "7/10 seeds meet it" in line and line.endswith("FAIL"), "7 of 10 is below 80%"


def test_steps_target_fails_when_the_iqm_of_steps_is_beyond_the_budget(targets, tmp_path):
    # seeds 0-4 reach 95% at 2000 steps; 5-9 never: the IQM's middle six hold infinities
    for seed in range(10):
        final = 16.5 if seed < 5 else 10.0
        write_run(tmp_path, TOY, targets.LEARNER, seed, [(0, 2.0, 1.8), (2000, final, 0.9 * final)])
    line = targets.verdict(TOY, tmp_path)
    assert "IQM inf" in line and "IQM misses it: FAIL" in line


def test_final_discounted_target_uses_the_iqm_and_the_seed_share(targets, tmp_path):
    discounted = [64.0, 63.0, 62.0, 61.0, 65.0, 66.0, 60.5, 61.5, 59.0, 58.0]
    for seed, d in enumerate(discounted):
        write_run(tmp_path, PENDULUM, targets.LEARNER, seed, [(0, 20.0, 3.0), (1_000_000, 350.0, d)])
    line = targets.verdict(PENDULUM, tmp_path)
    assert f"discounted IQM {np.mean(sorted(discounted)[2:8]):.2f}" in line
    assert "8/10 seeds meet it, IQM meets it: PASS" in line


def test_quadcopter_target_is_above_both_baselines_iqm(targets, tmp_path):
    for seed in range(5):
        write_run(tmp_path, QUADCOPTER, targets.LEARNER, seed, [(0, 1.0, 1.0), (30000, 36.0 - 0.1 * seed, 26.0)])
        write_run(tmp_path, QUADCOPTER, "ppo", seed, [(0, 1.0, 1.0), (30000, 28.0, 20.0)])
    assert targets.verdict(QUADCOPTER, tmp_path).endswith("NOT RUN"), "SAC has not run"
    for seed in range(5):
        write_run(tmp_path, QUADCOPTER, "sac", seed, [(0, 1.0, 1.0), (30000, 35.75, 20.0)])
    line = targets.verdict(QUADCOPTER, tmp_path)
    # SAC's IQM 35.75 is the bar; seeds 0-2 (36.0, 35.9, 35.8) clear it, 3-4 (35.7, 35.6) do not
    assert "3/5 seeds meet it" in line and line.endswith("FAIL")

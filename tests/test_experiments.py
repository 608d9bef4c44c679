"""The sweep runner for real on tiny jobs (process pool and a local Ray), its failure recording,
resume and atomic writes, and the report's numbers against hand-computed values."""

import contextlib
import json
import math
import os
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from sb3_rkhs.experiments import __main__ as cli
from sb3_rkhs.experiments.configs import parse_python_kwargs, resolve_algos, resolve_config, resolve_env
from sb3_rkhs.experiments.grid import EVAL_SEED, Job, budget_grid, env_grid
from sb3_rkhs.experiments.report import write_report
from sb3_rkhs.experiments.runner import COLUMNS, is_finished, read_status, run_sweep, write_csv
from sb3_rkhs.experiments.stats import bootstrap_ci, hold, iqm, mean_se

TOY = "rkhs/Toy-v0"
TOY_OPTIMUM = 16.90  # sb3_rkhs.envs.REFERENCE_OPTIMA["rkhs/Toy-v0"]["undiscounted"]

# Toy's horizon is 20: 4 episodes are 80 env steps per iteration, PPO's rollout is 80 steps too,
# so a 320-step budget evaluated every 80 steps gives points at 0, 80, 160, 240, 320.
BUDGET = 320
EXPECTED_STEPS = [0, 80, 160, 240, 320]
CONFIGS = {
    "rkhs_ac.yml": f"{TOY}:\n  n_timesteps: {BUDGET}\n  policy: 'RKHSPolicy'\n  max_centres: 5\n  n_episodes: 4\n",
    "ppo.yml": f"{TOY}:\n  policy: 'MlpPolicy'\n  n_steps: 80\n  batch_size: 40\n  n_epochs: 1\n"
    '  policy_kwargs: "dict(net_arch=[16])"\n',
    "para.yml": f"{TOY}:\n  policy: 'ParametricPolicy'\n  policy_kwargs: \"dict(n_centres=5)\"\n  n_episodes: 4\n"
    "  not_a_hyperparameter: 1\n",
}


def write_configs(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in CONFIGS.items():
        (folder / name).write_text(text)
    return folder


def tiny_jobs(config_dir: Path, algos: list[str], seeds: int = 1) -> list[Job]:
    return env_grid([TOY], [(algo, "zoo") for algo in algos], seeds, config_dir, eval_every=80, eval_episodes=2)


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    import csv

    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return list(reader.fieldnames or []), list(reader)


@pytest.fixture(scope="module")
def process_sweep(tmp_path_factory):
    """rkhs_ac and PPO (tiny, valid) and para with an unknown hyperparameter, in a pool of 2 processes."""
    root = tmp_path_factory.mktemp("sweep")
    config_dir = write_configs(root / "configs")
    jobs = tiny_jobs(config_dir, ["rkhs_ac", "ppo", "para"])
    lines: list[str] = []
    summary = run_sweep(jobs, root / "results", engine="process", workers=2, log=lines.append)
    return root / "results", jobs, summary, lines


def check_finished_run(results: Path, job: Job) -> None:
    columns, rows = read_csv(job.csv_path(results))
    assert columns == list(COLUMNS)
    assert [int(r["steps"]) for r in rows] == EXPECTED_STEPS
    assert [int(r["iteration"]) for r in rows] == [0, 1, 2, 3, 4]
    assert {(r["algo"], r["env"], r["seed"], r["budget"]) for r in rows} == {(job.algo, TOY, str(job.seed), "")}
    seconds = [float(r["seconds"]) for r in rows]
    assert seconds == sorted(seconds) and seconds[-1] > 0
    for row in rows:  # Toy's rewards are in [0, 1] over 20 steps; discounting lowers the return
        assert 0.0 <= float(row["return_discounted"]) <= float(row["return_undiscounted"]) <= 20.0
    status = read_status(job.status_path(results))
    assert status["state"] == "done" and status["traceback"] is None
    assert status["final_return_undiscounted"] == pytest.approx(float(rows[-1]["return_undiscounted"]))
    assert status["timesteps"] == BUDGET and status["spec"] == job.spec()


def test_process_pool_runs_the_jobs_and_writes_tidy_csvs(process_sweep):
    results, jobs, summary, lines = process_sweep
    assert (summary.done, summary.failed, summary.skipped) == (2, 1, 0)
    for job in jobs[:2]:
        check_finished_run(results, job)
    # PPO got its own config file's entry and the rkhs_ac entry's budget
    assert jobs[1].source.endswith(f"ppo.yml[{TOY}]") and jobs[1].hyperparams["n_timesteps"] == BUDGET
    progress = [line for line in lines if line.startswith("[")]
    assert sorted(line[:10] for line in progress) == ["[1/3 done]", "[2/3 done]", "[3/3 done]"]
    assert any("toy/rkhs_ac/seed_0: return" in line for line in progress)


def test_a_broken_config_is_recorded_as_failed_and_the_others_finish(process_sweep):
    results, jobs, summary, lines = process_sweep
    broken = jobs[2]
    status = read_status(broken.status_path(results))
    assert status["state"] == "failed"
    assert "not_a_hyperparameter" in status["error"]
    assert status["traceback"].startswith("Traceback") and "not_a_hyperparameter" in status["traceback"]
    assert not broken.csv_path(results).exists()
    assert summary.failures == [broken.name]
    assert any("toy/para/seed_0: FAILED" in line for line in lines)


def test_rerunning_skips_finished_runs_and_retries_failed_ones(process_sweep):
    results, jobs, _, _ = process_sweep
    done = [p for job in jobs[:2] for p in (job.csv_path(results), job.status_path(results))]
    before = {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in done}
    failed_before = read_status(jobs[2].status_path(results))["finished"]
    lines: list[str] = []
    summary = run_sweep(jobs, results, engine="process", workers=1, log=lines.append)
    assert (summary.done, summary.failed, summary.skipped) == (0, 1, 2)
    assert {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in done} == before
    assert read_status(jobs[2].status_path(results))["finished"] > failed_before  # retried
    assert lines[0].startswith("2 of 3 runs already finished")
    # a different spec (here more evaluation episodes) is not the same run: it is not skipped
    changed = Job(**{**jobs[0].__dict__, "eval_episodes": 3})
    assert is_finished(jobs[0], results) and not is_finished(changed, results)
    lines.clear()
    summary = run_sweep([changed], results, engine="process", workers=1, log=lines.append)
    assert (summary.done, summary.skipped) == (1, 0) and "other settings" in lines[0]
    assert read_status(changed.status_path(results))["spec"]["eval_episodes"] == 3
    assert changed.csv_path(results).stat().st_mtime_ns != before[changed.csv_path(results)][0]


def test_ray_engine_runs_two_tiny_jobs_on_a_local_instance(tmp_path):
    import ray  # in requirements-lock.txt: CI runs this for real, it is never skipped

    config_dir = write_configs(tmp_path / "configs")
    jobs = tiny_jobs(config_dir, ["rkhs_ac", "ppo"])
    lines: list[str] = []
    summary = run_sweep(jobs, tmp_path / "results", engine="ray", workers=2, log=lines.append)
    assert (summary.done, summary.failed) == (2, 0), lines
    for job in jobs:
        check_finished_run(tmp_path / "results", job)
    assert not ray.is_initialized()  # the runner shut down the instance it started


def test_writes_are_atomic(tmp_path):
    path = tmp_path / "run" / "seed_0.csv"
    row = dict.fromkeys(COLUMNS, 1)

    def rows_then_crash(n):
        for _ in range(n):
            yield row
        raise RuntimeError("killed mid-write")

    with pytest.raises(RuntimeError, match="mid-write"):
        write_csv(path, rows_then_crash(3))
    assert not path.exists()
    write_csv(path, [row, row])
    complete = path.read_bytes()
    with pytest.raises(RuntimeError, match="mid-write"):
        write_csv(path, rows_then_crash(1000))
    assert path.read_bytes() == complete  # the old complete version, not half of the new one
    assert sorted(p.name for p in path.parent.iterdir()) == ["seed_0.csv"]  # no temporary left behind


def synthetic_run(results: Path, algo: str, seed: int, values: list[float], seconds: float, budget: int | None = None):
    """A finished run with evaluations at steps 0, 100, 200 (the report reads CSVs written like the runner's)."""
    folder = results / ("budget/toy" if budget else "toy") / algo / (f"centres_{budget}" if budget else "")
    rows = [
        {
            "algo": algo,
            "env": TOY,
            "seed": seed,
            "budget": budget or "",
            "steps": 100 * i,
            "iteration": i,
            "seconds": seconds * i / 2,
            "return_undiscounted": v,
            "return_discounted": v / 2,
        }
        for i, v in enumerate(values)
    ]
    write_csv(folder / f"seed_{seed}.csv", rows)


def test_report_numbers_equal_hand_computed_values_and_pngs_are_written(tmp_path):
    results = tmp_path / "results"
    # rkhs_ac: finals 10, 12, 14, 30; only seed 3 reaches 90% of 16.90 (15.21), at step 200
    for seed, final in enumerate([10.0, 12.0, 14.0, 30.0]):
        synthetic_run(results, "rkhs_ac", seed, [1.0, 5.0, final], seconds=seed + 1.0)
    # para: finals 16, 16, 17, 17; seeds 0 and 1 reach 15.21 at step 100, seeds 2 and 3 at 200
    for seed, (mid, final) in enumerate([(15.5, 16.0), (16.0, 16.0), (3.0, 17.0), (4.0, 17.0)]):
        synthetic_run(results, "para", seed, [1.0, mid, final], seconds=2.0)
    for budget, final in [(2, 8.0), (5, 12.0)]:
        for seed in range(2):
            synthetic_run(results, "rkhs_ac", seed, [0.0, final - 1 + seed, final + seed], seconds=1.0, budget=budget)
    text = write_report(results)

    paper_table = text.split("## Centre budget")[0].splitlines()
    row = {
        line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
        for line in paper_table
        if line.startswith("| rkhs_ac |") or line.startswith("| para |")
    }
    # rkhs_ac: mean 16.5; s.e. = sqrt(251/3)/2 = 4.5735; IQM = (12+14)/2; 16.5/16.9 = 97.63%;
    # discounted finals are halves; wall seconds mean of 1, 2, 3, 4
    seeds, final, iqm_ci, worst, percent, steps90, discounted, seconds, used = row["rkhs_ac"]
    assert (seeds, final, worst, percent, steps90, discounted, seconds, used) == (
        "4",
        "16.50 ± 4.57",
        "10.00 (seed 0)",
        "97.6%",
        "not reached (1/4 reached)",
        "8.25 ± 2.29",
        "2.5",
        "200",
    )
    assert iqm_ci.startswith("13.00 [")
    # para: mean 16.5, s.e. = 0.57735/2 = 0.29, IQM = (16+17)/2, steps to 90%: median of 100, 100, 200, 200
    seeds, final, iqm_ci, worst, percent, steps90, *_ = row["para"]
    assert (seeds, final, worst, percent, steps90) == ("4", "16.50 ± 0.29", "16.00 (seed 0)", "97.6%", "150")
    assert iqm_ci.startswith("16.50 [")
    low, high = (float(x) for x in iqm_ci[len("16.50 [") : -1].split(", "))
    assert (low, high) == pytest.approx(bootstrap_ci([16.0, 16.0, 17.0, 17.0]), abs=0.005)
    assert "Within noise" in text or "Beyond noise" in text
    # the budget sweep's table: budget 2 finals 8 and 9 -> 8.50 ± 0.50 over 2 seeds
    assert "| rkhs_ac | 8.50 ± 0.50 (2) | 12.50 ± 0.50 (2) |" in text
    assert (results / "report.md").read_text() == text
    for name in ("toy_curves.png", "budget_toy.png"):
        png = (results / "figures" / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_report_compares_unequal_budgets_at_the_common_budget(tmp_path):
    results = tmp_path / "results"
    # rkhs_ac ran to step 200 (finals 14 and 16, 10 and 12 at step 100); sac only to step 100 (values 4 and 6)
    for seed, (mid, final) in enumerate([(10.0, 14.0), (12.0, 16.0)]):
        synthetic_run(results, "rkhs_ac", seed, [1.0, mid, final], seconds=1.0)
        synthetic_run(results, "sac", seed, [1.0, 4.0 + 2 * seed], seconds=5.0)
    text = write_report(results)
    assert "At the common budget of 100 env steps" in text
    # at step 100: rkhs_ac 10 and 12 -> 11.00 ± 1.00 (65.1% of 16.90), sac 4 and 6 -> 5.00 ± 1.00
    assert "| rkhs_ac | 2 | 11.00 ± 1.00 | 11.00 [" in text and "| 65.1% |" in text
    assert "| sac | 2 | 5.00 ± 1.00 | 5.00 [" in text
    # equal budgets: no extra table
    equal = tmp_path / "equal"
    for seed in range(2):
        synthetic_run(equal, "rkhs_ac", seed, [1.0, 2.0, 3.0], seconds=1.0)
        synthetic_run(equal, "sac", seed, [1.0, 2.0, 4.0], seconds=1.0)
    assert "common budget" not in write_report(equal)


def test_statistics_against_hand_computed_values():
    assert iqm([1.0, 2.0, 3.0, 4.0, 100.0]) == pytest.approx(3.0)  # n=5: drop one each end
    assert iqm([5, 1, 7, 3, 2, 8, 6, 4]) == pytest.approx(4.5)  # n=8: drop two each end -> 3, 4, 5, 6
    assert iqm([2.0, 4.0, 9.0]) == pytest.approx(5.0)  # n=3: nothing dropped
    mean, se = mean_se([1.0, 3.0])
    assert (mean, se) == (2.0, pytest.approx(1.0))
    assert math.isnan(mean_se([4.0])[1])
    values = [1.0, 2.0, 3.0, 4.0, 50.0, 6.0]
    ci = bootstrap_ci(values)
    assert ci == bootstrap_ci(values)  # fixed seed: reproducible
    assert 1.0 <= ci[0] <= iqm(values) <= ci[1] <= 50.0 and ci[0] < ci[1]
    assert bootstrap_ci([3.0] * 5) == (3.0, 3.0)
    np.testing.assert_array_equal(
        hold([0, 10, 20], [1.0, 2.0, 3.0], np.array([0, 5, 10, 19, 20, 25])), [1, 1, 2, 2, 3, 3]
    )


def test_policy_kwargs_are_parsed_without_eval():
    import torch

    assert parse_python_kwargs("dict(net_arch=[64, 64], log_std_init=-3.29, ortho_init=False)") == {
        "net_arch": [64, 64],
        "log_std_init": -3.29,
        "ortho_init": False,
    }
    assert parse_python_kwargs("dict(activation_fn=nn.ReLU, net_arch=dict(pi=[8], vf=[8]))") == {
        "activation_fn": torch.nn.ReLU,
        "net_arch": {"pi": [8], "vf": [8]},
    }
    assert parse_python_kwargs("{'kernel': 'rbf', 'bandwidth_scale': 0.5}") == {"kernel": "rbf", "bandwidth_scale": 0.5}
    for bad in (
        "__import__('os').system('true')",
        "dict(a=open('x'))",
        "dict(a=os.sep)",
        "dict(**x)",
        "[1, 2]",
        "dict(",
    ):
        with pytest.raises(ValueError):
            parse_python_kwargs(bad)


def test_config_sources_and_equal_budgets(tmp_path):
    config_dir = tmp_path / "configs"
    config_dir.mkdir()
    (config_dir / "rkhs_ac.yml").write_text(
        CONFIGS["rkhs_ac.yml"] + "rkhs/PendulumSwingup-v0:\n  n_timesteps: 5000\n  max_centres: 100\n"
    )
    # no para.yml: the rkhs_ac entry with the comparator's policy and its centre budget where it lives
    para = resolve_config("para", TOY, config_dir)
    assert para.hyperparams == {
        "n_timesteps": BUDGET,
        "policy": "ParametricPolicy",
        "policy_kwargs": {"n_centres": 5},
        "n_episodes": 4,
    }
    # the defaults set: the constructor's defaults, at the env's budget from the zoo set
    defaults = resolve_config("rkhs_ac", TOY, config_dir, config_set="defaults")
    assert defaults.hyperparams == {"policy": "RKHSPolicy", "n_timesteps": BUDGET} and "defaults" in defaults.source
    assert resolve_config("ppo", TOY, config_dir, config_set="defaults").hyperparams["policy"] == "MlpPolicy"
    # the paper set reads the paper folder
    (config_dir / "paper").mkdir()
    (config_dir / "paper" / "rkhs2.yml").write_text(f"{TOY}:\n  n_timesteps: 40\n  max_centres: 3\n")
    paper = resolve_config("rkhs2", TOY, config_dir, config_set="paper")
    assert paper.hyperparams == {"n_timesteps": 40, "max_centres": 3} and "paper" in paper.source
    # PPO: rl_zoo3's tuned Pendulum-v1 entry, at the rkhs_ac budget; on Toy, SB3's defaults
    ppo = resolve_config("ppo", "rkhs/PendulumSwingup-v0", config_dir)
    assert "Pendulum-v1" in ppo.source and ppo.hyperparams["n_timesteps"] == 5000 and ppo.hyperparams["use_sde"] is True
    assert resolve_config("sac", TOY, config_dir, timesteps=77).hyperparams == {
        "policy": "MlpPolicy",
        "n_timesteps": 77,
    }
    jobs = budget_grid([2, 5], [("rkhs_ac", "zoo"), ("para", "zoo")], 2, config_dir)
    assert [(j.algo, j.budget, j.seed) for j in jobs][:3] == [("rkhs_ac", 2, 0), ("rkhs_ac", 2, 1), ("para", 2, 0)]
    assert jobs[0].hyperparams["max_centres"] == 2 and jobs[2].hyperparams["policy_kwargs"]["n_centres"] == 2
    assert jobs[0].csv_path(tmp_path) == tmp_path / "budget/toy/rkhs_ac/centres_2/seed_0.csv"
    # labels and evaluation seeds
    per_seed = env_grid([TOY], [("rkhs_ac", "defaults")], 2, config_dir, eval_seeding="per_seed")
    assert [j.name for j in per_seed] == ["toy/rkhs_ac-defaults/seed_0", "toy/rkhs_ac-defaults/seed_1"]
    assert [j.eval_seed for j in per_seed] == [EVAL_SEED, EVAL_SEED + 1]
    assert [j.eval_seed for j in jobs[:2]] == [EVAL_SEED, EVAL_SEED]
    # --first-seed: seeds K..K+N-1, named and evaluated as in a sweep that had started at 0
    later = env_grid([TOY], [("rkhs_ac", "defaults")], 2, config_dir, eval_seeding="per_seed", first_seed=1)
    assert [j.name for j in later] == ["toy/rkhs_ac-defaults/seed_1", "toy/rkhs_ac-defaults/seed_2"]
    assert later[0] == per_seed[1] and [j.eval_seed for j in later] == [EVAL_SEED + 1, EVAL_SEED + 2]
    assert [j.seed for j in budget_grid([2], [("rkhs_ac", "zoo")], 3, config_dir, first_seed=4)] == [4, 5, 6]
    with pytest.raises(ValueError, match="--first-seed must be a non-negative integer, got -1"):
        env_grid([TOY], [("rkhs_ac", "defaults")], 2, config_dir, first_seed=-1)


def test_bad_names_list_the_valid_ones(capsys):
    with pytest.raises(ValueError, match=r"toy .*mountaincar.* nor a registered Gymnasium id"):
        resolve_env("cartpole")
    assert resolve_env("Pendulum-v1") == "Pendulum-v1"
    with pytest.raises(ValueError, match="unknown config set 'tuned'"):
        resolve_algos(["rkhs_ac:tuned"])
    with pytest.raises(ValueError, match="valid: rkhs_ac, rkhs2, para, nat, parac, rkhs1, rkhs_sac, ppo, sac"):
        resolve_algos(["rkhs_ac", "dqn"])
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["paper", "--envs", "toy,cartpole", "--seeds", "1"])
    assert exit_info.value.code == 2 and "unknown env 'cartpole'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["report", "--results", "/nonexistent/results"])


def test_status_json_is_valid_json_with_a_spec(process_sweep):
    results, jobs, _, _ = process_sweep
    data = json.loads(jobs[0].status_path(results).read_text())
    assert data["config_source"] == jobs[0].source and data["spec"]["hyperparams"]["max_centres"] == 5


def test_a_controller_missing_from_algos_is_skipped_with_a_message(monkeypatch):
    import sb3_rkhs

    monkeypatch.delitem(sb3_rkhs.ALGOS, "rkhs1")
    assert resolve_algos(["rkhs_ac", "rkhs1"]) == ([("rkhs_ac", "zoo")], ["skipping rkhs1: not in sb3_rkhs.ALGOS yet"])


class _RandomLengthEnv(gym.Env):
    """1-D walk that terminates when |s| > 1, so episodes of different seeds have different lengths."""

    observation_space = gym.spaces.Box(-5.0, 5.0, (1,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s, self.t = float(self.np_random.uniform(-0.5, 0.5)), 0
        return np.array([self.s], dtype=np.float32), {}

    def step(self, action):
        self.s += 0.3 * float(action[0]) + float(self.np_random.normal(0.0, 0.3))
        self.t += 1
        reward = float(np.exp(-(self.s**2)))
        return np.array([self.s], dtype=np.float32), reward, abs(self.s) > 1.0, self.t >= 30, {}


def test_lockstep_evaluation_equals_episodes_run_one_after_another():
    """The batched evaluation (several envs in lockstep, one predict per step) gives the returns of a
    plain sequential loop written here, on episodes of different lengths, whatever the number of envs."""
    from stable_baselines3 import PPO

    from sb3_rkhs.experiments.curves import evaluate

    model = PPO("MlpPolicy", _RandomLengthEnv(), seed=3, n_steps=64, batch_size=64)
    gamma, seed, n = 0.9, 40, 23
    env = _RandomLengthEnv()
    undiscounted, discounted, lengths = [], [], []
    for episode in range(n):
        obs, _ = env.reset(seed=seed + episode)
        done, total, disc, t = False, 0.0, 0.0, 0
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action)
            total, disc, t = total + reward, disc + gamma**t * reward, t + 1
            done = terminated or truncated
        undiscounted.append(total)
        discounted.append(disc)
        lengths.append(t)
    assert len(set(lengths)) > 3  # the episodes really end at different steps
    expected = (np.mean(undiscounted), np.mean(discounted))
    for n_envs in (1, 5, 23, 40):
        got = evaluate(model, [_RandomLengthEnv() for _ in range(n_envs)], n, gamma, seed)
        np.testing.assert_allclose(got, expected, rtol=1e-6)
    np.testing.assert_allclose(evaluate(model, _RandomLengthEnv(), n, gamma, seed), expected, rtol=1e-6)
    with pytest.raises(ValueError, match="at least one"):
        evaluate(model, [], n, gamma, seed)


def _descendants(root: int, depth: int = 99) -> set[int]:
    """PIDs of the live descendants of ``root`` down to ``depth`` generations (from /proc)."""
    parents = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if fields[0] != "Z":
                parents[int(entry.name)] = int(fields[1])
    found, frontier = set(), {root}
    for _ in range(depth):
        frontier = {pid for pid, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def _alive(pid: int) -> bool:
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process tree from /proc")
def test_sigterm_stops_the_sweep_and_its_workers(tmp_path):
    """kill <driver> used to leave the pool's workers (children of the fork server) training on."""
    import signal
    import subprocess
    import sys
    import time

    (tmp_path / "configs").mkdir()
    (tmp_path / "configs" / "rkhs_ac.yml").write_text(
        f"{TOY}:\n  n_timesteps: 100000000\n  policy: 'RKHSPolicy'\n  max_centres: 5\n  n_episodes: 4\n"
    )
    script = (
        "from pathlib import Path\n"
        "from sb3_rkhs.experiments import env_grid, run_sweep\n"
        f"jobs = env_grid(['{TOY}'], [('rkhs_ac', 'zoo')], 2, Path(r'{tmp_path / 'configs'}'), "
        "eval_every=10**9, eval_episodes=1)\n"
        f"run_sweep(jobs, Path(r'{tmp_path / 'results'}'), workers=2)\n"
    )
    driver = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline, tree = time.time() + 120, set()
        while time.time() < deadline and driver.poll() is None:
            tree = _descendants(driver.pid)
            workers = tree - _descendants(driver.pid, depth=1)  # the fork server's children
            if len(workers) >= 2:
                break
            time.sleep(0.5)
        assert driver.poll() is None, driver.stderr.read().decode()
        assert len(workers) >= 2, f"the workers did not start: {tree}"
        time.sleep(3)  # let them get into their runs
        driver.send_signal(signal.SIGTERM)
        assert driver.wait(timeout=60) == 128 + signal.SIGTERM
        deadline = time.time() + 20
        while time.time() < deadline and any(_alive(pid) for pid in workers):
            time.sleep(0.2)
        assert not [pid for pid in workers if _alive(pid)], "workers still running after the sweep was killed"
    finally:
        if driver.poll() is None:
            driver.kill()
        for pid in _descendants(driver.pid) | tree:
            with contextlib.suppress(OSError, ProcessLookupError):
                os.kill(pid, signal.SIGKILL)

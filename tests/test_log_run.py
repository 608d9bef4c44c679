"""benchmarks/log_run.py: one sweep run trained with SB3's logger on, and the same run as the sweep's."""

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import torch
from threadpoolctl import threadpool_limits

from sb3_rkhs import RKHSActorCritic
from sb3_rkhs.experiments.configs import build_model, default_config_dir, resolve_config

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "log_run.py"
TOY = "rkhs/Toy-v0"


def test_log_run_logs_every_iteration_and_trains_the_runners_model(tmp_path):
    out = tmp_path / "run"
    refused = subprocess.run(
        [sys.executable, str(SCRIPT), "--env", TOY, "--set", "defaults"], capture_output=True, text=True, check=False
    )
    assert refused.returncode == 2 and "--out" in refused.stderr, "the output folder is required"
    done = subprocess.run(
        [
            sys.executable,
            str(SCRIPT),
            "--env",
            TOY,
            "--set",
            "defaults",
            "--seed",
            "3",
            "--timesteps",
            "600",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "600 env steps" in done.stdout
    with open(out / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) >= 2, "one row per iteration"
    assert {"train/sigma_fraction", "train/critic_r2", "train/n_centres", "time/total_timesteps"} <= set(rows[0])
    steps = [int(float(r["time/total_timesteps"])) for r in rows]
    assert steps == sorted(steps) and steps[-1] == 600

    # the sweep runner's model for the same (algo, env, set, seed), trained without a logger
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # single-threaded, as the script's run
    try:
        with threadpool_limits(limits=1):
            config = resolve_config("rkhs_ac", TOY, default_config_dir(), 600, config_set="defaults")
            built = build_model(config, 3)
            built.model.learn(built.n_timesteps)
    finally:
        torch.set_num_threads(threads)
    logged = RKHSActorCritic.load(out / "model.zip", device="cpu")
    obs = np.random.default_rng(0).uniform(-1.0, 1.0, size=(16, *logged.observation_space.shape))
    np.testing.assert_array_equal(
        logged.predict(obs, deterministic=True)[0], built.model.predict(obs, deterministic=True)[0]
    )


def test_checkpoints_are_saved_along_the_run_and_do_not_change_it(tmp_path):
    from sb3_rkhs import RKHSSAC

    def run(out: Path, *extra: str) -> subprocess.CompletedProcess:
        command = [sys.executable, str(SCRIPT), "--env", "Pendulum-v1", "--algo", "rkhs_sac", "--set", "defaults"]
        command += ["--seed", "1", "--timesteps", "400", "--out", str(out), *extra]
        return subprocess.run(command, capture_output=True, text=True, check=False)

    refused = run(tmp_path / "bad", "--checkpoint-every", "-5")
    assert refused.returncode == 2 and "--checkpoint-every" in refused.stderr
    assert run(tmp_path / "plain").returncode == 0
    assert run(tmp_path / "saved", "--checkpoint-every", "200").returncode == 0
    saved = sorted(p.name for p in (tmp_path / "saved" / "checkpoints").iterdir())
    assert saved == ["model_200_steps.zip", "model_400_steps.zip"]
    obs = np.random.default_rng(0).uniform(-1.0, 1.0, size=(16, 3))
    plain = RKHSSAC.load(tmp_path / "plain" / "model.zip", device="cpu").predict(obs, deterministic=True)[0]
    final = RKHSSAC.load(tmp_path / "saved" / "model.zip", device="cpu").predict(obs, deterministic=True)[0]
    last = RKHSSAC.load(tmp_path / "saved" / "checkpoints" / "model_400_steps.zip", device="cpu")
    early = RKHSSAC.load(tmp_path / "saved" / "checkpoints" / "model_200_steps.zip", device="cpu")
    np.testing.assert_array_equal(final, plain)  # saving along the run does not change it
    # SB3 calls the callback after each env step and before that step's gradient update, so the
    # checkpoint at 400 is the model one update before the end: near the final one, unlike step 200's
    gap_last = np.abs(last.predict(obs, deterministic=True)[0] - final).max()
    gap_early = np.abs(early.predict(obs, deterministic=True)[0] - final).max()
    assert gap_last < gap_early, (gap_last, gap_early)

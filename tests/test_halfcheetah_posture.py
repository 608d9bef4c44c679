"""benchmarks/halfcheetah_posture.py: the posture of HalfCheetah-v5 states, and the script on a saved model."""

import subprocess
import sys

import numpy as np
import pytest
from benchmark_scripts import BENCHMARKS, load_benchmark
from stable_baselines3 import SAC

SCRIPT = BENCHMARKS / "halfcheetah_posture.py"


def test_posture_counts_upside_down_states_by_the_pitch_unwrapped():
    script = load_benchmark("halfcheetah_posture")
    states = np.zeros((8, 17))
    # upright, tilted, on its back either way round, and a full turn (upright again)
    states[:, 1] = [0.0, 0.4, -1.2, np.pi, -np.pi + 0.1, 2 * np.pi, 3.0, 1.0]
    states[:, 8] = np.arange(8.0)
    found = script.posture(states)
    assert found.upside_down == pytest.approx(3 / 8)  # π, −π + 0.1 and 3.0 have cos < 0
    assert found.mean_pitch == pytest.approx(np.mean(states[:, 1]))
    assert found.mean_velocity == pytest.approx(3.5)
    assert not found.flipped
    states[:, 1] = np.pi  # all on its back
    assert script.posture(states).flipped
    with pytest.raises(ValueError, match=r"\(N, 17\) HalfCheetah-v5 observations"):
        script.posture(np.zeros((4, 11)))


def test_the_script_prints_the_posture_of_a_saved_model(tmp_path):
    model = SAC("MlpPolicy", "HalfCheetah-v5", seed=0, learning_starts=50, batch_size=16)
    model.learn(60)
    model.save(tmp_path / "sac.zip")
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--algo", "sac", "--episodes", "1", str(tmp_path / "sac.zip")],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "1 deterministic episodes, return " in done.stdout and "upside down on " in done.stdout
    assert done.stdout.strip().endswith(("upright", "flipped"))

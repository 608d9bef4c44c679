"""benchmarks/halfcheetah_flip_screen.py: the training rollouts' posture and the screen's report."""

import json
from types import SimpleNamespace

import numpy as np
import pytest
from benchmark_scripts import load_benchmark
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

script = load_benchmark("halfcheetah_flip_screen")


def filled_buffer(pitches: np.ndarray) -> ReplayBuffer:
    """A replay buffer holding one HalfCheetah-shaped transition per pitch, in order."""
    observation_space = spaces.Box(-np.inf, np.inf, (17,), np.float64)
    buffer = ReplayBuffer(100, observation_space, spaces.Box(-1, 1, (6,), np.float32), device="cpu")
    for pitch in pitches:
        obs = np.zeros((1, 17))
        obs[0, 1] = pitch
        buffer.add(obs, obs, np.zeros((1, 6)), np.zeros(1), np.zeros(1), [{}])
    return buffer


def test_the_rollout_record_covers_only_the_last_window_of_the_buffer():
    # 20 transitions on the back, then 10 with 3 of them on the back: a window of 10 sees 30%, not more
    pitches = np.concatenate([np.full(20, np.pi), [0.0] * 7 + [np.pi] * 3])
    recorder = script.RolloutPosture(every=10)
    recorder.model = SimpleNamespace(replay_buffer=filled_buffer(pitches), ep_info_buffer=[{"r": 5.0}, {"r": 7.0}])
    recorder.num_timesteps = 30
    recorder._on_step()
    recorder.num_timesteps = 31  # not a multiple of ``every``: no record
    recorder._on_step()
    assert len(recorder.records) == 1
    assert recorder.records[0]["upside_down"] == pytest.approx(0.3)
    assert recorder.records[0]["episode_return"] == pytest.approx(6.0)
    assert recorder.records[0]["steps"] == 30


def test_the_report_counts_the_seeds_whose_deterministic_policy_flipped(tmp_path, capsys):
    for seed, upside_down in [(0, 0.9), (1, 0.1), (2, 0.6)]:
        record = {
            "seed": seed,
            "timesteps": 4000,
            "rollouts": [{"steps": 2000, "upside_down": 0.5}, {"steps": 4000, "upside_down": upside_down}],
            "deterministic": {
                "return": 100.0,
                "upside_down": upside_down,
                "mean_velocity": 1.0,
                "flipped": upside_down > 0.5,
            },
        }
        (tmp_path / f"seed_{seed}.json").write_text(json.dumps(record))
    script.report(tmp_path)
    output = capsys.readouterr().out
    assert "2 of 3 seeds flipped" in output
    assert "seed 1: " in output and "upright" in output
    with pytest.raises(SystemExit, match="no seed_"):
        script.report(tmp_path / "empty")

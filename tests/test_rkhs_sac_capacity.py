"""benchmarks/rkhs_sac_capacity.py: imitating a teacher with RKHSSAC's function class."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from sb3_rkhs import RKHSSAC

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
PENDULUM = "Pendulum-v1"


def load_script():
    sys.path.insert(0, str(BENCHMARKS))  # the script imports its sibling rkhs_sac_coverage, as when run
    try:
        spec = importlib.util.spec_from_file_location("rkhs_sac_capacity", BENCHMARKS / "rkhs_sac_capacity.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(BENCHMARKS))
    return module


script = load_script()


@pytest.fixture(scope="module")
def teacher() -> RKHSSAC:
    """An RKHSSAC policy trained briefly on Pendulum-v1: a teacher its own function class can represent."""
    model = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0, max_centres=30, learning_starts=100)
    model.learn(500)
    return model


def test_the_targets_are_the_teachers_pre_squash_actions_clipped(teacher):
    states = script.random_action_states(PENDULUM, 40, seed=3)
    assert states.shape == (40, 3)
    np.testing.assert_array_equal(states, script.random_action_states(PENDULUM, 40, seed=3))  # seeded
    targets = script.pre_squash_targets(teacher, states)
    actor = teacher.policy.actor
    expected = np.arctanh(np.clip(np.tanh(actor.mean(states)), -script.ACTION_CLIP, script.ACTION_CLIP))
    np.testing.assert_allclose(targets, expected, rtol=1e-5, atol=1e-5)  # predict's float32 actions
    assert np.all(np.abs(targets) <= np.arctanh(script.ACTION_CLIP) + 1e-9)


def test_a_teacher_of_the_same_class_is_imitated_closely(teacher):
    _, teacher_returns = script.visited_states(teacher, PENDULUM, 2, 10_000)
    for statistics in ("random", "teacher"):
        rows = script.imitate(teacher, PENDULUM, {"max_centres": 60}, statistics, 1, 1, 2, seed=0)
        assert [n for n, _, _ in rows] == [200, 400]  # one episode of states per round, aggregated
        errors = [e for _, e, _ in rows]
        assert max(errors) < 0.01, errors  # the teacher's actions have a standard deviation near 0.15
        assert abs(rows[-1][2] - np.mean(teacher_returns)) < 0.1 * abs(np.mean(teacher_returns)), rows

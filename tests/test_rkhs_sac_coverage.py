"""benchmarks/rkhs_sac_coverage.py: a trained RKHSSAC actor's dictionary reach, against brute force."""

import subprocess
import sys

import numpy as np
import pytest
from benchmark_scripts import BENCHMARKS, load_benchmark

from sb3_rkhs import RKHSSAC

SCRIPT = BENCHMARKS / "rkhs_sac_coverage.py"


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    model = RKHSSAC("RKHSSACPolicy", "Pendulum-v1", seed=0, learning_starts=100, centre_interval=5)
    model.learn(400)
    path = tmp_path_factory.mktemp("coverage") / "model.zip"
    model.save(path)
    return model, path


def test_coverage_matches_brute_force(trained):
    script = load_benchmark("rkhs_sac_coverage")
    model, _ = trained
    actor = model.actor
    rng = np.random.default_rng(0)
    centres = actor.centres_array()
    states = np.vstack([rng.normal(size=(30, 3)), centres[:2]])
    states[0, 2] = actor.feature_mean[2].item() + 6.0 * actor.feature_std[2].item()  # beyond 5 sd in dim 2
    cover = script.coverage(actor, states)
    bandwidth = actor.bandwidth.numpy()
    # max_i exp(−½ Σ_k ((s_k − c_ik) / b_k)²), one state and one centre at a time
    brute = [max(np.exp(-0.5 * np.sum(((s - c) / bandwidth) ** 2)) for c in centres) for s in states]
    np.testing.assert_allclose(cover.nearest, brute, rtol=1e-10)
    assert cover.nearest[-2:] == pytest.approx([1.0, 1.0]), "a centre's own state is at kernel value 1"
    brute_centres = [max(np.exp(-0.5 * np.sum(((c - o) / bandwidth) ** 2)) for o in np.delete(centres, i, 0))
                     for i, c in enumerate(centres)]  # fmt: skip
    np.testing.assert_allclose(cover.centre_nearest, brute_centres, rtol=1e-10)
    np.testing.assert_allclose(cover.kernel_part + cover.linear_part, actor.mean(states), atol=1e-12)
    standardised = (states - actor.feature_mean.numpy()) / actor.feature_std.numpy()
    expected_clipped = [np.mean(np.abs(standardised[:, j]) > 5.0) for j in range(3)]
    np.testing.assert_allclose(cover.clipped, expected_clipped)
    assert cover.clipped[2] >= 1 / len(states)
    np.testing.assert_allclose(cover.spread, states.std(axis=0) / actor.feature_std.numpy())


def test_coverage_refuses_an_untrained_actor():
    script = load_benchmark("rkhs_sac_coverage")
    model = RKHSSAC("RKHSSACPolicy", "Pendulum-v1", seed=0)
    with pytest.raises(ValueError, match="at least 2 centres"):
        script.coverage(model.actor, np.zeros((4, 3)))


def test_the_script_prints_the_figures_of_a_saved_model(trained):
    _, path = trained
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--env", "Pendulum-v1", "--episodes", "1", str(path)],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "1 deterministic episodes of Pendulum-v1, 200 states" in done.stdout
    assert "max_i k(c_i, s) on visited states: q10" in done.stdout
    assert "return with the kernel part removed (the linear part alone): " in done.stdout
    refused = subprocess.run(
        [sys.executable, str(SCRIPT), "--env", "Pendulum-v1", "--episodes", "0", str(path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert refused.returncode != 0 and "--episodes must be at least 1" in refused.stderr

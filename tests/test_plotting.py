"""The TensorBoard pictures of a kernel policy: its mean function with the centres marked, the slice through
a high-dimensional state, the plot ranges, and the coefficient-norm histogram (``sb3_rkhs.common.plotting``)."""

import numpy as np
import pytest
from gymnasium import spaces

import sb3_rkhs  # noqa: F401  (registers the envs)
from sb3_rkhs import RKHSActorCritic, RKHSPolicy
from sb3_rkhs.common import plotting
from sb3_rkhs.expansion import KernelExpansion

TOY = "rkhs/Toy-v0"


def test_policy_plots_need_a_tensorboard_output(tmp_path, monkeypatch):
    references = []

    def fake_image(policy: RKHSPolicy, reference: np.ndarray) -> np.ndarray:
        references.append(reference)
        return np.zeros((4, 4, 3), np.uint8)

    monkeypatch.setattr(plotting, "policy_mean_image", fake_image)
    RKHSActorCritic("RKHSPolicy", TOY, n_episodes=2, plot_interval=2, seed=0).learn(200)
    assert references == []  # no TensorBoard output: nothing is drawn

    RKHSActorCritic("RKHSPolicy", TOY, n_episodes=2, plot_interval=2, seed=0, tensorboard_log=str(tmp_path)).learn(200)
    assert len(references) == 3  # 5 iterations of 40 steps: drawn at iterations 1, 3 and 5
    assert all(np.array_equal(reference, [0.0]) for reference in references)  # Toy's start state s0 = 0


@pytest.mark.parametrize("off", [None, 0])
def test_plot_interval_can_be_disabled(off):
    assert not RKHSActorCritic("RKHSPolicy", TOY, plot_interval=off).plot_interval


def assert_rgb(image: np.ndarray) -> None:
    assert image.ndim == 3 and image.shape[2] == 3 and image.dtype == np.uint8
    assert image.shape[0] >= 100 and image.shape[1] >= 100
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 10  # a picture, not a flat fill


def test_plot_1d_line():
    centres = np.array([[-2.0], [1.0], [3.0]])
    kwargs = dict(low=[-4.0], high=[4.0], centres=centres, action_low=np.array([-1.0]), action_high=np.array([1.0]))
    rising = plotting.mean_function_image(lambda s: np.tanh(s), **kwargs)
    falling = plotting.mean_function_image(lambda s: -np.tanh(s), **kwargs)
    unmarked = plotting.mean_function_image(lambda s: np.tanh(s), **{**kwargs, "centres": np.zeros((0, 1))})
    assert_rgb(rising)
    assert not np.array_equal(rising, falling)  # the curve is drawn
    assert not np.array_equal(rising, unmarked)  # the centres are marked


def test_plot_2d_heatmap_one_panel_per_action():
    one = plotting.mean_function_image(lambda s: s[:, :1], [-1.0, -1.0], [1.0, 1.0], np.zeros((2, 2)))
    two = plotting.mean_function_image(lambda s: s, [-1.0, -1.0], [1.0, 1.0], np.zeros((2, 2)))
    assert_rgb(one)
    assert_rgb(two)
    assert two.shape[1] > 1.5 * one.shape[1]  # a second panel for the second action dimension
    flipped = plotting.mean_function_image(lambda s: -s[:, :1], [-1.0, -1.0], [1.0, 1.0], np.zeros((2, 2)))
    assert not np.array_equal(one, flipped)


def test_plot_13d_slice_through_the_reference_state():
    """A quadcopter-shaped RKHSPolicy: the slice spans the dims the centres spread along and follows the reference."""
    observation_space = spaces.Box(-np.ones(13, np.float32), np.ones(13, np.float32))
    action_space = spaces.Box(-3 * np.ones(3, np.float32), 3 * np.ones(3, np.float32))
    policy = RKHSPolicy(observation_space, action_space, bandwidth="range", linear=False)
    rng = np.random.default_rng(0)
    centres = rng.uniform(-0.1, 0.1, (8, 13))
    centres[:, [4, 9]] = rng.uniform(-1, 1, (8, 2))  # the centres spread along dims 4 and 9
    policy.expansion = KernelExpansion(policy.kernel, centres, rng.normal(size=(8, 3)))
    assert plotting.slice_dimensions(centres, policy.bandwidth) == (4, 9)
    assert_rgb(plotting.policy_mean_image(policy, np.zeros(13)))

    # without centres the slice is over dims (0, 1); moving the reference along held dim 5 changes only the heatmap
    space = (observation_space.low, observation_space.high, np.zeros((0, 13)))
    actions = {"action_low": -3 * np.ones(3), "action_high": 3 * np.ones(3)}
    at_zero = plotting.mean_function_image(policy.mean, *space, reference=np.zeros(13), **actions)
    shifted = np.zeros(13)
    shifted[5] = 0.1
    moved = plotting.mean_function_image(policy.mean, *space, reference=shifted, **actions)
    assert_rgb(at_zero)
    assert not np.array_equal(at_zero, moved)


def test_plot_ranges_and_slice_fallback():
    low, high = np.array([-1.0, -np.inf]), np.array([1.0, np.inf])
    centres = np.array([[0.0, 2.0], [0.5, 5.0]])
    lo, hi = plotting.plot_ranges(low, high, centres, reference=np.array([0.0, 1.0]), bandwidth=np.array([1.0, 0.5]))
    np.testing.assert_allclose(lo, [-1.0, 0.0])  # bounded; data min 1 − 2 × 0.5
    np.testing.assert_allclose(hi, [1.0, 6.0])  # bounded; data max 5 + 2 × 0.5
    assert plotting.slice_dimensions(np.ones((1, 5))) == (0, 1)


def test_coefficient_norms():
    np.testing.assert_allclose(plotting.coefficient_norms(np.array([[3.0, 4.0], [0.0, -2.0]])), [5.0, 2.0])
    with pytest.raises(ValueError, match="2-D"):
        plotting.coefficient_norms(np.ones(3))

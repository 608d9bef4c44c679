"""Tests of the Toy, MountainCar and PendulumSwingup environments.

Expected values are written out by hand from the tasks' published equations, never computed with the
environments' own helper functions.
"""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import sb3_rkhs.envs  # noqa: F401  (registers the rkhs/* ids)
from sb3_rkhs.envs._validation import check_action, check_state
from sb3_rkhs.envs.pendulum import wrap_angle

HORIZONS = {"rkhs/Toy-v0": 20, "rkhs/MountainCar-v0": 100, "rkhs/PendulumSwingup-v0": 400}
ENV_IDS = list(HORIZONS)

# Both checkers recommend a [-1, 1] action box. The task fixes the pendulum's action as the
# torque u in [-3, 3] (as Gymnasium's own Pendulum keeps its [-2, 2] torque), so for that env
# alone this advice cannot be followed; every other warning fails the test.
UNFIXABLE = {"rkhs/PendulumSwingup-v0": ("symmetric and normalized",)}


def _recorded_warnings(env_id, check):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check()
    allowed = UNFIXABLE.get(env_id, ())
    return [str(w.message) for w in caught if not any(text in str(w.message) for text in allowed)]


def _step(env, action):
    return env.step(np.asarray(action, dtype=np.float32))


# ----------------------------------------------------------------------------- API and checkers


@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_checker_passes_without_warnings(env_id, render_mode):
    env = gym.make(env_id, render_mode=render_mode)
    assert _recorded_warnings(env_id, lambda: gym_check_env(env.unwrapped)) == []


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_checker_passes_without_warnings(env_id):
    env = gym.make(env_id)
    assert _recorded_warnings(env_id, lambda: sb3_check_env(env)) == []


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_step_types_and_bounds(env_id):
    env = gym.make(env_id)
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and env.observation_space.dtype == np.float32
    assert env.observation_space.low.dtype == np.float32 and env.observation_space.high.dtype == np.float32
    for _ in range(HORIZONS[env_id]):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert obs.dtype == np.float32 and env.observation_space.contains(obs)
        assert type(reward) is float and 0.0 <= reward <= 1.0
        assert type(terminated) is bool and type(truncated) is bool


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_episode_is_truncated_at_the_horizon_and_never_terminates(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    for t in range(1, HORIZONS[env_id] + 1):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert terminated is False
        assert truncated is (t == HORIZONS[env_id])


# ----------------------------------------------------------------------------- reproducibility


def _rollout(env_id, seed, actions):
    env = gym.make(env_id)
    obs, _ = env.reset(seed=seed)
    trajectory, rewards = [obs], []
    for a in actions:
        obs, reward, *_ = env.step(a)
        trajectory.append(obs)
        rewards.append(reward)
    return np.array(trajectory), np.array(rewards)


@pytest.mark.reproducibility
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_same_trajectory_different_seed_different_noise(env_id):
    space = gym.make(env_id).action_space
    space.seed(11)
    actions = [space.sample() for _ in range(30)]
    obs_a, rew_a = _rollout(env_id, 5, actions)
    obs_b, rew_b = _rollout(env_id, 5, actions)
    obs_c, _ = _rollout(env_id, 6, actions)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(rew_a, rew_b)
    assert np.all(obs_a[0] == obs_c[0])  # s0 is fixed
    assert np.all(obs_a[1] != obs_c[1])  # the noise differs from the first step on
    assert np.mean(np.all(obs_a[1:] != obs_c[1:], axis=1)) > 0.9


def test_reset_with_seed_restarts_the_noise_stream():
    env = gym.make("rkhs/Toy-v0")
    env.reset(seed=9)
    first = [_step(env, [0.0])[0] for _ in range(5)]
    env.reset(seed=9)
    second = [_step(env, [0.0])[0] for _ in range(5)]
    np.testing.assert_array_equal(first, second)


# ----------------------------------------------------------------------------- Toy dynamics


def test_toy_noise_free_step_matches_formula():
    env = gym.make("rkhs/Toy-v0", noise_std=0.0)
    env.reset(seed=0)
    env.unwrapped.state = np.array([1.5])
    obs, reward, *_ = _step(env, [0.7])
    assert obs[0] == pytest.approx(2.2, abs=1e-6)
    assert reward == pytest.approx(math.exp(-1.5))  # the state before the move: exp(-|1.5 - 3|)
    obs, reward, *_ = _step(env, [-0.2])
    assert obs[0] == pytest.approx(2.0, abs=1e-6)
    assert reward == pytest.approx(math.exp(-0.8))


def test_toy_starts_at_zero():
    obs, _ = gym.make("rkhs/Toy-v0").reset(seed=1)
    assert obs.tolist() == [0.0]


@pytest.mark.parametrize("start, action", [(3.6, 0.9), (-3.5, -1.0)])
def test_toy_resets_to_zero_when_leaving_the_segment(start, action):
    env = gym.make("rkhs/Toy-v0", noise_std=0.0)
    env.reset(seed=0, options={"state": [start]})
    obs, *_ = _step(env, [action])
    assert obs[0] == 0.0


def test_toy_reaching_the_bound_exactly_is_not_leaving():
    env = gym.make("rkhs/Toy-v0", noise_std=0.0)
    env.reset(seed=0, options={"state": [3.5]})
    obs, *_ = _step(env, [0.5])
    assert obs[0] == 4.0


def test_toy_clips_actions_to_the_box():
    env = gym.make("rkhs/Toy-v0", noise_std=0.0)
    env.reset(seed=0)
    obs, *_ = _step(env, [5.0])
    assert obs[0] == 1.0


def test_toy_noise_has_the_spec_scale():
    env = gym.make("rkhs/Toy-v0").unwrapped
    env.reset(seed=123)
    increments = []
    for _ in range(4000):
        env.state = np.array([0.0])
        increments.append(env.step(np.array([0.0], dtype=np.float32))[0][0])
    assert np.mean(increments) == pytest.approx(0.0, abs=0.005)
    assert np.std(increments) == pytest.approx(0.05, rel=0.05)


# ----------------------------------------------------------------------------- MountainCar dynamics


def test_mountain_car_starts_at_rest_in_the_valley():
    obs, _ = gym.make("rkhs/MountainCar-v0").reset(seed=2)
    np.testing.assert_array_equal(obs, np.array([-0.5, 0.0], dtype=np.float32))


def test_mountain_car_noise_free_step_matches_formula():
    env = gym.make("rkhs/MountainCar-v0", noise_std=0.0)
    env.reset(seed=0)
    env.unwrapped.state = np.array([-0.3, 0.02])
    obs, reward, *_ = _step(env, [0.5])
    assert obs[0] == pytest.approx(-0.3 + 0.02, abs=1e-7)
    assert obs[1] == pytest.approx(0.02 + 0.001 * 0.5 - 0.0025 * math.cos(3 * -0.3), abs=1e-8)
    assert reward == pytest.approx(math.exp(-8 * (-0.3 - 0.6) ** 2))


def test_mountain_car_stops_at_the_left_wall():
    env = gym.make("rkhs/MountainCar-v0", noise_std=0.0)
    env.reset(seed=0, options={"state": [-1.18, -0.05]})
    obs, *_ = _step(env, [-1.0])
    np.testing.assert_array_equal(obs, np.array([-1.2, 0.0], dtype=np.float32))


def test_mountain_car_stops_at_the_right_wall():
    env = gym.make("rkhs/MountainCar-v0", noise_std=0.0)
    env.reset(seed=0, options={"state": [0.68, 0.05]})
    obs, *_ = _step(env, [1.0])
    np.testing.assert_array_equal(obs, np.array([0.7, 0.0], dtype=np.float32))


def test_mountain_car_clips_the_velocity():
    env = gym.make("rkhs/MountainCar-v0", noise_std=0.0)
    env.reset(seed=0, options={"state": [0.6, 0.0695]})
    obs, *_ = _step(env, [1.0])  # 0.0695 + 0.001 - 0.0025 cos(1.8) = 0.0711 > 0.07
    assert obs[0] == pytest.approx(0.6695, abs=1e-6)
    assert obs[1] == np.float32(0.07)


def test_mountain_car_noise_has_the_spec_scale():
    env = gym.make("rkhs/MountainCar-v0").unwrapped
    env.reset(seed=7)
    x0, v0 = -0.5, 0.0
    noise = []
    for _ in range(4000):
        env.state = np.array([x0, v0])
        x, v = env.step(np.array([0.0], dtype=np.float32))[0]
        noise.append((x - (x0 + v0), v - (v0 - 0.0025 * math.cos(3 * x0))))
    noise = np.array(noise)
    np.testing.assert_allclose(noise.std(axis=0), [0.02, 0.002], rtol=0.05)
    assert abs(np.corrcoef(noise.T)[0, 1]) < 0.1  # eps1 and eps2 are independent


# ----------------------------------------------------------------------------- Pendulum dynamics


def _pendulum_step_by_hand(theta, omega, u, semi_implicit=True):
    """Two noise-free Euler sub-steps of dt = 0.05 with m = l = 1, g = 9.81, mu = 0.01."""
    for _ in range(2):
        omega_dot = u - 0.01 * omega + 9.81 * math.sin(theta)
        new_omega = omega + 0.05 * omega_dot
        theta = theta + 0.05 * (new_omega if semi_implicit else omega)
        omega = new_omega
    return theta, omega


def test_pendulum_starts_hanging_at_minus_pi():
    env = gym.make("rkhs/PendulumSwingup-v0")
    obs, _ = env.reset(seed=0)
    assert env.unwrapped.state.tolist() == [-math.pi, 0.0]
    assert obs[0] == np.float32(-math.pi)


@pytest.mark.parametrize("integrator, semi_implicit", [("semi_implicit", True), ("explicit", False)])
def test_pendulum_noise_free_step_matches_formula(integrator, semi_implicit):
    env = gym.make("rkhs/PendulumSwingup-v0", noise_std=0.0, integrator=integrator)
    env.reset(seed=0, options={"state": [0.3, -1.0]})
    obs, reward, *_ = _step(env, [2.0])
    theta, omega = _pendulum_step_by_hand(0.3, -1.0, 2.0, semi_implicit)
    np.testing.assert_allclose(obs, [theta, omega], atol=1e-6)
    assert reward == pytest.approx(math.exp(-0.5 * 0.3**2))


def test_pendulum_integrators_differ():
    results = []
    for integrator in ("semi_implicit", "explicit"):
        env = gym.make("rkhs/PendulumSwingup-v0", noise_std=0.0, integrator=integrator)
        env.reset(seed=0, options={"state": [0.3, -1.0]})
        results.append(_step(env, [2.0])[0])
    assert not np.allclose(results[0], results[1], atol=1e-4)


def test_pendulum_rejects_unknown_integrator():
    with pytest.raises(ValueError, match="integrator"):
        gym.make("rkhs/PendulumSwingup-v0", integrator="rk4")


def test_pendulum_wraps_the_angle():
    env = gym.make("rkhs/PendulumSwingup-v0", noise_std=0.0)
    env.reset(seed=0, options={"state": [3.1, 5.0]})
    obs, reward, *_ = _step(env, [0.0])
    theta, omega = _pendulum_step_by_hand(3.1, 5.0, 0.0)
    assert theta > math.pi  # the unwrapped angle went over the top
    assert obs[0] == pytest.approx(theta - 2 * math.pi, abs=1e-6)
    assert obs[1] == pytest.approx(omega, abs=1e-5)
    assert reward == pytest.approx(math.exp(-0.5 * 3.1**2))


def test_wrap_angle_lands_in_the_half_open_interval():
    angles = np.array([-math.pi, math.pi, 3 * math.pi, -3 * math.pi, 0.5, 7.0, np.nextafter(-math.pi, -4.0)])
    expected = [-math.pi, -math.pi, -math.pi, -math.pi, 0.5, 7.0 - 2 * math.pi, -math.pi]
    wrapped = wrap_angle(angles)
    np.testing.assert_allclose(wrapped, expected, rtol=0, atol=1e-12)
    # just below -pi, (theta + pi) mod 2 pi rounds up to exactly 2 pi; the result must still be < pi
    assert np.all((wrapped >= -math.pi) & (wrapped < math.pi))


def test_pendulum_reset_option_wraps_pi_to_minus_pi():
    env = gym.make("rkhs/PendulumSwingup-v0")
    obs, _ = env.reset(seed=0, options={"state": [math.pi, 0.0]})
    assert env.unwrapped.state[0] == -math.pi and obs[0] == np.float32(-math.pi)


def test_pendulum_clips_the_angular_velocity():
    env = gym.make("rkhs/PendulumSwingup-v0", noise_std=0.0)
    env.reset(seed=0, options={"state": [1.5, 4 * math.pi - 0.1]})
    obs, *_ = _step(env, [3.0])
    assert obs[1] == np.float32(4 * math.pi)


@pytest.mark.parametrize("integrator, stays_down", [("semi_implicit", True), ("explicit", False)])
def test_constant_full_torque_cannot_lift_the_pendulum_above_horizontal(integrator, stays_down):
    env = gym.make("rkhs/PendulumSwingup-v0", noise_std=0.0, integrator=integrator)
    obs, _ = env.reset(seed=0)
    angles = [obs[0]]
    truncated = False
    while not truncated:
        obs, _, _, truncated, _ = _step(env, [3.0])
        angles.append(obs[0])
    assert len(angles) == 401
    # semi-implicit Euler keeps the swing bounded; the explicit update gains energy and spins up
    assert bool(np.all(np.abs(angles) >= math.pi / 2)) is stays_down


def test_pendulum_noise_has_the_spec_scale():
    # one sub-step from rest upright without torque: omega' = 2 eps2, theta' = omega' dt + eps1
    env = gym.make("rkhs/PendulumSwingup-v0", n_substeps=1).unwrapped
    env.reset(seed=4)
    samples = []
    for _ in range(4000):
        env.state = np.array([0.0, 0.0])
        samples.append(env.step(np.array([0.0], dtype=np.float32))[0])
    samples = np.array(samples, dtype=np.float64)
    eps2 = samples[:, 1] / 2
    eps1 = samples[:, 0] - samples[:, 1] * 0.05
    np.testing.assert_allclose([eps1.std(), eps2.std()], [0.02, 0.02], rtol=0.05)


# ----------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_wrong_shape_action_raises_naming_the_expected_shape(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"expected \(1,\)"):
        env.step(np.zeros(2, dtype=np.float32))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_non_finite_action_raises_and_leaves_the_state_unchanged(env_id, bad):
    env = gym.make(env_id)
    env.reset(seed=0)
    _step(env, [0.5])
    before = env.unwrapped.state.copy()
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(np.array([bad], dtype=np.float32))
    np.testing.assert_array_equal(env.unwrapped.state, before)
    # nor was the noise stream consumed: the next step matches an env that never saw the bad action
    twin = gym.make(env_id)
    twin.reset(seed=0)
    _step(twin, [0.5])
    np.testing.assert_array_equal(_step(env, [0.5])[0], _step(twin, [0.5])[0])


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_scalar_action_is_accepted(env_id):
    env, twin = gym.make(env_id).unwrapped, gym.make(env_id).unwrapped
    env.reset(seed=0)
    twin.reset(seed=0)
    np.testing.assert_array_equal(env.step(0.5)[0], twin.step(np.array([0.5], dtype=np.float32))[0])


@pytest.mark.parametrize(
    "env_id, state",
    [
        ("rkhs/Toy-v0", [4.5]),
        ("rkhs/MountainCar-v0", [0.0, 0.1]),
        ("rkhs/PendulumSwingup-v0", [0.0, 13.0]),
        ("rkhs/MountainCar-v0", [0.0]),
    ],
)
def test_reset_rejects_a_bad_state_option(env_id, state):
    with pytest.raises(ValueError):
        gym.make(env_id).reset(seed=0, options={"state": state})


def test_check_action_contract():
    box1 = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
    for scalar in (0.25, np.float32(0.25), np.array(0.25)):
        out = check_action(scalar, box1)
        assert out.dtype == np.float64 and out.shape == (1,) and out[0] == 0.25
    box2 = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
    with pytest.raises(ValueError, match=r"action has shape \(\), expected \(2,\)"):
        check_action(0.25, box2)
    with pytest.raises(ValueError, match=r"action has shape \(3,\), expected \(2,\)"):
        check_action([0.0, 0.0, 0.0], box2)
    with pytest.raises(ValueError, match=r"action contains NaN or inf: \[nan\]"):
        check_action([np.nan], box1)
    given = np.array([0.5, 2.0], dtype=np.float32)
    out = check_action(given, box2)
    assert out.tolist() == [0.5, 2.0]  # not clipped
    out[0] = 9.0
    assert given[0] == 0.5  # a copy, never the caller's array


def test_check_state_rejects_out_of_bounds():
    box = gym.spaces.Box(np.array([-1.0]), np.array([1.0]), dtype=np.float64)
    assert check_state(1.0, box).tolist() == [1.0]
    with pytest.raises(ValueError, match="outside the bounds"):
        check_state([1.5], box)


# ----------------------------------------------------------------------------- rendering


@pytest.mark.parametrize(
    "env_id, first, second",
    [
        ("rkhs/Toy-v0", [0.0], [3.0]),
        ("rkhs/MountainCar-v0", [-0.5, 0.0], [0.5, 0.0]),
        ("rkhs/PendulumSwingup-v0", [-math.pi, 0.0], [0.0, 0.0]),
    ],
)
def test_rgb_array_frames_follow_the_state(env_id, first, second):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0, options={"state": first})
    frame_a = env.render()
    env.reset(seed=0, options={"state": second})
    frame_b = env.render()
    for frame in (frame_a, frame_b):
        assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8
        assert frame.ndim == 3 and frame.shape[2] == 3 and frame.shape[0] > 0 and frame.shape[1] > 0
        assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 1  # something is drawn
    assert frame_a.shape == frame_b.shape
    assert np.count_nonzero(np.any(frame_a != frame_b, axis=2)) > 50
    _step(env, env.action_space.high)
    assert not np.array_equal(env.render(), frame_b)


def test_render_without_mode_returns_none():
    env = gym.make("rkhs/Toy-v0").unwrapped
    env.reset(seed=0)
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        assert env.render() is None

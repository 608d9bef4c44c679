"""Tests of the QRSim Pelican port (sb3_rkhs.envs.quadcopter_dynamics) and of rkhs/Quadcopter-v0."""

import copy
import math
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import sb3_rkhs.envs  # noqa: F401  (registers the rkhs/* ids)
from sb3_rkhs.envs.quadcopter import QuadcopterEnv
from sb3_rkhs.envs.quadcopter_dynamics import (
    DEFAULT_PARAMS,
    QuadcopterParams,
    dcm,
    hover_state,
    initial_pid_state,
    mdp_step,
    ned_velocity,
    out_of_limits,
    pelican_derivatives,
    pelican_step,
    pid_control,
)

# The Pelican constants, written out again so that the reference formulas below do
# not depend on the module under test.
SPEC = dict(
    Kpq0=-3.25060e-4,
    Kpq1=179.797,
    Kpq2=-24.3536,
    Kr0=-4.81783e-3,
    Kr1=-5.08944,
    Kuv=-0.497391,
    Kw=-1.35341,
    Cth0=0.663881,
    Cth1=7.44649e-4,
    Cth2=2.39855e-6,
    Cvb0=-18.0007,
    Cvb1=4.23754,
    tau0=3.07321,
    tau1=46.8004,
    m=1.68,
    g=9.81,
)
DT = 0.02
SCALE = (-2291.83, -2291.83, 4097.0, -460.372, 1.0)
U_LOW, U_HIGH = (-0.9, -0.9, 0.0, -4.5, 9.0), (0.9, 0.9, 1.0, 4.5, 12.0)
MG = SPEC["m"] * SPEC["g"]
HOVER_CONTROLS = np.array([0.0, 0.0, 0.59, 0.0, 12.0])


def reference_derivatives(x, u, noise):
    """The Pelican ODE for one state, in scalar Python."""
    px, py, pz, phi, th, psi, uu, vv, ww, p, q, r, F = (float(a) for a in x)
    pt, rl, thr, ya, vb = (min(max(float(a), lo), hi) * s for a, lo, hi, s in zip(u, U_LOW, U_HIGH, SCALE, strict=True))
    c, s = math.cos, math.sin
    D = [
        [c(th) * c(psi), c(th) * s(psi), -s(th)],
        [-c(phi) * s(psi) + s(phi) * s(th) * c(psi), c(phi) * c(psi) + s(phi) * s(th) * s(psi), s(phi) * c(th)],
        [s(phi) * s(psi) + c(phi) * s(th) * c(psi), -s(phi) * c(psi) + c(phi) * s(th) * s(psi), c(phi) * c(th)],
    ]
    k = SPEC
    dphi = p + (q * s(phi) + r * c(phi)) * math.tan(th)
    dth = q * c(phi) - r * s(phi)
    dpsi = (q * s(phi) + r * c(phi)) / c(th)
    dp = k["Kpq1"] * (k["Kpq0"] * rl - phi) + k["Kpq2"] * p
    if abs(p) > math.radians(150) and dp * p > 0:
        dp = 0.0
    dq = k["Kpq1"] * (k["Kpq0"] * pt - th) + k["Kpq2"] * q
    if abs(q) > math.radians(150) and dq * q > 0:
        dq = 0.0
    dr = k["Kr0"] * ya + k["Kr1"] * r
    dpos = [sum(D[j][i] * (uu, vv, ww)[j] for j in range(3)) for i in range(3)]
    dF = k["Cth0"] + k["Cth1"] * thr + k["Cth2"] * thr**2 - F
    if thr < 300:
        dFth = k["tau0"] * dF
    else:
        tau = dF / DT if abs(dF) < k["tau1"] * DT else math.copysign(k["tau1"], dF)
        FM = k["Cvb0"] + k["Cvb1"] * vb
        dFth = (FM - F) / DT if F + tau * DT > FM else tau
    gb = [D[i][2] * k["g"] for i in range(3)]
    du = -q * ww + r * vv + gb[0] + k["Kuv"] * uu + noise[0]
    dv = -r * uu + p * ww + gb[1] + k["Kuv"] * vv + noise[1]
    dw = -p * vv + q * uu + gb[2] - (F + dFth * DT) / k["m"] + k["Kw"] * ww + noise[2]
    return np.array([*dpos, dphi, dth, dpsi, du, dv, dw, dp + noise[3], dq + noise[4], dr + noise[5], dFth])


def record_warnings(fn):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fn()
    return [str(w.message) for w in caught]


# ---------------------------------------------------------------- Gymnasium / SB3 API


@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
def test_env_checkers_pass_without_warnings(render_mode):
    env = gym.make("rkhs/Quadcopter-v0", render_mode=render_mode)
    messages = record_warnings(lambda: (gym_check_env(env.unwrapped), sb3_check_env(env)))
    # Both checkers recommend a [-1, 1] action box; the task fixes the action to a desired velocity
    # in [-3, 3]^3 m/s, so that recommendation cannot be followed.
    unexpected = [m for m in messages if not re.search(r"symmetric and normalized", m)]
    assert unexpected == []
    assert env.spec.max_episode_steps == 50


def test_spaces_and_return_types():
    env = gym.make("rkhs/Quadcopter-v0")
    obs, info = env.reset(seed=0)
    assert env.action_space.dtype == np.float32 and env.action_space.shape == (3,)
    np.testing.assert_array_equal(env.action_space.high, 3.0)
    assert obs.dtype == np.float32 and obs.shape == (13,) and env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert type(reward) is float and 0.0 <= reward <= 1.0
    assert type(terminated) is bool and type(truncated) is bool
    assert env.observation_space.contains(obs)


def test_episode_is_truncated_after_50_steps():
    env = gym.make("rkhs/Quadcopter-v0")
    env.reset(seed=0)
    flags = [env.step(np.zeros(3, np.float32))[2:4] for _ in range(50)]
    assert flags[-1] == (False, True)
    assert all(f == (False, False) for f in flags[:-1])


def test_reset_starts_in_noisy_hover():
    env = QuadcopterEnv()
    starts = np.array([env.reset(seed=s)[0] for s in range(200)], dtype=np.float64)
    np.testing.assert_allclose(starts[:, 12], MG, rtol=1e-6)
    np.testing.assert_array_equal(starts[:, 3:12], 0.0)
    np.testing.assert_allclose(starts[:, 0:3].mean(axis=0), [0.0, 0.0, -10.0], atol=0.03)
    np.testing.assert_allclose(starts[:, 0:3].std(axis=0), 0.1, rtol=0.2)


# ---------------------------------------------------------------- reproducibility


def rollout(seed, actions, **kwargs):
    env = gym.make("rkhs/Quadcopter-v0", **kwargs)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        observations.append(obs)
        rewards.append(reward)
    return np.array(observations), np.array(rewards)


@pytest.mark.reproducibility
def test_same_seed_same_trajectory_different_seed_different():
    actions = np.random.default_rng(0).uniform(-3, 3, size=(30, 3)).astype(np.float32)
    obs_a, rew_a = rollout(7, actions)
    obs_b, rew_b = rollout(7, actions)
    obs_c, rew_c = rollout(8, actions)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(rew_a, rew_b)
    assert not np.allclose(obs_a, obs_c)
    assert not np.allclose(rew_a, rew_c)


def test_noise_is_the_only_randomness():
    actions = np.full((10, 3), 0.5, dtype=np.float32)
    quiet = dict(noise_std=0.0, start_position_std=0.0)
    obs_a, _ = rollout(1, actions, **quiet)
    obs_b, _ = rollout(2, actions, **quiet)
    np.testing.assert_array_equal(obs_a, obs_b)
    obs_c, _ = rollout(1, actions, noise_std=0.2, start_position_std=0.0)
    assert np.abs(obs_c[-1, 6:12] - obs_a[-1, 6:12]).max() > 1e-3


# ---------------------------------------------------------------- port acceptance, noise off


def noiseless_env(**kwargs):
    env = QuadcopterEnv(noise_std=0.0, start_position_std=0.0, **kwargs)
    env.reset(seed=0)
    return env


def test_hover_holds_altitude_for_10_s():
    env = noiseless_env()
    altitudes = [env.step(np.zeros(3, np.float32))[0][2] for _ in range(100)]
    assert np.max(np.abs(np.array(altitudes) + 10.0)) < 0.05
    assert np.max(np.abs(env.state[0:2])) < 1e-9


@pytest.mark.parametrize(
    "command", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, -1.0)], ids=["north", "east", "climb"]
)
def test_velocity_command_tracked_after_5_s(command):
    env = noiseless_env()
    command = np.array(command, dtype=np.float32)
    errors = []
    for step in range(80):
        _, _, terminated, _, _ = env.step(command)
        assert not terminated
        if step >= 49:  # from t = 5 s on
            errors.append(np.abs(ned_velocity(env.state) - command).max())
    assert max(errors) < 0.05


def test_hover_throttle_thrust_balances_weight():
    X = hover_state(np.array([0.0, 0.0, -10.0]))
    X[12] = 0.0
    for _ in range(150):
        X = pelican_step(X, HOVER_CONTROLS, np.zeros(6))
    th_s = 0.59 * 4097
    F_T = SPEC["Cth0"] + SPEC["Cth1"] * th_s + SPEC["Cth2"] * th_s**2
    assert X[12] == pytest.approx(F_T, rel=1e-6)
    assert pytest.approx(MG, rel=0.01) == F_T


@pytest.mark.parametrize("vb", [12.0, 9.0])
def test_full_throttle_is_battery_limited(vb):
    X = hover_state(np.array([0.0, 0.0, -10.0]))
    for _ in range(150):
        X = pelican_step(X, np.array([0.0, 0.0, 1.0, 0.0, vb]), np.zeros(6))
    assert X[12] == pytest.approx(SPEC["Cvb0"] + SPEC["Cvb1"] * vb, rel=1e-6)
    if vb == 12.0:
        assert X[12] == pytest.approx(32.85, abs=0.01)


def test_thrust_slew_rate_is_limited():
    X = hover_state(np.zeros(3))
    F0 = X[12]
    X = pelican_step(X, np.array([0.0, 0.0, 1.0, 0.0, 12.0]), np.zeros(6))
    assert X[12] - F0 == pytest.approx(SPEC["tau1"] * DT, rel=1e-9)


# ---------------------------------------------------------------- independent checks of the ODE


def ode_cases():
    """(state, controls, noise) rows that exercise every branch of the ODE."""
    rng = np.random.default_rng(3)
    cases = []
    base = np.array([1.0, -2.0, -9.0, 0.2, -0.15, 0.4, 1.2, -0.7, 0.3, 0.5, -0.4, 0.25, 16.0])
    cases.append((base, np.array([0.1, -0.2, 0.59, 0.5, 11.0])))  # small thrust step
    cases.append((base, np.array([-0.3, 0.25, 0.9, -1.0, 12.0])))  # slew-rate limited
    capped = base.copy()
    capped[12] = 32.5  # within tau1*dt of F_M = 32.85 N
    cases.append((capped, np.array([0.0, 0.0, 1.0, 0.0, 12.0])))  # battery cap
    cases.append((base, np.array([0.0, 0.0, 0.05, 0.0, 12.0])))  # low throttle lag
    fast = base.copy()
    fast[9:11] = [2.7, -2.7]  # beyond 150 deg/s, pushed further by the controls
    cases.append((fast, np.array([-0.8, 0.8, 0.6, 0.0, 12.0])))
    fast_back = fast.copy()
    fast_back[9:11] = [-2.7, 2.7]  # beyond 150 deg/s but pulled back: no cut-off
    cases.append((fast_back, np.array([-0.8, 0.8, 0.6, 0.0, 12.0])))
    cases.append((base, np.array([2.0, -2.0, 1.5, 9.0, 20.0])))  # clipped controls
    for _ in range(5):
        x = base + rng.normal(0, [3, 3, 3, 0.3, 0.3, 1, 2, 2, 2, 1, 1, 1, 5])
        u = rng.uniform(U_LOW, U_HIGH)
        cases.append((x, u))
    return [(x, u, rng.normal(0, 0.2, 6)) for x, u in cases]


def test_derivatives_match_written_out_formulas():
    cases = ode_cases()
    X = np.array([c[0] for c in cases])
    U = np.array([c[1] for c in cases])
    N = np.array([c[2] for c in cases])
    got = pelican_derivatives(X, U, N)
    assert got.shape == X.shape
    for row, (x, u, n) in zip(got, cases, strict=True):
        np.testing.assert_allclose(row, reference_derivatives(x, u, n), rtol=1e-10, atol=1e-10)
    # the cut-off case really cuts both rate derivatives (leaving the noise), the pulled-back one does not
    assert got[4, 9] == N[4, 3] and got[4, 10] == N[4, 4]
    assert got[5, 9] - N[5, 3] > 10.0 and got[5, 10] - N[5, 4] < -10.0


def test_heun_step_matches_hand_written_heun():
    # Level, with throttle 0 (the first-order thrust lag): only pz, w and F move, linearly.
    noise = np.array([0.0, 0.0, 0.3, 0.0, 0.0, 0.0])
    X = hover_state(np.array([0.0, 0.0, -10.0]))
    controls = np.array([0.0, 0.0, 0.0, 0.0, 12.0])
    z, w, F = -10.0, 0.0, MG
    k = SPEC

    def f(w, F):
        dF = k["tau0"] * (k["Cth0"] - F)
        return w, k["g"] - (F + dF * DT) / k["m"] + k["Kw"] * w + noise[2], dF

    for _ in range(20):
        X = pelican_step(X, controls, noise)
        k1 = f(w, F)
        k2 = f(w + DT * k1[1], F + DT * k1[2])
        z, w, F = (s + 0.5 * DT * (a + b) for s, a, b in zip((z, w, F), k1, k2, strict=True))
    np.testing.assert_allclose(X[[2, 8, 12]], [z, w, F], rtol=1e-12)
    np.testing.assert_array_equal(X[[0, 1, 3, 4, 5, 6, 7, 9, 10, 11]], 0.0)


def test_dcm_is_orthonormal_and_maps_gravity():
    angles = np.random.default_rng(0).uniform([-1.5, -1.5, -np.pi], [1.5, 1.5, np.pi], size=(100, 3))
    D = dcm(angles)
    np.testing.assert_allclose(D @ np.swapaxes(D, -1, -2), np.broadcast_to(np.eye(3), D.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(D), 1.0, atol=1e-12)
    phi, th = angles[:, 0], angles[:, 1]
    expected = 9.81 * np.stack([-np.sin(th), np.sin(phi) * np.cos(th), np.cos(phi) * np.cos(th)], axis=1)
    np.testing.assert_allclose(D @ np.array([0.0, 0.0, 9.81]), expected, atol=1e-12)
    # yawed 90 degrees to the east, north is on the body's left (-y)
    north_in_body = dcm(np.array([0.0, 0.0, np.pi / 2])) @ [1.0, 0.0, 0.0]
    np.testing.assert_allclose(north_in_body, [0.0, -1.0, 0.0], atol=1e-12)
    # nose up 0.1 rad: gravity has a backward body component
    assert (dcm(np.array([0.0, 0.1, 0.0])) @ [0.0, 0.0, 9.81])[0] < 0


def test_pid_tick_matches_written_out_law():
    X = hover_state(np.array([0.0, 0.0, -10.0]))
    X[3:12] = [0.05, -0.1, 0.3, 0.4, -0.2, -2.8, 0.0, 0.0, 0.0]
    v_des = np.array([0.5, -0.3, -4.0])
    D = dcm(X[3:6])
    assert abs(D @ v_des)[2] > 3.0  # the clip of the body-frame target is exercised
    vt = np.clip(D @ v_des, -3.0, 3.0)
    e = np.array([-(vt[0] - 0.4), vt[1] + 0.2, vt[2] + 2.8])
    # previous errors close to the current ones, so that no output saturates
    pid = np.array([2.0, -1.0, 0.5, e[0] - 0.01, e[1] + 0.02, e[2] - 0.05])
    U, new_pid = pid_control(X, v_des, pid)
    theta_cmd = 0.25 * e[0] + 0.003 * 2.0 + 0.05 * 0.01 / DT
    phi_cmd = 0.25 * e[1] + 0.003 * -1.0 + 0.05 * -0.02 / DT
    th = 0.59 - 0.2 * e[2] - 0.002 * 0.5
    ya = 6.0 * (0.0 - 0.3)
    assert max(abs(theta_cmd), abs(phi_cmd)) < 0.34 and 0.0 < th < 1.0
    np.testing.assert_allclose(U, [theta_cmd, phi_cmd, th, ya, 12.0], rtol=1e-12)
    np.testing.assert_allclose(new_pid, np.concatenate([pid[:3] + e, e]), rtol=1e-12)
    # the tilt, throttle and yaw-rate clips bind at large errors
    U_big, _ = pid_control(X, np.array([-3.0, 3.0, 3.0]), initial_pid_state())
    np.testing.assert_allclose(U_big[0:3], [0.34, 0.34, 0.0])
    X[5] = 1.0
    assert pid_control(X, v_des, pid)[0][3] == -4.4


def test_mdp_step_is_pure_and_vectorised():
    rng = np.random.default_rng(1)
    X = hover_state(rng.normal([0, 0, -10], 0.5, size=(4, 3)))
    pid = rng.normal(0, 0.1, size=(4, 6))
    v_des = rng.uniform(-3, 3, size=(4, 3))
    noise = rng.normal(0, 0.2, size=(4, 5, 6))
    inputs = [a.copy() for a in (X, pid, v_des, noise)]
    X1, pid1, traj = mdp_step(X, pid, v_des, noise, DEFAULT_PARAMS)
    for before, after in zip(inputs, (X, pid, v_des, noise), strict=True):
        np.testing.assert_array_equal(before, after)
    assert X1.shape == (4, 13) and pid1.shape == (4, 6) and traj.shape == (4, 5, 13)
    np.testing.assert_array_equal(traj[:, -1], X1)
    for i in range(4):
        Xi, pidi, _ = mdp_step(X[i], pid[i], v_des[i], noise[i], DEFAULT_PARAMS)
        np.testing.assert_allclose(Xi, X1[i], rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(pidi, pid1[i], rtol=1e-13, atol=1e-13)
    # five explicit ticks of PID + Heun give the same result
    Xk, pidk = X[0], pid[0]
    for k in range(5):
        U, pidk = pid_control(Xk, v_des[0], pidk)
        Xk = pelican_step(Xk, U, noise[0, k])
    np.testing.assert_allclose(Xk, X1[0], rtol=1e-13, atol=1e-13)


def test_env_step_is_mdp_step_with_the_env_noise():
    env = QuadcopterEnv()
    env.reset(seed=5)
    X0, pid0 = env.state.copy(), env.pid_state.copy()
    rng = copy.deepcopy(env.np_random)
    noise = 0.2 * rng.standard_normal((5, 6))
    obs, reward, *_ = env.step(np.array([1.0, -2.0, 0.5], np.float32))
    X1, _, _ = mdp_step(X0, pid0, np.array([1.0, -2.0, 0.5]), noise)
    np.testing.assert_allclose(env.state, X1, rtol=1e-13)
    expected = math.exp(-np.sum((np.array([2.0, 2.0, -12.0]) - X1[:3]) ** 2) / 2.0)
    assert reward == pytest.approx(expected, rel=1e-12)


# ---------------------------------------------------------------- reward and termination


def test_reward_is_paid_for_the_post_step_position():
    env = noiseless_env(target=(1.0, 0.0, -10.0), reward_sigma=2.0)
    for _ in range(10):
        before = env.state[0:3].copy()
        _, reward, *_ = env.step(np.array([3.0, 0.0, 0.0], np.float32))
    after = env.state[0:3]
    assert np.linalg.norm(after - before) > 0.1
    expected = math.exp(-np.sum((np.array([1.0, 0.0, -10.0]) - after) ** 2) / 8.0)
    assert reward == pytest.approx(expected, rel=1e-12)
    env_at_target = noiseless_env(target=(0.0, 0.0, -10.0))
    assert env_at_target.step(np.zeros(3, np.float32))[1] > 0.9999


@pytest.mark.parametrize(
    "index, value",
    [(3, 2.0), (4, -1.7), (6, 20.0), (8, -16.0), (11, 5.0), (9, 6.0)],
    ids=["roll", "pitch", "u", "w", "yaw-rate", "roll-rate"],
)
def test_out_of_envelope_state_terminates_with_zero_reward(index, value):
    env = noiseless_env()
    env.state[index] = value
    obs, reward, terminated, truncated, _ = env.step(np.zeros(3, np.float32))
    assert terminated and not truncated and reward == 0.0
    assert env.observation_space.contains(obs)


def test_flight_envelope_is_not_hit_in_normal_flight():
    env = QuadcopterEnv()
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(50):
        _, reward, terminated, _, _ = env.step(rng.uniform(-3, 3, 3).astype(np.float32))
        assert not terminated and reward > 0.0


@pytest.mark.parametrize("limit", ["angle_limit", "rate_limit", "speed_limit"])
def test_tiny_limits_terminate_and_freeze_at_the_first_bad_tick(limit):
    env = noiseless_env(**{limit: 0.05})
    for _ in range(20):
        X0, pid0 = env.state.copy(), env.pid_state.copy()
        _, reward, terminated, _, _ = env.step(np.array([3.0, 0.0, -3.0], np.float32))
        if terminated:
            break
    assert terminated and reward == 0.0
    _, _, traj = mdp_step(X0, pid0, np.array([3.0, 0.0, -3.0]), np.zeros((5, 6)))
    bad = out_of_limits(traj, env.angle_limit, env.speed_limit, env.rate_limit)
    np.testing.assert_array_equal(env.state, traj[np.argmax(bad)])


def test_out_of_limits_flags_each_condition():
    X = hover_state(np.zeros((6, 3)))
    X[1, 3] = 1.6
    X[2, 4] = -1.6
    X[3, 6:9] = [9.0, 9.0, 9.0]  # each component inside 15, the speed 15.6 is not
    X[4, 10] = -3.1
    X[5, 0] = np.nan
    flags = out_of_limits(X, np.pi / 2, 15.0, 3.0)
    np.testing.assert_array_equal(flags, [False, True, True, True, True, True])


# ---------------------------------------------------------------- bad input


def test_wrong_shape_action_raises_naming_the_shape():
    env = QuadcopterEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"\(3,\)"):
        env.step(np.zeros(2, np.float32))


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_action_raises_and_leaves_the_state(bad):
    env = QuadcopterEnv()
    reference = QuadcopterEnv()
    env.reset(seed=3)
    reference.reset(seed=3)
    state, pid = env.state.copy(), env.pid_state.copy()
    with pytest.raises(ValueError):
        env.step(np.array([0.0, bad, 0.0], np.float32))
    np.testing.assert_array_equal(env.state, state)
    np.testing.assert_array_equal(env.pid_state, pid)
    # the noise stream did not move either
    action = np.ones(3, np.float32)
    np.testing.assert_array_equal(env.step(action)[0], reference.step(action)[0])


def test_out_of_box_action_is_clipped():
    a, b = noiseless_env(), noiseless_env()
    clipped = a.step(np.array([10.0, -10.0, 5.0]))[0]
    np.testing.assert_array_equal(clipped, b.step(np.array([3.0, -3.0, 3.0]))[0])


def test_constructor_arguments():
    env = QuadcopterEnv(params={"mass": 2.0}, start_position=(1.0, 2.0, -5.0), start_position_std=0.0)
    obs, _ = env.reset(seed=0)
    assert env.params.mass == 2.0 and env.params.kvp == DEFAULT_PARAMS.kvp
    assert obs[12] == pytest.approx(2.0 * 9.81)
    np.testing.assert_array_equal(obs[0:3], [1.0, 2.0, -5.0])
    assert QuadcopterEnv(params=QuadcopterParams(kvp=0.3)).params.kvp == 0.3
    with pytest.raises(ValueError, match="unknown"):
        QuadcopterEnv(params={"mas": 2.0})
    with pytest.raises(ValueError):
        QuadcopterEnv(target=(1.0, 2.0))
    with pytest.raises(ValueError):
        QuadcopterEnv(reward_sigma=0.0)
    with pytest.raises(ValueError):
        QuadcopterEnv(render_mode="human")


def test_observation_is_clipped_into_the_space():
    env = noiseless_env()
    env.state[0] = 80.0
    obs, *_ = env.step(np.zeros(3, np.float32))
    assert obs[0] == pytest.approx(50.0) and env.observation_space.contains(obs)


# ---------------------------------------------------------------- rendering


def test_render_frames():
    env = gym.make("rkhs/Quadcopter-v0", render_mode="rgb_array", noise_std=0.0)
    env.reset(seed=0)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    red = (first[..., 0] > 200) & (first[..., 1] < 80) & (first[..., 2] < 80)
    assert red[:, : first.shape[1] // 2].any() and red[:, first.shape[1] // 2 :].any()  # target in both views
    for _ in range(5):
        env.step(np.array([3.0, 0.0, 0.0], np.float32))
    moved_north = env.render()
    assert moved_north.shape == first.shape and (moved_north != first).any()
    env.unwrapped.state[2] -= 2.0  # climb 2 m: only the side view changes
    climbed = env.render()
    half = first.shape[1] // 2
    np.testing.assert_array_equal(climbed[:, : half - 1], moved_north[:, : half - 1])
    assert (climbed[:, half + 1 :] != moved_north[:, half + 1 :]).any()

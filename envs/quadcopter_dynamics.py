"""Pure numpy dynamics of the QRSim Pelican quadrotor (De Nardi 2013) and its velocity PID.

Every function here is pure and vectorised over any number of leading batch dimensions: a state
is an array of shape ``(..., 13)`` laid out as :data:`STATE_LABELS`, controls are ``(..., 5)``
(:data:`CONTROL_LABELS`), and the PID state is ``(..., 6)`` (:data:`PID_STATE_LABELS`). The
Gymnasium wrapper is :class:`sb3_rkhs.envs.quadcopter.QuadcopterEnv`; vectorised rollouts and tests can call
these functions directly.

The model is QRSim's ``pelicanODE.m`` (the airframe together with its onboard attitude controller,
identified from flight data) with the ``VelocityPID.m`` controller on top, with the constants
below. Wind and turbulence are off.
"""

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any, Union

import numpy as np

STATE_LABELS = ("px", "py", "pz", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "thrust")
CONTROL_LABELS = ("pt", "rl", "th", "ya", "vb")
#: integrated errors of the (pitch, roll, throttle) loops, then their previous errors
PID_STATE_LABELS = ("sum_e_x", "sum_e_y", "sum_e_z", "prev_e_x", "prev_e_y", "prev_e_z")
#: noise enters the derivatives of (u, v, w, p, q, r), in this order
NOISE_SIZE = 6


@dataclass(frozen=True)
class QuadcopterParams:
    """Constants of the Pelican model and of its velocity PID (the defaults are QRSim's Pelican values).

    Plant (``pelicanODE.m``):

    :param kpq0: pitch/roll command gain
    :param kpq1: pitch/roll attitude stiffness
    :param kpq2: pitch/roll rate damping
    :param kr0: yaw-rate command gain
    :param kr1: yaw-rate damping
    :param kuv: horizontal linear drag (1/s)
    :param kw: vertical linear drag (1/s)
    :param cth0: constant term of the thrust law F_T (N)
    :param cth1: linear term of F_T in the scaled throttle
    :param cth2: quadratic term of F_T in the scaled throttle
    :param cvb0: constant term of the battery-limited maximum thrust F_M (N)
    :param cvb1: slope of F_M in the battery voltage (N/V)
    :param tau0: thrust time constant below the low-throttle limit (1/s)
    :param tau1: thrust slew-rate limit (N/s)
    :param mass: mass (kg)
    :param g: gravity (m/s^2)
    :param dt: integration step (s); the thrust law uses it too, so it is the step of both
    :param max_angular_rate: roll and pitch rates beyond this are not pushed further (rad/s, 150 deg/s)
    :param low_throttle_limit: scaled throttle below which the thrust follows a first-order lag
    :param control_low: lower clipping bounds of (pt, rl, th, ya, vb)
    :param control_high: upper clipping bounds of (pt, rl, th, ya, vb)
    :param control_scale: factors from SI controls to the units of the identified model

    Velocity PID (``VelocityPID.m``), run once per ``dt``:

    :param kvp: proportional gain of the pitch and roll loops
    :param kvi: integral gain of the pitch and roll loops
    :param kvd: derivative gain of the pitch and roll loops
    :param kwp: proportional gain of the throttle loop
    :param kwi: integral gain of the throttle loop
    :param kwd: derivative gain of the throttle loop
    :param max_tilt: clipping bound of the pitch and roll commands (rad)
    :param hover_throttle: throttle offset of the throttle loop
    :param kya: proportional gain of the heading loop (1/s)
    :param max_yaw_rate: clipping bound of the yaw-rate command (rad/s)
    :param max_velocity: clipping bound of each body-frame target velocity component (m/s)
    :param psi_des: desired heading (rad)
    :param battery_voltage: battery voltage commanded by the controller (V)
    """

    kpq0: float = -3.25060e-4
    kpq1: float = 179.797
    kpq2: float = -24.3536
    kr0: float = -4.81783e-3
    kr1: float = -5.08944
    kuv: float = -0.497391
    kw: float = -1.35341
    cth0: float = 0.663881
    cth1: float = 7.44649e-4
    cth2: float = 2.39855e-6
    cvb0: float = -18.0007
    cvb1: float = 4.23754
    tau0: float = 3.07321
    tau1: float = 46.8004
    mass: float = 1.68
    g: float = 9.81
    dt: float = 0.02
    max_angular_rate: float = float(np.deg2rad(150.0))
    low_throttle_limit: float = 300.0
    control_low: tuple[float, ...] = (-0.9, -0.9, 0.0, -4.5, 9.0)
    control_high: tuple[float, ...] = (0.9, 0.9, 1.0, 4.5, 12.0)
    control_scale: tuple[float, ...] = (-2291.83, -2291.83, 4097.0, -460.372, 1.0)
    kvp: float = 0.25
    kvi: float = 0.003
    kvd: float = 0.05
    kwp: float = -0.2
    kwi: float = -0.002
    kwd: float = 0.0
    max_tilt: float = 0.34
    hover_throttle: float = 0.59
    kya: float = 6.0
    max_yaw_rate: float = 4.4
    max_velocity: float = 3.0
    psi_des: float = 0.0
    battery_voltage: float = 12.0

    def __post_init__(self) -> None:
        for name in ("control_low", "control_high", "control_scale"):
            value = tuple(float(x) for x in getattr(self, name))
            if len(value) != len(CONTROL_LABELS):
                raise ValueError(f"{name} must have {len(CONTROL_LABELS)} entries, got {len(value)}")
            object.__setattr__(self, name, value)
        if self.dt <= 0.0 or self.mass <= 0.0:
            raise ValueError(f"dt and mass must be positive, got dt={self.dt}, mass={self.mass}")

    @classmethod
    def make(cls, params: Union["QuadcopterParams", Mapping[str, Any]] | None = None) -> "QuadcopterParams":
        """Build parameters from ``None`` (the defaults), an instance, or a mapping of overrides.

        :param params: overrides by field name, e.g. ``{"mass": 1.7}`` (as an rl-zoo YAML would give)
        :raises ValueError: for a name that is not a field
        """
        if params is None:
            return cls()
        if isinstance(params, QuadcopterParams):
            return params
        overrides: dict[str, Any] = dict(params)
        unknown = set(overrides) - {f.name for f in fields(cls)}
        if unknown:
            raise ValueError(f"unknown quadcopter parameters: {sorted(unknown)}")
        return replace(cls(), **overrides)


DEFAULT_PARAMS = QuadcopterParams()


def dcm(angles: np.ndarray) -> np.ndarray:
    """Direction-cosine matrix D (NED to body) of ZYX Euler angles.

    :param angles: (..., 3) array of (phi, theta, psi) in rad
    :return: (..., 3, 3) array; ``D @ v_ned`` is ``v`` in body axes
    """
    angles = np.asarray(angles, dtype=np.float64)
    sph, sth, sps = np.sin(angles[..., 0]), np.sin(angles[..., 1]), np.sin(angles[..., 2])
    cph, cth, cps = np.cos(angles[..., 0]), np.cos(angles[..., 1]), np.cos(angles[..., 2])
    rows = (
        (cth * cps, cth * sps, -sth),
        (-cph * sps + sph * sth * cps, cph * cps + sph * sth * sps, sph * cth),
        (sph * sps + cph * sth * cps, -sph * cps + cph * sth * sps, cph * cth),
    )
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def ned_velocity(X: np.ndarray) -> np.ndarray:
    """Velocity in NED axes, Dᵀ (u, v, w).

    :param X: (..., 13) states
    :return: (..., 3) array
    """
    X = np.asarray(X, dtype=np.float64)
    return np.einsum("...ji,...j->...i", dcm(X[..., 3:6]), X[..., 6:9])


def thrust_target(th_scaled: np.ndarray, params: QuadcopterParams = DEFAULT_PARAMS) -> np.ndarray:
    """Steady-state thrust law F_T = Cth0 + Cth1·th_s + Cth2·th_s² (N).

    :param th_scaled: throttle in model units (the SI throttle times ``control_scale[2]``)
    :param params: model constants
    """
    th_scaled = np.asarray(th_scaled, dtype=np.float64)
    return params.cth0 + params.cth1 * th_scaled + params.cth2 * th_scaled**2


def max_thrust(vb: np.ndarray, params: QuadcopterParams = DEFAULT_PARAMS) -> np.ndarray:
    """Battery-limited thrust F_M = Cvb0 + Cvb1·Vb (N).

    :param vb: battery voltage (V)
    :param params: model constants
    """
    return params.cvb0 + params.cvb1 * np.asarray(vb, dtype=np.float64)


def hover_state(position: np.ndarray, params: QuadcopterParams = DEFAULT_PARAMS) -> np.ndarray:
    """Level, motionless states at ``position`` with thrust F = m·g.

    :param position: (..., 3) NED positions (m)
    :param params: model constants
    :return: (..., 13) states
    """
    position = np.asarray(position, dtype=np.float64)
    X = np.zeros((*position.shape[:-1], len(STATE_LABELS)))
    X[..., 0:3] = position
    X[..., 12] = params.mass * params.g
    return X


def initial_pid_state(batch_shape: tuple[int, ...] = ()) -> np.ndarray:
    """A fresh PID state (zero integrators and zero previous errors) of shape ``batch_shape + (6,)``."""
    return np.zeros((*tuple(batch_shape), len(PID_STATE_LABELS)))


def pelican_derivatives(
    X: np.ndarray, U: np.ndarray, noise: np.ndarray, params: QuadcopterParams = DEFAULT_PARAMS
) -> np.ndarray:
    """Time derivative of the Pelican state (``pelicanODE.m``).

    The controls are clipped to ``[control_low, control_high]`` and multiplied by
    ``control_scale`` before they enter the ODE. The thrust derivative uses ``params.dt``.

    :param X: (..., 13) states
    :param U: (..., 5) unscaled controls (pt, rl, th, ya, vb) in rad, rad, [0, 1], rad/s, V
    :param noise: (..., 6) accelerations added to the derivatives of (u, v, w, p, q, r)
    :param params: model constants
    :return: (..., 13) derivatives
    """
    X = np.asarray(X, dtype=np.float64)
    Us = np.clip(np.asarray(U, dtype=np.float64), params.control_low, params.control_high)
    Us = Us * np.asarray(params.control_scale)
    pt, rl, th, ya, vb = (Us[..., i] for i in range(len(CONTROL_LABELS)))
    phi, theta = X[..., 3], X[..., 4]
    u, v, w, p, q, r, F = (X[..., i] for i in range(6, 13))
    sph, cph = np.sin(phi), np.cos(phi)
    cth, tth = np.cos(theta), np.tan(theta)
    D = dcm(X[..., 3:6])

    dphi = p + (q * sph + r * cph) * tth
    dtheta = q * cph - r * sph
    dpsi = (q * sph + r * cph) / cth

    limit = params.max_angular_rate
    dp = params.kpq1 * (params.kpq0 * rl - phi) + params.kpq2 * p
    dp = np.where(((p > limit) & (dp > 0.0)) | ((p < -limit) & (dp < 0.0)), 0.0, dp)
    dq = params.kpq1 * (params.kpq0 * pt - theta) + params.kpq2 * q
    dq = np.where(((q > limit) & (dq > 0.0)) | ((q < -limit) & (dq < 0.0)), 0.0, dq)
    dr = params.kr0 * ya + params.kr1 * r

    dpos = np.einsum("...ji,...j->...i", D, X[..., 6:9])

    dt = params.dt
    dF = thrust_target(th, params) - F
    slew = np.where(np.abs(dF) < params.tau1 * dt, dF / dt, np.sign(dF) * params.tau1)
    f_max = max_thrust(vb, params)
    dthrust = np.where(
        th < params.low_throttle_limit,
        params.tau0 * dF,
        np.where(F + slew * dt > f_max, (f_max - F) / dt, slew),
    )

    gb = params.g * D[..., :, 2]
    du = -q * w + r * v + gb[..., 0] + params.kuv * u
    dv = -r * u + p * w + gb[..., 1] + params.kuv * v
    dw = -p * v + q * u + gb[..., 2] - (F + dthrust * dt) / params.mass + params.kw * w

    dX = np.concatenate([dpos, np.stack([dphi, dtheta, dpsi, du, dv, dw, dp, dq, dr, dthrust], axis=-1)], axis=-1)
    dX[..., 6:12] += noise
    return dX


def pelican_step(
    X: np.ndarray, U: np.ndarray, noise: np.ndarray, params: QuadcopterParams = DEFAULT_PARAMS
) -> np.ndarray:
    """One Heun (RK2) step of length ``params.dt``, with the controls and the noise held over the step.

    :param X: (..., 13) states
    :param U: (..., 5) unscaled controls
    :param noise: (..., 6) dynamics noise, drawn once per step and used in both stages
    :param params: model constants
    :return: (..., 13) states after ``params.dt``
    """
    X = np.asarray(X, dtype=np.float64)
    k1 = pelican_derivatives(X, U, noise, params)
    k2 = pelican_derivatives(X + params.dt * k1, U, noise, params)
    return X + 0.5 * params.dt * (k1 + k2)


def pid_control(
    X: np.ndarray, v_des: np.ndarray, pid_state: np.ndarray, params: QuadcopterParams = DEFAULT_PARAMS
) -> tuple[np.ndarray, np.ndarray]:
    """One tick of the velocity PID (``VelocityPID.m``): a NED velocity command to Pelican controls.

    The body-frame target vt = D·v_des is clipped to ``±max_velocity`` per component. The errors
    are e = (−(vt_x − u), vt_y − v, vt_z − w) for the pitch, roll and throttle loops, and each loop
    outputs ``kp·e + ki·Σe + kd·(e − e_prev)/dt``. As in QRSim, Σe is the sum of the raw errors of
    the earlier ticks (the current error is added after the output is formed); ``e_prev`` is zero
    on the first tick. Pitch and roll are clipped to ``±max_tilt``; the throttle is
    ``hover_throttle`` plus its loop output, clipped to [0, 1]. The yaw-rate command is
    ``clip(kya·(psi_des − psi), ±max_yaw_rate)`` and the battery voltage is ``battery_voltage``.

    :param X: (..., 13) states
    :param v_des: (..., 3) desired NED velocity (m/s)
    :param pid_state: (..., 6) integrated and previous errors (:data:`PID_STATE_LABELS`)
    :param params: controller constants
    :return: (..., 5) controls (pt, rl, th, ya, vb) and the (..., 6) new PID state
    """
    X = np.asarray(X, dtype=np.float64)
    pid_state = np.asarray(pid_state, dtype=np.float64)
    vt = np.einsum("...ij,...j->...i", dcm(X[..., 3:6]), np.asarray(v_des, dtype=np.float64))
    vt = np.clip(vt, -params.max_velocity, params.max_velocity)
    error = (vt - X[..., 6:9]) * np.array([-1.0, 1.0, 1.0])
    error_sum, error_prev = pid_state[..., 0:3], pid_state[..., 3:6]
    kp = np.array([params.kvp, params.kvp, params.kwp])
    ki = np.array([params.kvi, params.kvi, params.kwi])
    kd = np.array([params.kvd, params.kvd, params.kwd])
    out = kp * error + ki * error_sum + kd * (error - error_prev) / params.dt
    tilt = np.clip(out[..., 0:2], -params.max_tilt, params.max_tilt)
    th = np.clip(params.hover_throttle + out[..., 2], 0.0, 1.0)
    ya = np.clip(params.kya * (params.psi_des - X[..., 5]), -params.max_yaw_rate, params.max_yaw_rate)
    U = np.stack([tilt[..., 0], tilt[..., 1], th, ya, np.full_like(th, params.battery_voltage)], axis=-1)
    return U, np.concatenate([error_sum + error, error], axis=-1)


def mdp_step(
    X: np.ndarray,
    pid_state: np.ndarray,
    v_des: np.ndarray,
    noise_sequence: np.ndarray,
    params: QuadcopterParams = DEFAULT_PARAMS,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hold the velocity command for one PID tick per noise vector: PID, then one Heun step, per tick.

    :param X: (..., 13) plant states
    :param pid_state: (..., 6) controller states
    :param v_des: (..., 3) desired NED velocities (m/s), held for all ticks
    :param noise_sequence: (..., n_ticks, 6) dynamics noise of each tick; the environment uses
        ``n_ticks = 5`` (0.1 s); pass zeros for the noiseless model
    :param params: model and controller constants
    :return: the (..., 13) final states, the (..., 6) final controller states, and the
        (..., n_ticks, 13) states after every tick (the last equals the final state)
    """
    X = np.asarray(X, dtype=np.float64)
    noise_sequence = np.asarray(noise_sequence, dtype=np.float64)
    trajectory = []
    for k in range(noise_sequence.shape[-2]):
        U, pid_state = pid_control(X, v_des, pid_state, params)
        X = pelican_step(X, U, noise_sequence[..., k, :], params)
        trajectory.append(X)
    return X, pid_state, np.stack(trajectory, axis=-2)


def out_of_limits(X: np.ndarray, angle_limit: float, speed_limit: float, rate_limit: float) -> np.ndarray:
    """Whether states leave the flight envelope: |phi| or |theta| beyond ``angle_limit``, speed
    ‖(u, v, w)‖ above ``speed_limit``, or any of |p|, |q|, |r| above ``rate_limit``. A state with
    a non-finite value is out of limits.

    :param X: (..., 13) states
    :param angle_limit: roll and pitch limit (rad)
    :param speed_limit: speed limit (m/s)
    :param rate_limit: body-rate limit (rad/s)
    :return: (...) boolean array
    """
    X = np.asarray(X, dtype=np.float64)
    inside = (
        np.all(np.abs(X[..., 3:5]) <= angle_limit, axis=-1)
        & (np.linalg.norm(X[..., 6:9], axis=-1) <= speed_limit)
        & np.all(np.abs(X[..., 9:12]) <= rate_limit, axis=-1)
        & np.all(np.isfinite(X), axis=-1)
    )
    return ~inside


def target_reward(position: np.ndarray, target: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian reward exp(−‖target − position‖² / (2σ²)), in (0, 1].

    :param position: (..., 3) NED positions (m)
    :param target: (3,) NED target (m)
    :param sigma: width (m)
    :return: (...) rewards
    """
    diff = np.asarray(target, dtype=np.float64) - np.asarray(position, dtype=np.float64)
    return np.exp(-np.sum(diff**2, axis=-1) / (2.0 * sigma**2))

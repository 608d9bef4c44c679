"""Quadcopter waypoint task: the QRSim Pelican model under a velocity PID, flown to a target point.

The dynamics are the pure functions of :mod:`sb3_rkhs.envs.quadcopter_dynamics`; this module is the
Gymnasium wrapper.
"""

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._validation import check_action
from .quadcopter_dynamics import (
    NOISE_SIZE,
    QuadcopterParams,
    hover_state,
    initial_pid_state,
    mdp_step,
    out_of_limits,
    target_reward,
)
from .rendering import Canvas

#: side of each square view of the rendered frame, in pixels
_PANEL = 250


def _vector3(value: Sequence[float], name: str) -> np.ndarray:
    """``value`` as a finite float64 array of shape (3,)."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    return arr


class QuadcopterEnv(gym.Env):
    """
    ## Description

    A port of the QRSim model of the AscTec Pelican quadrotor (De Nardi 2013), the quadcopter task
    of Lever & Stafford (AISTATS 2015). The model is the airframe together with its onboard
    attitude controller, identified from flight data: its inputs are pitch, roll, throttle and
    yaw-rate commands. A velocity PID runs on top of it at 50 Hz, and the agent commands a desired
    velocity. Starting from hover at (0, 0, −10) (NED, 10 m up), the task is to fly to and stay at
    the target (2, 2, −12).

    The 13-value plant state is (px, py, pz, φ, θ, ψ, u, v, w, p, q, r, F): NED position (z down),
    ZYX Euler angles, body-frame velocities, body rates and the thrust in newtons. Each MDP step
    holds the action for 5 PID ticks of 0.02 s (0.1 s); every tick runs the PID and one Heun step
    of the ODE, with dynamics noise N(0, 0.2²) on the derivatives of u, v, w, p, q and r, drawn
    once per tick. The dynamics are the pure, batch-vectorised functions of
    :mod:`sb3_rkhs.envs.quadcopter_dynamics`.

    ## Action Space

    The action is a `ndarray` with shape `(3,)`: the desired velocity in NED axes. Values outside
    the box are clipped to it; NaN or inf raise `ValueError`.

    | Num | Action                    | Min  | Max |
    |-----|---------------------------|------|-----|
    | 0   | north velocity (m/s)      | -3.0 | 3.0 |
    | 1   | east velocity (m/s)       | -3.0 | 3.0 |
    | 2   | down velocity (m/s)       | -3.0 | 3.0 |

    A climb is a negative down velocity.

    ## Observation Space

    The observation is the plant state as a float32 `ndarray` of shape `(13,)`, clipped into:

    | Num | Observation              | Min            | Max           |
    |-----|--------------------------|----------------|---------------|
    | 0-2 | NED position px, py, pz  | -position_bound| position_bound|
    | 3-5 | φ, θ, ψ (rad)            | -π             | π             |
    | 6-8 | body velocity u, v, w    | -speed_limit   | speed_limit   |
    | 9-11| body rates p, q, r       | -rate_limit    | rate_limit    |
    | 12  | thrust F (N)             | 0              | thrust_bound  |

    With the default settings the clipping never binds before termination: within the flight
    envelope each velocity component is at most the speed limit, and in 50 steps the position
    stays well inside ±50 m. The position is absolute, not relative to the target.

    ## Rewards

    *r = exp(−‖target − pos‖² / (2σ²))*, σ = 1 m, evaluated at the position reached at the end of
    the step (after the 5 ticks). A step that terminates earns 0.

    ## Starting State

    Level hover (zero angles, velocities and rates, F = m·g) at (0, 0, −10) plus N(0, 0.1²) noise
    on each position coordinate; the PID integrators and previous errors start at zero.

    ## Episode Termination

    The episode terminates when, after any of the step's 5 ticks, |φ| or |θ| exceeds π/2, the
    speed ‖(u, v, w)‖ exceeds 15 m/s, any body rate |p|, |q|, |r| exceeds 3 rad/s, or the state
    is not finite. The state is then frozen at the first such tick, and the step's reward is 0.

    ## Episode Truncation

    After 50 steps (5 s), through `max_episode_steps` of the registration `rkhs/Quadcopter-v0`.

    ## Arguments

    ```python
    >>> import gymnasium as gym
    >>> import sb3_rkhs  # registers the rkhs/* ids
    >>> env = gym.make("rkhs/Quadcopter-v0", noise_std=0.0, render_mode="rgb_array")
    ```

    - `render_mode`: `None` or `"rgb_array"` (a top view and a side view with the target).
    - `noise_std`: standard deviation of the dynamics noise, one number or six for
      (u̇, v̇, ẇ, ṗ, q̇, ṙ) (default 0.2).
    - `target`: NED target position in m (default (2, 2, −12)).
    - `reward_sigma`: σ of the reward in m (default 1).
    - `start_position`: NED start position in m (default (0, 0, −10)).
    - `start_position_std`: standard deviation of the start position noise per axis in m (default 0.1).
    - `action_limit`: bound of each desired velocity component in m/s (default 3).
    - `ticks_per_step`: PID ticks of 0.02 s per MDP step (default 5).
    - `angle_limit`, `speed_limit`, `rate_limit`: the flight envelope (defaults π/2 rad, 15 m/s,
      3 rad/s).
    - `position_bound`, `thrust_bound`: observation bounds of the position (m, default 50) and the
      thrust (N, default 40).
    - `params`: the model and PID constants, a
      :class:`~sb3_rkhs.envs.quadcopter_dynamics.QuadcopterParams` or a mapping of overrides by field name,
      e.g. `{"mass": 1.7, "kvp": 0.3}` (default: that class's Pelican constants).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    observation_space: spaces.Box
    action_space: spaces.Box

    def __init__(
        self,
        render_mode: str | None = None,
        noise_std: float | Sequence[float] = 0.2,
        target: Sequence[float] = (2.0, 2.0, -12.0),
        reward_sigma: float = 1.0,
        start_position: Sequence[float] = (0.0, 0.0, -10.0),
        start_position_std: float = 0.1,
        action_limit: float = 3.0,
        ticks_per_step: int = 5,
        angle_limit: float = np.pi / 2,
        speed_limit: float = 15.0,
        rate_limit: float = 3.0,
        position_bound: float = 50.0,
        thrust_bound: float = 40.0,
        params: QuadcopterParams | Mapping[str, float] | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            modes = self.metadata["render_modes"]
            raise ValueError(f"render_mode must be None or one of {modes}, got {render_mode!r}")
        self.noise_std = np.broadcast_to(np.asarray(noise_std, dtype=np.float64), (NOISE_SIZE,)).copy()
        if np.any(self.noise_std < 0.0) or not np.all(np.isfinite(self.noise_std)):
            raise ValueError(f"noise_std must be finite and non-negative, got {noise_std!r}")
        positive = {
            "reward_sigma": reward_sigma,
            "action_limit": action_limit,
            "angle_limit": angle_limit,
            "speed_limit": speed_limit,
            "rate_limit": rate_limit,
            "position_bound": position_bound,
            "thrust_bound": thrust_bound,
        }
        for name, value in positive.items():
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if start_position_std < 0.0:
            raise ValueError(f"start_position_std must be non-negative, got {start_position_std!r}")
        if int(ticks_per_step) != ticks_per_step or ticks_per_step < 1:
            raise ValueError(f"ticks_per_step must be a positive integer, got {ticks_per_step!r}")

        self.render_mode = render_mode
        self.target = _vector3(target, "target")
        self.start_position = _vector3(start_position, "start_position")
        self.reward_sigma = float(reward_sigma)
        self.start_position_std = float(start_position_std)
        self.action_limit = float(action_limit)
        self.ticks_per_step = int(ticks_per_step)
        self.angle_limit = float(angle_limit)
        self.speed_limit = float(speed_limit)
        self.rate_limit = float(rate_limit)
        self.params = QuadcopterParams.make(params)

        self.action_space = spaces.Box(-self.action_limit, self.action_limit, shape=(3,), dtype=np.float32)
        high = np.concatenate(
            [
                np.full(3, position_bound),
                np.full(3, np.pi),
                np.full(3, self.speed_limit),
                np.full(3, self.rate_limit),
                [thrust_bound],
            ]
        ).astype(np.float32)
        low = -high
        low[12] = 0.0
        self.observation_space = spaces.Box(low, high, dtype=np.float32)

        self.state = hover_state(self.start_position, self.params)
        self.pid_state = initial_pid_state()
        self._trail: list[np.ndarray] = []

    def _obs(self) -> np.ndarray:
        """The state as a float32 observation, clipped into the observation space."""
        return np.clip(self.state, self.observation_space.low, self.observation_space.high).astype(np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start a new episode in hover near ``start_position``.

        :param seed: seeds ``self.np_random``
        :param options: unused
        :return: the observation and an info dict with the distance to the target
        """
        super().reset(seed=seed)
        position = self.start_position + self.start_position_std * self.np_random.standard_normal(3)
        self.state = hover_state(position, self.params)
        self.pid_state = initial_pid_state()
        self._trail = [position.copy()]
        return self._obs(), self._info()

    def _info(self) -> dict[str, Any]:
        return {"distance_to_target": float(np.linalg.norm(self.target - self.state[0:3]))}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Hold the desired velocity ``action`` for ``ticks_per_step`` PID ticks.

        :param action: desired NED velocity (m/s), shape (3,); clipped to the action box
        :return: observation, reward, terminated, truncated (always False here), info
        :raises ValueError: for a wrong shape or a non-finite action (the state is left unchanged)
        """
        v_des = np.clip(check_action(action, self.action_space), -self.action_limit, self.action_limit)
        noise = self.noise_std * self.np_random.standard_normal((self.ticks_per_step, NOISE_SIZE))
        state, pid_state, trajectory = mdp_step(self.state, self.pid_state, v_des, noise, self.params)
        violated = out_of_limits(trajectory, self.angle_limit, self.speed_limit, self.rate_limit)
        terminated = bool(violated.any())
        if terminated:
            self.state = trajectory[int(np.argmax(violated))]
            reward = 0.0
        else:
            self.state = state
            reward = float(target_reward(state[0:3], self.target, self.reward_sigma))
        self.pid_state = pid_state
        if self.render_mode == "rgb_array":
            self._trail.append(self.state[0:3].copy())
        return self._obs(), reward, terminated, False, self._info()

    def render(self) -> np.ndarray | None:
        """A (250, 500, 3) uint8 frame: a top view (north up, east right) on the left and a side view
        (north right, altitude up) on the right. The target is the red disc, the start the grey dot,
        the flown path the blue line, and the airframe is drawn as its arms (rotated by ψ) in the
        top view and its rotor plane (tilted by θ) in the side view.
        """
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                "You can specify the render_mode at initialization, "
                'e.g. QuadcopterEnv(render_mode="rgb_array")'
            )
            return None
        theta, psi = self.state[4:6]
        # (horizontal, vertical) world coordinates: top view (east, north), side view (north, -down)
        top = self._panel(
            lambda pos: np.stack([pos[..., 1], pos[..., 0]], axis=-1),
            [(np.sin(psi + d), np.cos(psi + d)) for d in (np.pi / 4, -np.pi / 4)],
        )
        side = self._panel(lambda pos: np.stack([pos[..., 0], -pos[..., 2]], axis=-1), [(np.cos(theta), np.sin(theta))])
        frame = np.concatenate([top, side], axis=1)
        frame[:, _PANEL - 1 : _PANEL + 1] = 0
        return frame

    def _panel(self, project: Callable[[np.ndarray], np.ndarray], arms: list[tuple[float, float]]) -> np.ndarray:
        """One square view, centred between the start and the target.

        :param project: maps (..., 3) NED positions to (..., 2) panel coordinates (m), vertical up
        :param arms: unit directions, in panel coordinates, of the airframe segments to draw
        """
        canvas = Canvas(_PANEL, _PANEL)
        centre = project(0.5 * (self.start_position + self.target))
        half = 0.5 * float(np.max(np.abs(self.target - self.start_position))) + 5.0
        h_range, v_range = (centre[0] - half, centre[0] + half), (centre[1] - half, centre[1] + half)

        def to_px(point: np.ndarray) -> tuple[float, float]:
            return canvas.to_pixels(point[0], point[1], h_range, v_range)

        for frac in np.linspace(0.0, 1.0, 5) * (_PANEL - 1):
            canvas.line((frac, 0.0), (frac, _PANEL - 1.0), (225, 225, 225), 1.0)
            canvas.line((0.0, frac), (_PANEL - 1.0, frac), (225, 225, 225), 1.0)
        canvas.circle(to_px(project(self.target)), 8.0, (220, 40, 40))
        canvas.circle(to_px(project(self.start_position)), 3.0, (150, 150, 150))
        trail = project(np.asarray(self._trail)) if self._trail else np.empty((0, 2))
        canvas.polyline(np.array([to_px(point) for point in trail]), (60, 110, 220), 2.0)
        body = project(self.state[0:3])
        arm_length = 0.08 * half
        for direction in arms:
            offset = arm_length * np.asarray(direction)
            canvas.line(to_px(body - offset), to_px(body + offset), (20, 20, 20), 3.0)
        canvas.circle(to_px(body), 4.0, (20, 20, 20))
        return canvas.get()

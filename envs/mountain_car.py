"""The paper's mountain car: an under-powered car in a valley, rewarded near the right-hand hilltop.

This is Lever & Stafford's variant (noisy, explicit update, Gaussian-bump reward, no termination),
not Gymnasium's ``MountainCarContinuous``.
"""

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._validation import check_action, check_state
from .rendering import Canvas


def mountain_car_dynamics(
    x: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    eps1: np.ndarray,
    eps2: np.ndarray,
    *,
    x_min: float,
    x_max: float,
    v_max: float,
    force: float,
    gravity: float,
    hill_freq: float,
    velocity_noise_scale: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised MountainCar transition (explicit update). All array arguments broadcast.

    ``x' = x + v + eps1`` and ``v' = v + force*a - gravity*cos(hill_freq*x) + velocity_noise_scale*eps2``;
    then ``x'`` is clipped to ``[x_min, x_max]``, ``v'`` to ``[-v_max, v_max]``, and ``v' = 0`` wherever
    ``x'`` had to be clipped (the car stops at either wall). The action is used as given (not clipped).

    :param x: positions
    :param v: velocities
    :param a: actions
    :param eps1: position noise samples
    :param eps2: velocity noise samples (scaled by ``velocity_noise_scale``)
    :param x_min: left wall
    :param x_max: right wall
    :param v_max: speed limit
    :param force: acceleration per unit of action
    :param gravity: gravity coefficient of the hill slope term
    :param hill_freq: frequency of the hill ``sin(hill_freq * x)``
    :param velocity_noise_scale: factor applied to ``eps2``
    :return: the next positions and velocities
    """
    x = np.asarray(x, dtype=np.float64)
    x_next = x + v + eps1
    v_next = np.clip(v + force * a - gravity * np.cos(hill_freq * x) + velocity_noise_scale * eps2, -v_max, v_max)
    at_wall = (x_next < x_min) | (x_next > x_max)
    return np.clip(x_next, x_min, x_max), np.where(at_wall, 0.0, v_next)


def mountain_car_reward(x: np.ndarray, *, target: float, reward_width: float) -> np.ndarray:
    """Vectorised MountainCar reward ``exp(-reward_width * (x - target)^2)`` of the current position.

    :param x: positions
    :param target: the rewarded position
    :param reward_width: precision of the Gaussian bump
    """
    return np.exp(-reward_width * (np.asarray(x, dtype=np.float64) - target) ** 2)


class MountainCarEnv(gym.Env):
    """
    ## Description

    The mountain car of Lever & Stafford (AISTATS 2015). A car in the valley of the hill
    y = sin(3x) must rock back and forth to reach the right-hand slope around x = 0.6, because
    its engine cannot climb directly. Both position and velocity are noisy.

    ## Action Space

    A `ndarray` of shape `(1,)`: the throttle a in [-action_bound, action_bound] = [-1, 1].
    Actions outside the box are clipped to it (SB3 clips policy actions anyway). An action of
    another shape, or with NaN/inf, raises `ValueError` and leaves the state unchanged.

    ## Observation Space

    A float32 `ndarray` of shape `(2,)`:

    | Num | Observation  | Min   | Max  |
    |-----|--------------|-------|------|
    | 0   | position x   | -1.2  | 0.7  |
    | 1   | velocity v   | -0.07 | 0.07 |

    ## Rewards

    r = exp(-8 (x - 0.6)^2) for the current state (before the transition), in (0, 1].

    ## Transition

    Explicit update with eps1, eps2 ~ N(0, noise_std^2), noise_std = 0.02:

    - x' = x + v + eps1
    - v' = v + 0.001 a - 0.0025 cos(3x) + eps2 / 10

    x' is clipped to [-1.2, 0.7] and v' to [-0.07, 0.07]; when x' is clipped at either bound,
    v' = 0. Set `noise_std=0` for deterministic dynamics.

    ## Starting State

    s0 = (-0.5, 0), fixed. `reset(options={"state": [x, v]})` starts from another state in the bounds.

    ## Episode Truncation

    There is no termination; `gymnasium.make("rkhs/MountainCar-v0")` truncates after H = 100 steps.

    ## Arguments

    - `render_mode`: `None` or `"rgb_array"`.
    - `x_min`, `x_max`: position bounds (default -1.2, 0.7).
    - `v_max`: speed limit (default 0.07).
    - `action_bound`: the action box is [-action_bound, action_bound] (default 1).
    - `force`: acceleration per unit action (default 0.001).
    - `gravity`: slope coefficient (default 0.0025).
    - `hill_freq`: the hill is sin(hill_freq x) (default 3).
    - `noise_std`: standard deviation of eps1 and eps2 (default 0.02; 0 disables noise).
    - `velocity_noise_scale`: factor on eps2 in the velocity update (default 0.1, i.e. eps2 / 10).
    - `target`: centre of the reward bump (default 0.6).
    - `reward_width`: precision of the reward bump (default 8).
    - `initial_x`, `initial_v`: s0 (default -0.5, 0).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}
    observation_space: spaces.Box
    action_space: spaces.Box

    def __init__(
        self,
        render_mode: str | None = None,
        x_min: float = -1.2,
        x_max: float = 0.7,
        v_max: float = 0.07,
        action_bound: float = 1.0,
        force: float = 0.001,
        gravity: float = 0.0025,
        hill_freq: float = 3.0,
        noise_std: float = 0.02,
        velocity_noise_scale: float = 0.1,
        target: float = 0.6,
        reward_width: float = 8.0,
        initial_x: float = -0.5,
        initial_v: float = 0.0,
    ) -> None:
        """
        :param render_mode: ``None`` or ``"rgb_array"``
        :param x_min: left wall
        :param x_max: right wall
        :param v_max: speed limit
        :param action_bound: half-width of the symmetric action box
        :param force: acceleration per unit of action
        :param gravity: gravity coefficient of the slope term
        :param hill_freq: frequency of the hill sin(hill_freq * x)
        :param noise_std: standard deviation of both noise terms (0 for none)
        :param velocity_noise_scale: factor on the velocity noise
        :param target: centre of the reward bump
        :param reward_width: precision of the reward bump
        :param initial_x: starting position
        :param initial_v: starting velocity
        """
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        if not x_min < x_max or v_max <= 0 or action_bound <= 0 or noise_std < 0:
            raise ValueError("need x_min < x_max, v_max > 0, action_bound > 0 and noise_std >= 0")
        self.render_mode = render_mode
        self.action_bound = float(action_bound)
        self.noise_std = float(noise_std)
        #: keyword arguments of :func:`mountain_car_dynamics` and :func:`mountain_car_reward` for this instance
        self.dynamics_params: dict[str, Any] = {
            "x_min": float(x_min),
            "x_max": float(x_max),
            "v_max": float(v_max),
            "force": float(force),
            "gravity": float(gravity),
            "hill_freq": float(hill_freq),
            "velocity_noise_scale": float(velocity_noise_scale),
        }
        self.reward_params = {"target": float(target), "reward_width": float(reward_width)}

        self.action_space = spaces.Box(-self.action_bound, self.action_bound, shape=(1,), dtype=np.float32)
        #: the exact (float64) state bounds; observations are their float32 image
        self.state_space = spaces.Box(np.array([x_min, -v_max]), np.array([x_max, v_max]), dtype=np.float64)
        self.observation_space = spaces.Box(
            self.state_space.low.astype(np.float32), self.state_space.high.astype(np.float32), dtype=np.float32
        )
        self.initial_state = check_state([initial_x, initial_v], self.state_space)
        #: the current state (x, v), a float64 array of shape (2,)
        self.state = self.initial_state.copy()

    def _get_obs(self) -> np.ndarray:
        return self.state.astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start from s0, or from ``options["state"]`` when given.

        :param seed: seed for ``self.np_random``
        :param options: optional ``{"state": [x, v]}`` inside the state bounds
        """
        super().reset(seed=seed)
        state = options["state"] if options and "state" in options else self.initial_state
        self.state = check_state(state, self.state_space)
        return self._get_obs(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Pay the reward of the current state, then move.

        :param action: array of shape (1,) (a scalar is accepted); clipped to the action box
        """
        a = np.clip(check_action(action, self.action_space), -self.action_bound, self.action_bound)[0]
        x, v = self.state
        reward = float(mountain_car_reward(x, **self.reward_params))
        eps1, eps2 = self.np_random.normal(0.0, self.noise_std, size=2)
        self.state = np.array(mountain_car_dynamics(x, v, a, eps1, eps2, **self.dynamics_params))
        return self._get_obs(), reward, False, False, {}

    def render(self) -> np.ndarray | None:
        """A (300, 450, 3) uint8 frame: the hill, the target flag (green) and the car (red)."""
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; make the env with render_mode='rgb_array'.")
            return None
        p = self.dynamics_params
        x_range, y_range = (p["x_min"], p["x_max"]), (-1.3, 1.3)
        canvas = Canvas(450, 300)
        xs = np.linspace(p["x_min"], p["x_max"], 100)
        hill = np.array([canvas.to_pixels(xi, np.sin(p["hill_freq"] * xi), x_range, y_range) for xi in xs])
        canvas.polyline(hill, (0, 0, 0), width=2)
        target = self.reward_params["target"]
        flag_base = np.sin(p["hill_freq"] * target)
        canvas.line(
            canvas.to_pixels(target, flag_base, x_range, y_range),
            canvas.to_pixels(target, flag_base + 0.3, x_range, y_range),
            (0, 160, 0),
            width=2,
        )
        x = float(self.state[0])
        canvas.circle(canvas.to_pixels(x, np.sin(p["hill_freq"] * x) + 0.08, x_range, y_range), 9, (200, 0, 0))
        return canvas.get()

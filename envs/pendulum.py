"""The paper's pendulum swing-up: a torque-limited point-mass pendulum, noisy, rewarded upright."""

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._validation import check_action, check_state
from .rendering import Canvas

INTEGRATORS = ("semi_implicit", "explicit")


def wrap_angle(theta: np.ndarray) -> np.ndarray:
    """Wrap angles to ``[-pi, pi)`` (so ``-pi`` stays ``-pi`` and ``pi`` becomes ``-pi``).

    :param theta: angles in radians
    """
    wrapped = np.mod(np.asarray(theta, dtype=np.float64) + np.pi, 2.0 * np.pi) - np.pi
    # np.mod of a tiny negative number can round up to exactly 2*pi, which would give +pi
    return np.where(wrapped >= np.pi, wrapped - 2.0 * np.pi, wrapped)


def pendulum_dynamics(
    theta: np.ndarray,
    omega: np.ndarray,
    u: np.ndarray,
    eps: np.ndarray,
    *,
    dt: float,
    n_substeps: int,
    mass: float,
    length: float,
    g: float,
    friction: float,
    max_speed: float,
    velocity_noise_scale: float,
    integrator: str,
) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised PendulumSwingup transition: ``n_substeps`` Euler sub-steps, each with the same torque.

    With ``omega_dot(theta, omega) = (u - friction*omega + mass*g*length*sin(theta)) / (mass*length^2)``
    and the sub-step noise ``(eps1, eps2) = eps[..., k, :]``, each sub-step is

    - ``"semi_implicit"``: ``omega <- omega + omega_dot(theta, omega)*dt + velocity_noise_scale*eps2``,
      then ``theta <- theta + omega_new*dt + eps1``;
    - ``"explicit"``: both updates use the old ``(theta, omega)``.

    After each update ``omega`` is clipped to ``[-max_speed, max_speed]`` (so the clipped velocity
    moves ``theta``), and at the end of each sub-step ``theta`` is wrapped to ``[-pi, pi)``.
    The torque is used as given (not clipped).

    :param theta: angles from upright
    :param omega: angular velocities
    :param u: torques
    :param eps: noise of shape ``(..., n_substeps, 2)`` whose leading axes broadcast with ``theta``;
        column 0 perturbs ``theta``, column 1 (scaled) perturbs ``omega``
    :param dt: sub-step length
    :param n_substeps: number of sub-steps per MDP step
    :param mass: point mass
    :param length: rod length
    :param g: gravitational acceleration
    :param friction: viscous friction coefficient
    :param max_speed: angular speed limit
    :param velocity_noise_scale: factor on the velocity noise
    :param integrator: ``"semi_implicit"`` or ``"explicit"``
    :return: the next angles and angular velocities
    """
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
    eps = np.asarray(eps, dtype=np.float64)
    if eps.shape[-2:] != (n_substeps, 2):
        raise ValueError(f"eps must have trailing shape ({n_substeps}, 2), got {eps.shape}")
    theta = np.asarray(theta, dtype=np.float64)
    omega = np.asarray(omega, dtype=np.float64)
    inertia = mass * length**2
    for k in range(n_substeps):
        omega_dot = (u - friction * omega + mass * g * length * np.sin(theta)) / inertia
        omega_next = np.clip(omega + omega_dot * dt + velocity_noise_scale * eps[..., k, 1], -max_speed, max_speed)
        moving = omega_next if integrator == "semi_implicit" else omega
        theta = wrap_angle(theta + moving * dt + eps[..., k, 0])
        omega = omega_next
    return theta, omega


def pendulum_reward(theta: np.ndarray) -> np.ndarray:
    """Vectorised PendulumSwingup reward ``exp(-0.5 theta^2)`` of the current angle.

    :param theta: angles from upright, in ``[-pi, pi)``
    """
    return np.exp(-0.5 * np.asarray(theta, dtype=np.float64) ** 2)


class PendulumSwingupEnv(gym.Env):
    """
    ## Description

    The pendulum swing-up of Lever & Stafford (AISTATS 2015): a point mass on a massless rod,
    starting at rest hanging down, must be swung up and balanced upright. The torque limit (3)
    is below the gravity torque (m g l = 9.81), so the pendulum has to be swung. The paper
    gives no formula; this is the classic under-actuated point-mass form.

    ## Action Space

    A `ndarray` of shape `(1,)`: the torque u in [-max_torque, max_torque] = [-3, 3].
    Actions outside the box are clipped to it (SB3 clips policy actions anyway). An action of
    another shape, or with NaN/inf, raises `ValueError` and leaves the state unchanged.

    ## Observation Space

    A float32 `ndarray` of shape `(2,)`, the raw state (not cos/sin features):

    | Num | Observation                            | Min   | Max  |
    |-----|----------------------------------------|-------|------|
    | 0   | angle theta from upright, in [-pi, pi) | -pi   | pi   |
    | 1   | angular velocity omega                 | -4 pi | 4 pi |

    ## Rewards

    r = exp(-0.5 theta^2) for the current state (before the transition), in (0, 1].

    ## Transition

    One step is `n_substeps` = 2 sub-steps of `dt` = 0.05 with the same torque. With
    omega_dot = (u - mu omega + m g l sin theta) / (m l^2), m = l = 1, g = 9.81, mu = 0.01, and
    fresh eps1, eps2 ~ N(0, noise_std^2), noise_std = 0.02, in every sub-step, the default
    semi-implicit (symplectic) Euler sub-step is

    - omega <- omega + omega_dot(theta, omega) dt + 2 eps2
    - theta <- theta + omega_new dt + eps1

    `integrator="explicit"` moves theta with the old omega instead; it gains swing energy every
    sub-step, so a constant torque or noise alone spins the pendulum up. Within each sub-step
    omega is clipped to [-4 pi, 4 pi] as soon as it is updated (the clipped velocity moves theta),
    and theta is wrapped to [-pi, pi) at the end of the sub-step. Set `noise_std=0` for
    deterministic dynamics.

    ## Starting State

    s0 = (-pi, 0), hanging at rest. `reset(options={"state": [theta, omega]})` starts from another
    state, with theta in [-pi, pi] (wrapped to [-pi, pi)) and |omega| <= 4 pi.

    ## Episode Truncation

    There is no termination; `gymnasium.make("rkhs/PendulumSwingup-v0")` truncates after H = 400 steps.

    ## Arguments

    - `render_mode`: `None` or `"rgb_array"`.
    - `max_torque`: the action box is [-max_torque, max_torque] (default 3).
    - `max_speed`: angular speed limit (default 4 pi).
    - `dt`: sub-step length (default 0.05); `n_substeps`: sub-steps per step (default 2).
    - `mass`, `length`, `g`, `friction`: m, l, g, mu (default 1, 1, 9.81, 0.01).
    - `noise_std`: standard deviation of eps1 and eps2 (default 0.02; 0 disables noise).
    - `velocity_noise_scale`: factor on eps2 in the velocity update (default 2).
    - `initial_theta`, `initial_omega`: s0 (default -pi, 0).
    - `integrator`: `"semi_implicit"` (default) or `"explicit"`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    observation_space: spaces.Box
    action_space: spaces.Box

    def __init__(
        self,
        render_mode: str | None = None,
        max_torque: float = 3.0,
        max_speed: float = 4.0 * np.pi,
        dt: float = 0.05,
        n_substeps: int = 2,
        mass: float = 1.0,
        length: float = 1.0,
        g: float = 9.81,
        friction: float = 0.01,
        noise_std: float = 0.02,
        velocity_noise_scale: float = 2.0,
        initial_theta: float = -np.pi,
        initial_omega: float = 0.0,
        integrator: str = "semi_implicit",
    ) -> None:
        """
        :param render_mode: ``None`` or ``"rgb_array"``
        :param max_torque: half-width of the symmetric torque box
        :param max_speed: angular speed limit
        :param dt: sub-step length
        :param n_substeps: sub-steps per MDP step
        :param mass: point mass m
        :param length: rod length l
        :param g: gravitational acceleration
        :param friction: viscous friction coefficient mu
        :param noise_std: standard deviation of both noise terms (0 for none)
        :param velocity_noise_scale: factor on the velocity noise
        :param initial_theta: starting angle from upright
        :param initial_omega: starting angular velocity
        :param integrator: ``"semi_implicit"`` or ``"explicit"``
        """
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
        if max_torque <= 0 or max_speed <= 0 or dt <= 0 or n_substeps < 1 or mass <= 0 or length <= 0:
            raise ValueError("max_torque, max_speed, dt, mass and length must be positive and n_substeps >= 1")
        if noise_std < 0:
            raise ValueError("noise_std must be non-negative")
        self.render_mode = render_mode
        self.max_torque = float(max_torque)
        self.noise_std = float(noise_std)
        #: keyword arguments of :func:`pendulum_dynamics` for this instance
        self.dynamics_params: dict[str, Any] = {
            "dt": float(dt),
            "n_substeps": int(n_substeps),
            "mass": float(mass),
            "length": float(length),
            "g": float(g),
            "friction": float(friction),
            "max_speed": float(max_speed),
            "velocity_noise_scale": float(velocity_noise_scale),
            "integrator": integrator,
        }

        self.action_space = spaces.Box(-self.max_torque, self.max_torque, shape=(1,), dtype=np.float32)
        #: the exact (float64) state bounds; theta is kept in [-pi, pi), observations are the float32 image
        self.state_space = spaces.Box(np.array([-np.pi, -max_speed]), np.array([np.pi, max_speed]), dtype=np.float64)
        self.observation_space = spaces.Box(
            self.state_space.low.astype(np.float32), self.state_space.high.astype(np.float32), dtype=np.float32
        )
        self.initial_state = self._canonical_state([initial_theta, initial_omega])
        #: the current state (theta, omega), a float64 array of shape (2,)
        self.state = self.initial_state.copy()

    def _canonical_state(self, state) -> np.ndarray:
        """Validate a requested state and wrap its angle to [-pi, pi)."""
        theta, omega = check_state(state, self.state_space)
        return np.array([float(wrap_angle(theta)), omega])

    def _get_obs(self) -> np.ndarray:
        return self.state.astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start from s0, or from ``options["state"]`` when given.

        :param seed: seed for ``self.np_random``
        :param options: optional ``{"state": [theta, omega]}``, theta in [-pi, pi], |omega| <= max_speed
        """
        super().reset(seed=seed)
        state = options["state"] if options and "state" in options else self.initial_state
        self.state = self._canonical_state(state)
        return self._get_obs(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Pay the reward of the current state, then integrate ``n_substeps`` sub-steps.

        :param action: array of shape (1,) (a scalar is accepted); clipped to the torque box
        """
        u = np.clip(check_action(action, self.action_space), -self.max_torque, self.max_torque)[0]
        theta, omega = self.state
        reward = float(pendulum_reward(theta))
        eps = self.np_random.normal(0.0, self.noise_std, size=(self.dynamics_params["n_substeps"], 2))
        self.state = np.array(pendulum_dynamics(theta, omega, u, eps, **self.dynamics_params))
        return self._get_obs(), reward, False, False, {}

    def render(self) -> np.ndarray | None:
        """A (300, 300, 3) uint8 frame: the rod (red) from the pivot (black), upright pointing up."""
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; make the env with render_mode='rgb_array'.")
            return None
        canvas = Canvas(300, 300)
        view = (-1.25, 1.25)
        theta = float(self.state[0])
        pivot = canvas.to_pixels(0.0, 0.0, view, view)
        tip = canvas.to_pixels(np.sin(theta), np.cos(theta), view, view)
        canvas.line(pivot, tip, (200, 0, 0), width=8)
        canvas.circle(tip, 10, (120, 0, 0))
        canvas.circle(pivot, 5, (0, 0, 0))
        return canvas.get()

"""The paper's one-dimensional toy task: walk from 0 to the target at 3 under Gaussian noise."""

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._validation import check_action, check_state
from .rendering import Canvas


def toy_dynamics(
    s: np.ndarray, a: np.ndarray, eps: np.ndarray, *, state_low: float, state_high: float, reset_state: float
) -> np.ndarray:
    """Vectorised Toy transition: ``s' = s + a + eps``, sent to ``reset_state`` when it leaves the bounds.

    All array arguments broadcast against each other; the action is used as given (not clipped).

    :param s: current states
    :param a: actions
    :param eps: noise samples, N(0, noise_std^2) in the environment
    :param state_low: lower state bound
    :param state_high: upper state bound
    :param reset_state: where a state that leaves ``[state_low, state_high]`` is sent
    :return: the next states
    """
    s_next = np.asarray(s, dtype=np.float64) + a + eps
    return np.where((s_next < state_low) | (s_next > state_high), reset_state, s_next)


def toy_reward(s: np.ndarray, *, target: float) -> np.ndarray:
    """Vectorised Toy reward ``exp(-|s - target|)`` of the state in which the action is taken.

    :param s: states
    :param target: the rewarded position
    """
    return np.exp(-np.abs(np.asarray(s, dtype=np.float64) - target))


class ToyEnv(gym.Env):
    """
    ## Description

    The one-dimensional toy problem of Lever & Stafford (AISTATS 2015). A point on the segment
    [-4, 4] starts at 0 and is pushed by the action; the reward is highest at the target 3.
    A point pushed off the segment is sent back to 0.

    ## Action Space

    A `ndarray` of shape `(1,)`: the displacement a in [-action_bound, action_bound] = [-1, 1].
    Actions outside the box are clipped to it (SB3 clips policy actions anyway). An action of
    another shape, or with NaN/inf, raises `ValueError` and leaves the state unchanged.

    ## Observation Space

    A float32 `ndarray` of shape `(1,)`: the state s in [state_low, state_high] = [-4, 4].

    ## Rewards

    r(s_t) = exp(-|s_t - target|), with target = 3, paid for the state in which the action is taken
    (the state before the transition), so rewards lie in (0, 1].

    ## Transition

    s' = s + a + eps, eps ~ N(0, noise_std^2) with noise_std = 0.05. If s' < state_low or
    s' > state_high, then s' = reset_state = 0. Set `noise_std=0` for deterministic dynamics.

    ## Starting State

    s0 = initial_state = 0. `reset(options={"state": [s]})` starts from another state in the bounds.

    ## Episode Truncation

    The episode never terminates; `gymnasium.make("rkhs/Toy-v0")` truncates it after H = 20 steps.

    ## Arguments

    - `render_mode`: `None` or `"rgb_array"`.
    - `state_low`, `state_high`: state bounds (default -4, 4).
    - `action_bound`: the action box is [-action_bound, action_bound] (default 1).
    - `initial_state`: s0 (default 0).
    - `reset_state`: where a state that leaves the bounds is sent (default 0).
    - `target`: the rewarded position (default 3).
    - `noise_std`: standard deviation of the transition noise (default 0.05; 0 disables noise).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}
    observation_space: spaces.Box
    action_space: spaces.Box

    def __init__(
        self,
        render_mode: str | None = None,
        state_low: float = -4.0,
        state_high: float = 4.0,
        action_bound: float = 1.0,
        initial_state: float = 0.0,
        reset_state: float = 0.0,
        target: float = 3.0,
        noise_std: float = 0.05,
    ) -> None:
        """
        :param render_mode: ``None`` or ``"rgb_array"``
        :param state_low: lower state bound
        :param state_high: upper state bound
        :param action_bound: half-width of the symmetric action box
        :param initial_state: the starting state s0
        :param reset_state: where a state that leaves the bounds is sent
        :param target: the rewarded position
        :param noise_std: standard deviation of the Gaussian transition noise (0 for none)
        """
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        if not state_low < state_high:
            raise ValueError(f"state_low ({state_low}) must be below state_high ({state_high})")
        if not (state_low <= initial_state <= state_high and state_low <= reset_state <= state_high):
            raise ValueError("initial_state and reset_state must lie in [state_low, state_high]")
        if action_bound <= 0 or noise_std < 0:
            raise ValueError("action_bound must be positive and noise_std non-negative")
        self.render_mode = render_mode
        self.initial_state = float(initial_state)
        self.action_bound = float(action_bound)
        self.noise_std = float(noise_std)
        #: keyword arguments of :func:`toy_dynamics` and :func:`toy_reward` for this instance
        self.dynamics_params: dict[str, Any] = {
            "state_low": float(state_low),
            "state_high": float(state_high),
            "reset_state": float(reset_state),
        }
        self.reward_params = {"target": float(target)}

        self.action_space = spaces.Box(-self.action_bound, self.action_bound, shape=(1,), dtype=np.float32)
        #: the exact (float64) state bounds; observations are their float32 image
        self.state_space = spaces.Box(np.array([state_low]), np.array([state_high]), dtype=np.float64)
        self.observation_space = spaces.Box(
            self.state_space.low.astype(np.float32), self.state_space.high.astype(np.float32), dtype=np.float32
        )
        #: the current state, a float64 array of shape (1,)
        self.state = np.array([self.initial_state])

    def _get_obs(self) -> np.ndarray:
        return self.state.astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start from s0, or from ``options["state"]`` when given.

        :param seed: seed for ``self.np_random``
        :param options: optional ``{"state": [s]}`` with s in the state bounds
        """
        super().reset(seed=seed)
        state = options["state"] if options and "state" in options else self.initial_state
        self.state = check_state(state, self.state_space)
        return self._get_obs(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Pay the reward of the current state, then move.

        :param action: array of shape (1,) (a scalar is accepted); clipped to the action box
        """
        a = np.clip(check_action(action, self.action_space), -self.action_bound, self.action_bound)
        reward = float(toy_reward(self.state, **self.reward_params)[0])
        eps = self.np_random.normal(0.0, self.noise_std, size=1)
        self.state = toy_dynamics(self.state, a, eps, **self.dynamics_params)
        return self._get_obs(), reward, False, False, {}

    def render(self) -> np.ndarray | None:
        """An (80, 400, 3) uint8 frame: the segment, the target (green tick) and the state (red dot)."""
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; make the env with render_mode='rgb_array'.")
            return None
        low, high = self.dynamics_params["state_low"], self.dynamics_params["state_high"]
        x_range, y_range = (low - 0.25, high + 0.25), (-1.0, 1.0)
        canvas = Canvas(400, 80)
        canvas.line(
            canvas.to_pixels(low, 0.0, x_range, y_range),
            canvas.to_pixels(high, 0.0, x_range, y_range),
            (0, 0, 0),
            width=2,
        )
        target = self.reward_params["target"]
        canvas.line(
            canvas.to_pixels(target, -0.6, x_range, y_range),
            canvas.to_pixels(target, 0.6, x_range, y_range),
            (0, 160, 0),
            width=3,
        )
        canvas.circle(canvas.to_pixels(float(self.state[0]), 0.0, x_range, y_range), 8, (200, 0, 0))
        return canvas.get()

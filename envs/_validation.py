"""Input checks shared by the ``rkhs`` environments."""

import gymnasium
import numpy as np


def _as_checked_array(value, space: gymnasium.spaces.Box, name: str) -> np.ndarray:
    """``value`` as a fresh float64 array of ``space.shape``; a scalar is accepted for shape (1,)."""
    arr = np.array(value, dtype=np.float64)
    if arr.ndim == 0 and space.shape == (1,):
        arr = arr.reshape(1)
    if arr.shape != space.shape:
        raise ValueError(f"{name} has shape {arr.shape}, expected {space.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf: {arr}")
    return arr


def check_action(action, space: gymnasium.spaces.Box) -> np.ndarray:
    """Validate an action against a Box space and return it as a float64 array of the space's shape.

    Scalars and 0-d arrays are accepted when the space has shape ``(1,)``. The action is not
    clipped here; each environment documents how it treats values outside the box.

    :param action: the action passed to ``step``
    :param space: the environment's action space
    :return: a fresh float64 array of shape ``space.shape``
    :raises ValueError: if the shape does not match, or if the action contains NaN or inf
    """
    return _as_checked_array(action, space, "action")


def check_state(state, space: gymnasium.spaces.Box) -> np.ndarray:
    """Validate a state given to ``reset(options={"state": ...})`` against a Box space.

    :param state: the requested state
    :param space: the box the state must lie in (usually the observation space)
    :return: a fresh float64 array of shape ``space.shape``
    :raises ValueError: if the shape does not match, the state is not finite, or it lies outside the box
    """
    arr = _as_checked_array(state, space, "state")
    if np.any(arr < space.low) or np.any(arr > space.high):
        raise ValueError(f"state {arr} is outside the bounds [{space.low}, {space.high}]")
    return arr

"""Schedules for the step size and the exploration noise σ.

Values may be given as floats, as SB3 schedules (callables of the remaining progress, 1 → 0), or as
rl-zoo style ``"lin_X"`` strings, which become SB3's ``LinearSchedule(X, 0, 1)``.
"""

from collections.abc import Callable

import numpy as np
from stable_baselines3.common.utils import FloatSchedule, LinearSchedule

from sb3_rkhs.common.constants import SCALE_EPS


def as_schedule(value: float | str | Callable[[float], float], name: str) -> FloatSchedule:
    """Turn a float, a callable or a ``"lin_X"`` string into an SB3 ``FloatSchedule``.

    :param value: the constant, the schedule, or ``"lin_X"`` (linear from X to 0 over training)
    :param name: the hyperparameter's name, for error messages
    """
    if isinstance(value, str):
        if not value.startswith("lin_"):
            raise ValueError(f"{name} must be a float, a schedule or a 'lin_X' string, got {value!r}")
        try:
            start = float(value[len("lin_") :])
        except ValueError as exc:
            raise ValueError(f"{name}={value!r} is not of the form 'lin_X' with X a number") from exc
        return FloatSchedule(LinearSchedule(start, 0.0, 1.0))
    if isinstance(value, (int, float, np.floating)) and not isinstance(value, bool):
        if not np.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value}")
        return FloatSchedule(float(value))
    if callable(value):
        return FloatSchedule(value)
    raise ValueError(f"{name} must be a float, a schedule or a 'lin_X' string, got {value!r}")


def log_sigma_gradient(whitened_noise: np.ndarray, advantages: np.ndarray) -> np.ndarray:
    """Likelihood-ratio estimate of ∂J/∂log σ_k, with advantages scaled to unit variance.

    ∂ log π(a|s)/∂ log σ_k = z_k² − 1, with z = (a − mean(s))/σ; so the estimate is
    mean_t[Â_t (z_tk² − 1)] / std(Â).

    :param whitened_noise: (N, m) rows z_t
    :param advantages: (N,) advantage estimates
    """
    scale = float(np.std(advantages))
    if scale <= SCALE_EPS:
        return np.zeros(whitened_noise.shape[1])
    return np.mean((advantages / scale)[:, None] * (whitened_noise**2 - 1.0), axis=0)

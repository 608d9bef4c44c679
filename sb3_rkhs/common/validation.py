"""Argument checks shared by the constructors and the numerical routines.

Each check raises a ValueError that names the argument, what was expected and what was given, and
returns the value in its canonical type, so callers validate and convert in one line.
"""

import math
import numbers
import os
from typing import Any

import numpy as np


def check_int(name: str, value: Any, minimum: int) -> int:
    """``value`` as an int, or a ValueError unless it is an integer ≥ ``minimum`` (bools are refused).

    :param name: the argument's name, for the message
    :param value: the value to check
    :param minimum: the smallest accepted value
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_choice(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    """``value``, or a ValueError unless it is one of ``allowed``.

    :param name: the argument's name
    :param value: the value to check
    :param allowed: the accepted values
    """
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
    return value


def check_real(
    name: str,
    value: Any,
    low: float = -np.inf,
    high: float = np.inf,
    low_open: bool = False,
    high_open: bool = False,
    expected: str | None = None,
) -> float:
    """``value`` as a float, or a ValueError unless it is a finite real number in the interval.

    :param name: the argument's name
    :param value: the value to check (bools are refused)
    :param low: lower bound of the interval
    :param high: upper bound of the interval
    :param low_open: exclude ``low``
    :param high_open: exclude ``high``
    :param expected: what the message says is expected (default: "in [low, high]" with the bounds' brackets)
    """
    ok = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)) and math.isfinite(float(value))
    if ok:
        number = float(value)
        ok = (number > low if low_open else number >= low) and (number < high if high_open else number <= high)
    if not ok:
        if expected is None:
            expected = f"in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise ValueError(f"{name} must be {expected}, got {value!r}")
    return float(value)


def check_positive(name: str, value: Any, expected: str = "positive and finite") -> float:
    """``value`` as a float, or a ValueError unless it is a finite real number > 0.

    :param name: the argument's name
    :param value: the value to check
    :param expected: what the message says is expected
    """
    return check_real(name, value, 0.0, np.inf, low_open=True, expected=expected)


def check_matrix(value: Any, name: str, shape: str) -> np.ndarray:
    """``value`` as a float64 array, or a ValueError unless it is 2-D and finite.

    :param value: array-like
    :param name: the argument's name
    :param shape: the expected shape as the message gives it, e.g. ``"(n_samples, n_features)"``
    """
    array = np.asarray(value, dtype=np.float64)
    if array.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array of shape {shape}, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must contain only finite values")
    return array


def physical_memory() -> int | None:
    """The machine's physical memory in bytes (None where the OS does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return None


def check_memory(name: str, value: int, n_matrices: int, rows: int, cols: int | None = None) -> None:
    """A ValueError, before anything is allocated, if ``n_matrices`` float64 arrays of ``rows × cols``
    would not fit in the machine's physical memory (a setting that would otherwise end in the OOM killer).

    :param name: the setting that sizes the arrays
    :param value: its value
    :param n_matrices: arrays held at once
    :param rows: rows of each array
    :param cols: columns of each array (default: ``rows``)
    """
    cols = rows if cols is None else cols
    needed = 8 * n_matrices * int(rows) * int(cols)
    available = physical_memory()
    if available is not None and needed > available:
        raise ValueError(
            f"{name}={value} would need about {needed / 2**30:.1f} GiB for {n_matrices} float64 arrays of "
            f"{rows} × {cols}, more than this machine's {available / 2**30:.1f} GiB: lower it"
        )

"""Statistics over seeds: mean ± standard error, interquartile mean and its bootstrap confidence interval.

The IQM and the percentile bootstrap follow rliable (Agarwal et al., NeurIPS 2021) for one task:
the IQM is the mean of the middle 50% of the runs (``scipy.stats.trim_mean(x, 0.25)``), and its
confidence interval is the 2.5 and 97.5 percentiles of the IQMs of seeds resampled with
replacement, drawn from a fixed seed so that a report is reproducible.
"""

from collections.abc import Sequence

import numpy as np

#: bootstrap resamples of :func:`bootstrap_ci`
N_RESAMPLES = 2000

#: seed of the bootstrap's generator
BOOTSTRAP_SEED = 0


def mean_se(values: np.ndarray | list[float]) -> tuple[float, float]:
    """Mean and standard error of the mean (sample std with ddof=1 over √n; nan for one value).

    :param values: one value per seed
    """
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        raise ValueError("mean_se needs at least one value")
    se = float(np.std(x, ddof=1) / np.sqrt(x.size)) if x.size > 1 else float("nan")
    return float(np.mean(x)), se


def iqm(values: np.ndarray | list[float], axis: int = -1) -> np.ndarray | float:
    """Interquartile mean: drop the lowest and the highest ``floor(n/4)`` values, average the rest.

    :param values: values along ``axis``
    :param axis: the axis of the seeds
    """
    x = np.sort(np.asarray(values, dtype=float), axis=axis)
    n = x.shape[axis]
    if n == 0:
        raise ValueError("iqm needs at least one value")
    cut = int(0.25 * n)
    middle = np.take(x, np.arange(cut, n - cut), axis=axis)
    result = np.mean(middle, axis=axis)
    return float(result) if np.ndim(result) == 0 else result


def bootstrap_ci(
    values: np.ndarray | list[float],
    confidence: float = 0.95,
    n_resamples: int = N_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float]:
    """Percentile-bootstrap confidence interval of the IQM over seeds.

    :param values: one value per seed
    :param confidence: coverage of the interval
    :param n_resamples: bootstrap resamples
    :param seed: seed of the resampling generator
    """
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        raise ValueError("bootstrap_ci needs at least one value")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    rng = np.random.default_rng(seed)
    resamples = x[rng.integers(0, x.size, size=(n_resamples, x.size))]
    stats = iqm(resamples, axis=1)
    tail = 100.0 * (1.0 - confidence) / 2.0
    low, high = np.percentile(stats, [tail, 100.0 - tail])
    return float(low), float(high)


def intervals_overlap(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Whether two closed intervals share a point.

    :param a: (low, high)
    :param b: (low, high)
    """
    return a[0] <= b[1] and b[0] <= a[1]


def hold(x: np.ndarray | Sequence[float], y: np.ndarray | Sequence[float], grid: np.ndarray) -> np.ndarray:
    """Zero-order hold: at each grid point, the value of the latest point at or before it.

    A learning curve evaluated at ``x`` is the policy's return until its next evaluation, so this
    is how curves of seeds evaluated at different step counts are put on one grid (grid points
    before the first evaluation take the first value).

    :param x: increasing evaluation points
    :param y: values at ``x``
    :param grid: where to read the curve
    """
    index = np.searchsorted(np.asarray(x, dtype=float), grid, side="right") - 1
    return np.asarray(y, dtype=float)[np.clip(index, 0, None)]

"""Wall-clock timing of short calls, for the speed benchmarks."""

import time
from collections.abc import Callable

import numpy as np


def best_time(fn: Callable[[], object], repeats: int, inner: int) -> float:
    """The best, over ``repeats`` rounds of ``inner`` calls, of the mean seconds per call of ``fn``.

    The best round is the one least disturbed by other work on the machine.

    :param fn: the call to time
    :param repeats: rounds
    :param inner: calls per round
    """
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(inner):
            fn()
        best = min(best, (time.perf_counter() - start) / inner)
    return float(best)

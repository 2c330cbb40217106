"""Timing helpers shared by the sections."""

import time
from collections.abc import Callable, Sequence

import numpy as np


def best_of(function: Callable[[], object], repeats: int) -> float:
    """The shortest of ``repeats`` wall-clock times of ``function()``, s (``perf_counter``).

    The minimum is the least disturbed by other processes on the machine.
    """
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def percentile_ms(times_s: Sequence[float], q: float) -> float:
    """The ``q``-th percentile (0-100) of durations given in s, in ms."""
    return float(np.percentile(np.asarray(times_s) * 1e3, q))

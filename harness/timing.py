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


def median_difference_interval(
    a: Sequence[float], b: Sequence[float], *, confidence: float = 0.99, resamples: int = 4000
) -> tuple[float, float, float]:
    """The median of the paired differences ``a[i] - b[i]`` (each pair timed back to back, so
    that the machine's drift falls on both) and its bootstrap percentile interval at
    ``confidence`` (the pairs resampled with replacement, ``resamples`` times; a fixed seed)."""
    differences = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    rng = np.random.default_rng(13)
    medians = np.median(rng.choice(differences, (resamples, differences.size)), axis=1)
    tail = 100 * (1 - confidence) / 2
    low, high = np.percentile(medians, [tail, 100 - tail])
    return float(np.median(differences)), float(low), float(high)

"""Is a replicate another record, or record 1 again? Cheap checks for copies and slices.

A replicate confirms an effect only if its noise and its record-specific errors are its own
(:mod:`app.identification.replication`). A record passed as its own replicate, or a slice of
it, repeats record 1's errors and "confirms" whatever record 1 shows. Two tests, each linear in
the records' length (no search over all alignments):

- **Time histories** (:func:`copied_run`): the replicate's samples equal a contiguous run of a
  first record's samples, for every signal the two share (inputs and outputs; the time vector
  is not compared, so that a slice whose clock was set back to zero is still found). The run
  is located from one sample, the replicate's largest value of the shared signal whose value
  occurs least often in the first record; each start that puts it on an equal sample is
  checked on a few samples first, then on the whole run.
- **Frequency responses** (:func:`same_response`): the responses equal the first's at every
  shared frequency of every shared pair (a copy, or a slice of the frequency grid).

"Equal" is to :data:`ROUND_OFF`: a copy written out to 7 significant digits is still a copy,
while the noise of any real estimate differs from record to record by far more.
"""

from collections.abc import Sequence

import numpy as np

from app.identification.measurement import FrequencyMeasurement, TimeRecord
from app.physics.channels import INPUTS, OUTPUTS, pair_name

ROUND_OFF = 1e-6
"""Relative difference below which two samples or two responses are the same number: seven
significant digits, far below any record-to-record noise (an H1 estimate at coherence 0.999
and 100 averages still scatters by 0.2 %; a sensor's noise is far above 1e-6 of its range)."""

MIN_SHARED_FREQUENCIES = 3
"""Fewest shared frequencies on which equal responses make a replicate a copy (the fewest usable
points a channel may keep)."""

PREFIX = 8
"""Samples compared first at each candidate start, before the whole run."""


def signals(record: TimeRecord) -> dict[str, np.ndarray]:
    """The record's inputs and outputs by name (the time vector left out)."""
    named = {**record.inputs, **record.outputs}
    return {name: np.asarray(named[name], dtype=float) for name in (*INPUTS, *OUTPUTS)
            if name in named}  # fmt: skip


def copied_run(first: TimeRecord, other: TimeRecord) -> int | None:
    """The index of ``first``'s sample at which ``other``'s samples begin, when every signal
    the two share equals ``first``'s over that contiguous run (to :data:`ROUND_OFF` of the
    signal's largest magnitude in ``first``); None when they do not, or share no signal."""
    mine, theirs = signals(first), signals(other)
    shared = [name for name in mine if name in theirs]
    n, total = len(other.t), len(first.t)
    if not shared or n == 0 or n > total:
        return None
    tolerance = {name: ROUND_OFF * max(float(np.nanmax(np.abs(mine[name]))), 1e-300)
                 for name in shared}  # fmt: skip
    starts = _candidate_starts(mine, theirs, shared, tolerance, n, total)
    for name in shared:  # a few samples at every candidate first
        if starts.size == 0:
            return None
        window = np.arange(min(PREFIX, n))
        close = np.abs(mine[name][starts[:, None] + window] - theirs[name][window])
        starts = starts[np.all(close <= tolerance[name], axis=1)]
    for start in starts:
        if all(
            np.allclose(mine[name][start : start + n], theirs[name], rtol=0.0,
                        atol=tolerance[name], equal_nan=True)
            for name in shared
        ):  # fmt: skip
            return int(start)
    return None


def _candidate_starts(
    mine: dict[str, np.ndarray],
    theirs: dict[str, np.ndarray],
    shared: Sequence[str],
    tolerance: dict[str, float],
    n: int,
    total: int,
) -> np.ndarray:
    """The starts in ``first`` at which the replicate's anchor sample (its largest magnitude of
    the shared signal whose value ``first`` holds least often) would fall, in order."""
    best: np.ndarray | None = None
    for name in shared:
        values = theirs[name]
        if not np.any(np.isfinite(values)):
            continue
        anchor = int(np.nanargmax(np.abs(values)))
        at = np.flatnonzero(np.abs(mine[name] - values[anchor]) <= tolerance[name]) - anchor
        if best is None or at.size < best.size:
            best = at
        if best.size <= 1:
            break
    if best is None:
        return np.array([], dtype=int)
    return best[(best >= 0) & (best <= total - n)]


def same_response(first: FrequencyMeasurement, other: FrequencyMeasurement) -> int:
    """The number of frequencies at which ``other``'s responses equal ``first``'s on every
    pair the two share (to :data:`ROUND_OFF`, relative), when they do at all of at least
    :data:`MIN_SHARED_FREQUENCIES` shared frequencies; else 0."""
    pairs = {pair_name(name): channel for name, channel in first.channels.items()}
    shared = [(pairs[pair_name(name)], channel) for name, channel in other.channels.items()
              if pair_name(name) in pairs]  # fmt: skip
    omega, theirs = np.asarray(first.omega, dtype=float), np.asarray(other.omega, dtype=float)
    if not shared or omega.size == 0:
        return 0
    at = np.clip(np.searchsorted(omega, theirs), 0, omega.size - 1)
    below = np.clip(at - 1, 0, omega.size - 1)
    at = np.where(np.abs(omega[below] - theirs) < np.abs(omega[at] - theirs), below, at)
    match = np.abs(omega[at] - theirs) <= ROUND_OFF * theirs
    if np.count_nonzero(match) < MIN_SHARED_FREQUENCIES:
        return 0
    for mine, channel in shared:
        a, b = np.asarray(mine.response)[at[match]], np.asarray(channel.response)[match]
        if not np.all(np.abs(a - b) <= ROUND_OFF * np.abs(a)):
            return 0
    return int(np.count_nonzero(match))

"""An input's trim: stated by the user, or the mean of the quiet stretch before the excitation.

A time-domain match simulates the deflections from trim, so the trim taken is removed from the
whole record: an error of ``e`` rad in it acts as a step of ``e`` held for the whole manoeuvre.
One noisy sample is a poor trim (a noisy JSBSim record's first aileron sample was 0.012045
rad against the known 0.011633, and took phi's Theil coefficient from 0.056 to 0.146); the
mean of the samples before the excitation has the noise's standard error over their number.
"""

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

MAD_TO_STD = 1.4826
"""Standard deviation per median absolute deviation, for Gaussian noise."""

DEPARTURE_MULTIPLE = 5.0
"""The excitation starts at the first sample further than this many noise standard deviations
from the initial level: white Gaussian noise passes it with a probability of 5.7e-7 per sample
(1 in 1.7e6 samples, 9.6 hours at 50 Hz)."""

DEPARTURE_RUN = 3
"""Consecutive samples outside the band that mark the departure: an excitation stays out, a
noise spike does not (three white-noise samples beyond even 3 sigma in a row: 2e-8)."""

MIN_QUIET_SAMPLES = 20
"""Fewest samples of a quiet stretch (and of the stretch the noise is first estimated from):
the MAD of 20 differences estimates the noise to about 25 %."""

MIN_QUIET_S = 0.5
"""Shortest quiet stretch, s (with :data:`MIN_QUIET_SAMPLES`, whichever is longer)."""

SMOOTHING_SAMPLES = 5
"""Samples of the moving mean whose last crossing of the level before the departure is taken
as the excitation's onset (the quiet stretch ends there)."""

MAX_PASSES = 10
"""Most passes of the quiet stretch's level and noise, each from the samples before the last
departure found."""

MAX_SPREAD_RATIO = 4.0
"""Largest ratio of a quiet stretch's spread to the noise of its differences: 1 for white
noise, ``1 / sqrt(1 - rho)`` for noise of lag-one correlation ``rho`` (4 at rho = 0.94)."""

MAX_CORRELATION = 0.98
"""Largest lag-one correlation of the quiet samples used to widen the standard error."""

Source = Literal["stated", "quiet_stretch", "record_mean", "none"]


@dataclass(frozen=True)
class Trim:
    """The trim of one input.

    Attributes
    ----------
    value : trim, in the input's unit (rad for a surface)
    source : ``"stated"`` (by the request), ``"quiet_stretch"`` (the mean before the
        excitation), ``"record_mean"`` (no quiet stretch: the whole record's mean, the fallback)
        or ``"none"`` (not removed: the inputs are deflections from trim already)
    window_s : ``(start, end)`` of the samples averaged, s on the record's time; None unless
        estimated
    std_error : standard error of ``value``, in its unit; None when stated, not removed, or
        for the record mean of an excitation (not a random error)
    note : what was done, in words
    """

    value: float
    source: Source
    window_s: tuple[float, float] | None
    std_error: float | None
    note: str


def input_trim(
    t: np.ndarray, values: np.ndarray, stated: float | None = None, onset: int | None = None
) -> Trim:
    """The trim of an input sampled at ``t`` (s): ``stated`` if given, else the mean of the
    quiet stretch before its excitation (:func:`quiet_stretch`), ended at ``onset`` (samples:
    where another input of the record starts moving) if that is sooner, else the record's mean.

    Notes
    -----
    The quiet stretch's mean ``m = (1/n) sum x_k`` has the standard error
    ``s / sqrt(n) * sqrt((1 + rho) / (1 - rho))``, ``s`` the samples' standard deviation and
    ``rho`` their lag-one correlation (corrected for its bias ``-(1 + 4 rho) / n`` about a
    sample mean, Marriott and Pope 1954, and clipped to [0, 0.98]): the variance of the mean of an
    AR(1) sequence for ``n >> 1 / (1 - rho)`` (Bayley and Hammersley 1946, the effective number
    of samples ``n (1 - rho) / (1 + rho)``), which is the white-noise ``s / sqrt(n)`` for
    uncorrelated noise and wider for filtered noise.
    """
    if stated is not None:
        return Trim(float(stated), "stated", None, None, "stated by the request")
    quiet = quiet_stretch(values, float(t[1] - t[0]))
    if quiet is not None and onset is not None:
        quiet = min(quiet, onset)
    if quiet is None:
        shortest = max(MIN_QUIET_SAMPLES, int(np.ceil(MIN_QUIET_S / (t[1] - t[0]))))
        return Trim(
            float(np.mean(values)), "record_mean", (float(t[0]), float(t[-1])), None,
            f"no quiet stretch of at least {shortest} samples before the excitation: the "
            "record's mean, right for an excitation about trim (a sweep, a multisine, a "
            "doublet) and biased for one that is not (a step); state the trim to be sure",
        )  # fmt: skip
    window = values[:quiet]
    return Trim(
        float(np.mean(window)), "quiet_stretch", (float(t[0]), float(t[quiet - 1])),
        mean_std_error(window),
        f"the mean of the {quiet} samples before the excitation",
    )  # fmt: skip


def quiet_stretch(values: np.ndarray, step_s: float) -> int | None:
    """The number of samples before the excitation starts, or None when fewer than
    ``max(MIN_QUIET_SAMPLES, MIN_QUIET_S / step_s)`` (no quiet stretch).

    From the first ``shortest`` samples, the level ``median(x)`` and the noise ``sigma = 1.4826
    MAD(x)``; the excitation departs at the first sample with ``|x - level| > 5 sigma``; the
    level and noise are then taken again from every sample before it, until the departure
    stays put (at most :data:`MAX_PASSES` passes). The stretch ends at the excitation's onset:
    the last crossing of the level by a 5-sample moving mean before the departure (a sweep
    leaves the band some samples after it starts). A stretch is quiet only if its spread is
    noise: ``sigma`` at most :data:`MAX_SPREAD_RATIO` times ``1.4826 MAD(diff(x)) / sqrt 2``,
    the noise of its sample-to-sample differences (equal for white noise, 2.2 times for noise
    of lag-one correlation 0.8, a hundred times for a slow sweep already under way). A signal
    that never departs is quiet throughout (a held input).
    """
    shortest = max(MIN_QUIET_SAMPLES, int(np.ceil(MIN_QUIET_S / step_s)))
    if values.size < shortest:
        return None
    quiet = shortest
    for _ in range(MAX_PASSES):
        head = values[:quiet]
        level = float(np.median(head))
        sigma = _robust_std(head - level)
        departure = _departure(np.abs(values - level) > DEPARTURE_MULTIPLE * sigma)
        if departure <= quiet:
            break
        quiet = departure
    if not sigma <= MAX_SPREAD_RATIO * _robust_std(np.diff(head)) / np.sqrt(2.0):
        return None
    if departure >= values.size:
        return int(values.size)
    onset = _onset(values[: departure + 1] - level)
    return onset if onset >= shortest else None


def _departure(outside: np.ndarray) -> int:
    """The first sample of the first run of :data:`DEPARTURE_RUN` samples ``outside`` the
    band; the record's length when there is none."""
    runs = np.convolve(outside, np.ones(DEPARTURE_RUN, dtype=int), mode="valid")
    first = np.flatnonzero(runs == DEPARTURE_RUN)
    return int(first[0]) if first.size else int(outside.size)


def _robust_std(x: np.ndarray) -> float:
    """``1.4826 median |x - median(x)|``: the standard deviation of Gaussian ``x``, blind to a
    few outliers."""
    return MAD_TO_STD * float(np.median(np.abs(x - np.median(x))))


def _onset(deviation: np.ndarray) -> int:
    """Where the excitation starts: the sample after the last moving-mean window of
    ``deviation`` (from the initial level, ending at the departure) whose sign is not the
    departure's; 0 when every window has its sign."""
    width = min(SMOOTHING_SAMPLES, deviation.size)
    smoothed = np.convolve(deviation, np.ones(width) / width, mode="valid")
    sign = np.sign(smoothed[-1])
    opposite = np.flatnonzero(np.sign(smoothed) != sign)
    return 0 if opposite.size == 0 else int(opposite[-1]) + width


def mean_std_error(x: np.ndarray) -> float:
    """Standard error of the mean of ``x``, widened for its lag-one correlation (see
    :func:`input_trim`), in the unit of ``x``."""
    centred = x - np.mean(x)
    variance = float(np.mean(centred**2))
    if variance == 0.0:
        return 0.0
    rho = float(np.mean(centred[1:] * centred[:-1])) / variance
    rho += (1.0 + 4.0 * rho) / x.size  # the estimate's bias about a sample mean
    rho = min(max(rho, 0.0), MAX_CORRELATION)
    std = float(np.std(x, ddof=1))
    return float(std / np.sqrt(x.size) * float(np.sqrt((1.0 + rho) / (1.0 - rho))))


def input_trims(
    t: np.ndarray,
    inputs: Mapping[str, np.ndarray],
    stated: Mapping[str, float] | None = None,
    *,
    remove: bool = True,
) -> dict[str, Trim]:
    """Per input, its :class:`Trim` (:func:`input_trim`); with ``remove`` false, 0 (the
    inputs are deflections from trim already).

    The aircraft is at trim only until the first input moves, so every quiet stretch ends at
    the earliest of the inputs' own: a wings-leveller's aileron, which follows the rudder's
    response, stays within its noise band for a while after the rudder starts, and its own
    stretch ran 0.5 s into the manoeuvre, a trim 6 of its standard errors off (issue 22)."""
    if not remove:
        none = Trim(0.0, "none", None, None, "not removed: the inputs are deflections from trim")
        return {name: none for name in inputs}
    step = float(t[1] - t[0])
    ends = [quiet_stretch(np.asarray(x, dtype=float), step) for x in inputs.values()]
    onset = min((end for end in ends if end is not None), default=None)
    return {name: input_trim(t, x, (stated or {}).get(name), onset) for name, x in inputs.items()}

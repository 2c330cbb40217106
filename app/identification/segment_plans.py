"""How the records are cut into segments: the composite windows' lengths (CIFER's guidelines,
Tischler and Remple 2012, ch. 7-8), the whole record where it is exact, whole periods of a
periodic input, the band each serves, and how much each window's segments weigh in time."""

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from scipy import fft, signal

from app.identification.binning import segment_averages
from app.identification.end_matching import settled
from app.identification.errors import MeasurementError
from app.identification.excitation import excited_band
from app.identification.measurement import MIN_USABLE_POINTS, TimeRecord
from app.identification.periodicity import MIN_PERIODS, detect_period
from app.identification.records import (
    MIN_SAMPLES,
    UNIFORM_TOLERANCE,
    moving_inputs,
    sample_rate,
)

CYCLES_PER_SEGMENT = 2.0
"""A window is used from where a segment holds this many cycles: below, the Hann window leaves
too few cycles for a stable estimate (``omega_low = 2 * 2 pi / T_segment``)."""


TARGET_SEGMENTS = 8
"""The longest default window is the longest whose segments in all are equivalent to this many
independent ones (about a sixth of a single record at 80 % overlap, CIFER's fifth), and at
most half the longest record, CIFER's limit (a segment as long as its record leaks what the
record starts and ends with, a slow spiral's drift): longer segments resolve a lightly damped
mode with less smoothing bias, more segments average the noise."""


SHORTEST_WINDOW_CYCLES = 20.0
"""The shortest default window holds this many cycles of the band's top: CIFER's guideline for
the shortest window (Tischler and Remple 2012, ch. 7), fine enough at high frequency, where the
response is smooth and many averages pay."""


WINDOW_COUNT = 5
"""Default number of window lengths, log-spaced from the longest to the shortest (CIFER
combines up to five)."""


MIN_SEGMENTS = 4
"""Fewest Hann segments an estimate may average: with one, the coherence is 1 whatever the
noise."""


TOP_OF_BAND = 0.2
"""Default upper band edge as a fraction of the sample rate (0.4 of Nyquist): data systems
sample at five or more times the highest frequency of interest, and their anti-aliasing
filters distort the response well below Nyquist."""


OVERLAP = 0.8
"""Default fraction of a Hann segment shared with the next, as CIFER overlaps sweeps: from 2/3
on, the squared Hann windows of consecutive segments sum to a constant, so a sweep's passing
frequency weighs alike in the input and in the delayed output wherever it falls (at 50 % the
sum ripples by a factor of 2, and a clean sweep's estimate is biased by several degrees)."""


@dataclass(frozen=True)
class SegmentPlan:
    """How the records are cut into segments of one length.

    Attributes
    ----------
    sample_rate : Hz
    nperseg, noverlap : samples per segment and samples shared by consecutive segments
    band : ``(low, high)`` of the reported grid, rad/s
    segments : segments per record
    window : ``"hann"`` (Welch's overlapped segments), ``"boxcar"`` (whole periods of a
        periodic input, the last ``segments`` periods of each record) or ``"record"`` (each
        whole record, end-matched (:func:`~app.identification.end_matching.end_matched`) and
        zero-padded to the longest, one
        transform with no window)
    """

    sample_rate: float
    nperseg: int
    noverlap: int
    band: tuple[float, float]
    segments: tuple[int, ...]
    window: str = "hann"

    @property
    def lowest(self) -> float:
        """The lowest frequency this window serves, rad/s: two cycles per Hann segment, the
        first harmonic of a period."""
        cycles = 1.0 if self.window == "boxcar" else CYCLES_PER_SEGMENT
        return cycles * 2.0 * np.pi * self.sample_rate / self.nperseg

    @property
    def taper(self) -> str:
        """The window's shape: Hann, or rectangular (whole periods, whole records)."""
        return "hann" if self.window == "hann" else "boxcar"


def detected_periodic_plan(
    records: Sequence[TimeRecord], options: dict[str, Any]
) -> list[SegmentPlan] | None:
    """The plan of whole periods when no window is given and the inputs repeat
    (:func:`~app.identification.periodicity.detect_period`); None otherwise, or when the
    period found cannot serve the band (then Hann windows do)."""
    if options["nperseg"] is not None or options["windows_s"] is not None:
        return None
    detection = detect_period(records)
    if detection is None:
        return None
    try:
        return [plan_segments(records, band_rad_s=options["band_rad_s"],
                              period_s=detection.period_s,
                              excited_rad_s=options["excited_rad_s"])]  # fmt: skip
    except MeasurementError:
        return None


@lru_cache(maxsize=32)
def window_samples(name: str, n: int) -> np.ndarray:
    """The periodic window ``name`` (``"hann"``, ``"boxcar"``) of ``n`` samples, read-only."""
    window: np.ndarray = signal.get_window(name, n)
    window.setflags(write=False)
    return window


def line_omega(lines: np.ndarray | int, plan: SegmentPlan) -> np.ndarray:
    """Frequencies of the spectral lines ``lines``, rad/s."""
    return np.asarray(2.0 * np.pi * plan.sample_rate * np.asarray(lines) / plan.nperseg)


def lines_in_band(plan: SegmentPlan) -> slice:
    """The spectral lines inside the band that the window serves (from
    :attr:`SegmentPlan.lowest`), consecutive; raise if fewer than 3."""
    omega = line_omega(np.arange(plan.nperseg // 2 + 1), plan)
    low = max(plan.band[0], plan.lowest)
    lines = np.flatnonzero((omega >= low * (1 - 1e-9)) & (omega <= plan.band[1]))
    if lines.size < MIN_USABLE_POINTS:
        raise MeasurementError(
            f"band_rad_s {list(plan.band)} holds {lines.size} spectral lines (spacing "
            f"{line_omega(1, plan):.4g} rad/s); at least {MIN_USABLE_POINTS} are needed: widen it",
            field="band_rad_s",
        )
    return slice(int(lines[0]), int(lines[-1]) + 1)


def count_segments(sizes: Sequence[int], nperseg: int, noverlap: int) -> tuple[int, ...]:
    return tuple(max((n - noverlap) // (nperseg - noverlap), 0) for n in sizes)


def _longest_nperseg(sizes: Sequence[int], overlap: float) -> int:
    """The longest segment (at most the longest record) whose segments in all are equivalent
    to ``TARGET_SEGMENTS`` independent ones."""

    def enough(n: int) -> bool:
        noverlap = int(overlap * n)
        window = window_samples("hann", n)
        segments = count_segments(sizes, n, noverlap)
        return segment_averages(window, noverlap, segments) >= TARGET_SEGMENTS

    low, high = MIN_SAMPLES, max(sizes)
    while low < high:
        mid = (low + high + 1) // 2
        if enough(mid):
            low = mid
        else:
            high = mid - 1
    return low


def fast_length(nperseg: int, *, least: int = MIN_SAMPLES) -> int:
    """A nearby FFT-friendly length, at most ``nperseg`` and at least ``least`` when one exists
    (a large prime length can make the FFT ten times slower)."""
    fast = fft.prev_fast_len(nperseg, real=True)
    return fast if fast >= least else nperseg


def _default_windows(
    sizes: Sequence[int], overlap: float, band: tuple[float | None, float] | None, rate: float
) -> list[int]:
    """Default window lengths, samples: see
    :func:`~app.identification.spectra.estimate_frequency_response`; ``band``'s
    low edge None: the longest window's own (two of its cycles)."""
    longest = fast_length(min(_longest_nperseg(sizes, overlap), max(sizes) // 2))
    if band is not None and band[0] is not None:
        needed = int(np.ceil(CYCLES_PER_SEGMENT * 2.0 * np.pi * rate / band[0]))
        if needed > longest:
            fast = fft.next_fast_len(needed, real=True)
            longest = fast if fast <= max(sizes) else needed
    top = band[1] if band is not None else 2.0 * np.pi * TOP_OF_BAND * rate
    shortest = int(np.ceil(SHORTEST_WINDOW_CYCLES * 2.0 * np.pi * rate / top))
    shortest = min(max(shortest, MIN_SAMPLES), longest)
    lengths = np.geomspace(longest, shortest, WINDOW_COUNT) if shortest < longest else [longest]
    shorter = {fast_length(int(round(n)), least=int(round(n * 0.9))) for n in lengths[1:]}
    return [longest, *sorted(shorter - {longest}, reverse=True)]


def plan_windows(
    records: Sequence[TimeRecord],
    *,
    band_rad_s: tuple[float, float] | None = None,
    nperseg: int | None = None,
    windows_s: Sequence[float] | None = None,
    overlap: float = OVERLAP,
    period_s: float | None = None,
    excited_rad_s: tuple[float, float] | None = None,
) -> list[SegmentPlan]:
    """The windows of an estimate, longest first, all on one band (see
    :func:`~app.identification.spectra.estimate_frequency_response`); windows that hold fewer than
    4 segments in all are
    left out. By default the first is each whole record, end-matched and with no window, when
    the aircraft's state has settled at both ends of every record
    (:func:`~app.identification.end_matching.settled`).
    ``excited_rad_s``: the band the inputs excite (None: found from the records,
    :func:`~app.identification.excitation.excited_band`), which bounds the default band. Raise
    ``MeasurementError`` when the records cannot resolve the band."""
    given = [name for name, v in (("period_s", period_s), ("nperseg", nperseg),
                                  ("windows_s", windows_s)) if v is not None]  # fmt: skip
    if len(given) > 1:
        raise MeasurementError(f"give one of {' and '.join(given)}, not both", field=given[1])
    excited = excited_rad_s or _excited(records)
    if nperseg is not None or period_s is not None:
        return [
            plan_segments(
                records,
                band_rad_s=band_rad_s,
                nperseg=nperseg,
                overlap=overlap,
                period_s=period_s,
                excited_rad_s=excited,
            )  # fmt: skip
        ]
    rate = sample_rate(records)
    if windows_s is None:
        sizes = [r.t.size for r in records]
        if band_rad_s is not None:  # before the windows its low edge sets
            _check_band(band_rad_s, rate, max(sizes))
        lengths = _default_windows(sizes, overlap, band_rad_s or _top_only(rate, excited), rate)
        hann = _plans(records, lengths, band_rad_s, overlap, excited)
        if not settled(records):
            return hann
        whole = SegmentPlan(rate, max(sizes), 0, hann[0].band, (1,) * len(sizes), "record")
        return [whole, *hann]
    lengths = []
    for k, seconds in enumerate(windows_s):
        n = int(round(seconds * rate)) if np.isfinite(seconds) else 0
        if n < MIN_SAMPLES:
            raise MeasurementError(
                f"a window of {seconds} s holds {n} samples at {rate:.6g} Hz; at least "
                f"{MIN_SAMPLES} are needed",
                field=f"windows_s.{k}",
            )
        lengths.append(n)
    if not lengths:
        raise MeasurementError("give at least one window length", field="windows_s")
    return _plans(records, sorted(set(lengths), reverse=True), band_rad_s, overlap, excited)


def _plans(
    records: Sequence[TimeRecord],
    lengths: Sequence[int],
    band_rad_s: tuple[float, float] | None,
    overlap: float,
    excited: tuple[float, float],
) -> list[SegmentPlan]:
    """The plans of windows ``lengths`` (samples, longest first) on one band."""
    longest = plan_segments(records, band_rad_s=band_rad_s, nperseg=lengths[0], overlap=overlap,
                            excited_rad_s=excited)  # fmt: skip
    sizes = [r.t.size for r in records]
    plans = [longest]
    for n in lengths[1:]:
        noverlap = int(overlap * n)
        segments = count_segments(sizes, n, noverlap)
        plan = SegmentPlan(longest.sample_rate, n, noverlap, longest.band, segments)
        lines = line_omega(np.arange(n // 2 + 1), plan)
        served = np.count_nonzero((lines >= max(plan.lowest, plan.band[0])) &
                                  (lines <= plan.band[1]))  # fmt: skip
        if sum(segments) >= MIN_SEGMENTS and served >= MIN_USABLE_POINTS:
            plans.append(plan)
    return plans


def plan_segments(
    records: Sequence[TimeRecord],
    *,
    band_rad_s: tuple[float, float] | None = None,
    nperseg: int | None = None,
    overlap: float = OVERLAP,
    period_s: float | None = None,
    excited_rad_s: tuple[float, float] | None = None,
) -> SegmentPlan:
    """The plan of the longest window, or of the one window ``nperseg`` or ``period_s``, of an
    estimate (see :func:`~app.identification.spectra.estimate_frequency_response`;
    ``excited_rad_s`` as in
    :func:`plan_windows`); raise ``MeasurementError`` when the records cannot resolve the
    band."""
    if not 0.0 <= overlap < 1.0:
        raise MeasurementError(f"{overlap=} must be in [0, 1)", field="overlap")
    rate = sample_rate(records)
    sizes = [r.t.size for r in records]
    if band_rad_s is not None:
        _check_band(band_rad_s, rate, max(sizes))
    excited = excited_rad_s or _excited(records)
    if period_s is not None:
        return _periodic_plan(sizes, rate, band_rad_s, period_s, nperseg, excited)
    if nperseg is None:
        nperseg = _default_windows(sizes, overlap, band_rad_s or _top_only(rate, excited), rate)[0]
    lowest = CYCLES_PER_SEGMENT * 2.0 * np.pi * rate / nperseg
    band = band_rad_s or default_band(lowest, rate, excited)
    if band[0] < lowest * (1.0 - 1e-9):
        raise MeasurementError(
            f"{nperseg=} samples hold {band[0] * nperseg / (2 * np.pi * rate):.3g} cycles of "
            f"the band's low edge; at least {CYCLES_PER_SEGMENT:g} are needed",
            field="nperseg",
        )
    noverlap = int(overlap * nperseg)
    segments = count_segments(sizes, nperseg, noverlap)
    _check_segments(segments, sizes, nperseg, rate, band)
    return SegmentPlan(rate, nperseg, noverlap, (float(band[0]), float(band[1])), segments)


def _periodic_plan(
    sizes: Sequence[int],
    rate: float,
    band: tuple[float, float] | None,
    period_s: float,
    nperseg: int | None,
    excited: tuple[float, float],
) -> SegmentPlan:
    """Segments of one period each, the last whole periods of every record, no window."""
    if nperseg is not None:
        raise MeasurementError("give nperseg or period_s, not both", field="nperseg")
    period = int(round(period_s * rate)) if np.isfinite(period_s) and period_s > 0 else 0
    if period < MIN_SAMPLES or abs(period_s * rate - period) > UNIFORM_TOLERANCE:
        raise MeasurementError(
            f"period_s = {period_s} s must be a whole number of samples (at least "
            f"{MIN_SAMPLES}) at {rate:.6g} Hz",
            field="period_s",
        )
    band = band or default_band(2.0 * np.pi * rate / period, rate, excited)
    segments = tuple(n // period for n in sizes)
    if sum(segments) < MIN_PERIODS:
        raise MeasurementError(
            f"the records hold {sum(segments)} whole period(s) of {period / rate:.6g} s in all; "
            f"at least {MIN_PERIODS} are needed: add records or periods, or leave period_s out "
            "(Hann-windowed segments)",
            field="period_s",
        )
    return SegmentPlan(rate, period, 0, (float(band[0]), float(band[1])), segments, "boxcar")


def default_band(lowest: float, rate: float, excited: tuple[float, float]) -> tuple[float, float]:
    """The default band, rad/s: from ``lowest`` (what the longest window or the period serves)
    to :data:`TOP_OF_BAND` of the sample rate, narrowed to the band the inputs excite
    (``excited``, :func:`~app.identification.excitation.excited_band`) where it is inside."""
    low = max(lowest, excited[0])
    high = min(2.0 * np.pi * TOP_OF_BAND * rate, excited[1])
    return (low, high) if low < high else (lowest, 2.0 * np.pi * TOP_OF_BAND * rate)


def _top_only(rate: float, excited: tuple[float, float]) -> tuple[None, float]:
    """The default band's top alone (its low edge is the longest window's, not yet known)."""
    return None, min(2.0 * np.pi * TOP_OF_BAND * rate, excited[1])


def _excited(records: Sequence[TimeRecord]) -> tuple[float, float]:
    """The band the records' moving inputs excite, rad/s."""
    return excited_band(records, tuple(moving_inputs(records)))


def _check_band(band: tuple[float, float], rate: float, longest: int) -> None:
    """Raise unless the band lies between one cycle per longest record and Nyquist."""
    low, high = (float(b) for b in band)
    floor, nyquist = 2.0 * np.pi * rate / longest, np.pi * rate
    if not (np.isfinite(low) and np.isfinite(high) and 0.0 < low < high):
        raise MeasurementError(
            f"band_rad_s must satisfy 0 < low < high, got {band}", field="band_rad_s"
        )
    if low < floor or high > nyquist:
        raise MeasurementError(
            f"band_rad_s {[low, high]} is outside what the records can resolve: from "
            f"{floor:.4g} rad/s (one cycle of the longest record) to {nyquist:.4g} rad/s "
            f"(Nyquist at {rate:.6g} Hz)",
            field="band_rad_s",
        )


def _check_segments(
    segments: Sequence[int],
    sizes: Sequence[int],
    nperseg: int,
    rate: float,
    band: tuple[float, float],
) -> None:
    if sum(segments) >= MIN_SEGMENTS:
        return
    shortest = int(np.argmin(sizes))
    raise MeasurementError(
        f"the records are too short for the band from {band[0]:.4g} rad/s: it needs segments "
        f"of {nperseg / rate:.4g} s (two cycles) and the records hold {sum(segments)}, at "
        f"least {MIN_SEGMENTS} are needed (records.{shortest} lasts {sizes[shortest] / rate:.4g}"
        " s); lengthen or add records, or raise the band's low edge",
        field=f"records.{shortest}.t",
    )


def time_correlation(plans: Sequence[SegmentPlan], sizes: Sequence[int]) -> np.ndarray:
    """``<c_j c_k> / sqrt(<c_j^2> <c_k^2>)`` of the windows' weights in time, ``(K, K)``:
    ``c(t)`` is the sum of the squared windows of a plan's segments over every record."""
    coverage = np.zeros((len(plans), sum(sizes)))
    starts = np.cumsum([0, *sizes])
    for k, plan in enumerate(plans):
        for start, size, count in zip(starts[:-1], sizes, plan.segments, strict=True):
            _add_coverage(coverage[k, start : start + size], plan, count)
    gram = coverage @ coverage.T
    norm = np.sqrt(np.diag(gram))
    return np.asarray(gram / np.outer(norm, norm))


def _add_coverage(out: np.ndarray, plan: SegmentPlan, count: int) -> None:
    """Add ``c(t)`` of one record cut into ``count`` segments of ``plan`` to ``out`` (the
    record's samples): one over a whole record; else the squared window of every segment,
    added a piece of one step at a time (piece ``j`` of segment ``s`` lands ``s + j`` steps
    from the first segment)."""
    if plan.window == "record":
        out += 1.0
        return
    squared = window_samples(plan.taper, plan.nperseg) ** 2
    step = plan.nperseg - plan.noverlap
    first = out.size - count * plan.nperseg if plan.window == "boxcar" else 0
    padded = np.zeros(first + (count + -(-plan.nperseg // step)) * step)  # whole steps
    for at in range(0, plan.nperseg, step):
        piece = squared[at : at + step]
        rows = padded[first + at : first + at + count * step].reshape(count, step)
        rows[:, : piece.size] += piece
    out += padded[: out.size]

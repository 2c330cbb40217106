"""Frequency responses estimated from measured time histories: H1 spectral estimates.

Every record (manoeuvre) is cut into segments: Hann-windowed and overlapping (Welch's method),
or, for records that are whole periods of a periodic input flown to its steady state, one
period each with no window, whose DFT at the harmonics is exact (no leakage: a periodic signal
is a sum of those harmonics). The auto and cross spectra of all segments of all records are
summed at each spectral line (each record counts by its number of segments), the lines are
merged onto a log-spaced grid (:mod:`app.identification.binning`), and the estimate at each
point is

    H1 = G_xy / G_xx

with ``x`` the aileron and ``y`` the output (Bendat and Piersol, *Random Data*, 4th ed.,
sec. 9.2), its coherence and standard deviations from the noise power measured at its lines.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import fft, signal

from app.identification.binning import LineSpectra, segment_averages, smooth
from app.identification.compare import MIN_USABLE_POINTS, check_usable_channel, usable
from app.identification.errors import MeasurementError
from app.identification.measurement import (
    DB_PER_NEPER,
    ChannelMeasurement,
    FrequencyMeasurement,
    TimeRecord,
)
from app.physics.channels import DEFAULT_INPUT

MIN_SAMPLES = 16
"""Fewest samples a record may have."""

UNIFORM_TOLERANCE = 0.01
"""Largest departure of one sampling step from the record's mean step, as a fraction of it."""

CYCLES_PER_SEGMENT = 2.0
"""The band starts where a segment holds this many cycles: below, the Hann window leaves too
few cycles for a stable estimate (``omega_low = 2 * 2 pi / T_segment``)."""

TARGET_SEGMENTS = 8
"""The default segment length is the longest giving at least this many segments in all: longer
segments resolve a lightly damped mode with less smoothing bias, more segments average the
noise."""

MIN_SEGMENTS = 4
"""Fewest Hann segments an estimate may average: with one, the coherence is 1 whatever the
noise."""

MIN_PERIODS = 2
"""Fewest whole periods an exact estimate may average: the scatter of two measures the noise
at every harmonic (pooled over neighbouring harmonics to enough degrees of freedom)."""

TOP_OF_BAND = 0.2
"""Default upper band edge as a fraction of the sample rate (0.4 of Nyquist): data systems
sample at five or more times the highest frequency of interest, and their anti-aliasing
filters distort the response well below Nyquist."""

MOVING_FRACTION = 0.01
"""An input moves when its standard deviation exceeds 1 % of the larger input's: a held input
then moves at most 1 % as much as the excited one, and its part of each output is at most 1 %
times the ratio of the two inputs' responses, which the coherence and the stated error show as
noise; a larger motion of both is a dual-input record, which a single-input estimate would
bias."""

DEFAULT_POINTS = 100
"""Default number of log-spaced frequency bins."""

EXCITED_POWER = 1e-4
"""Lines whose input power is below this fraction of the strongest line's are left out: the
input does not excite them (a multisine's other harmonics, beyond a sweep's ends)."""


@dataclass(frozen=True)
class SegmentPlan:
    """How the records are cut into segments.

    Attributes
    ----------
    sample_rate : Hz
    nperseg, noverlap : samples per segment and samples shared by consecutive segments
    band : ``(low, high)`` of the reported grid, rad/s
    segments : segments per record
    window : ``"hann"`` (Welch's overlapped segments) or ``"boxcar"`` (whole periods of a
        periodic input, the last ``segments`` periods of each record)
    """

    sample_rate: float
    nperseg: int
    noverlap: int
    band: tuple[float, float]
    segments: tuple[int, ...]
    window: str = "hann"


def estimate_frequency_response(
    records: Sequence[TimeRecord],
    *,
    band_rad_s: tuple[float, float] | None = None,
    points: int | None = None,
    nperseg: int | None = None,
    overlap: float = 0.5,
    period_s: float | None = None,
) -> FrequencyMeasurement:
    """H1 estimates of ``output / input`` and the coherence, from uniformly sampled records.

    The records excite one input (:func:`excited_input`); the channels are named as pairs, a
    bare output for the aileron's (``"beta"``), ``"<output>/delta_r"`` for the rudder's.

    Parameters
    ----------
    records : manoeuvres, all at one sample rate and with the same outputs (rad, rad/s)
    band_rad_s : ``(low, high)`` of the reported grid, rad/s; None: from ``2 * 2 pi / T_seg``
        (two cycles per segment; with ``period_s``, the first harmonic) to
        ``2 pi * 0.2 * sample_rate``
    points : number of log-spaced bins in the band (default 100); bins that hold no excited
        spectral line are left out, so the grid may be shorter
    nperseg : samples per Hann segment; None: the longest that cuts the records into 8
        segments in all, but at least two cycles of the band's low edge
    overlap : fraction of a Hann segment shared with the next, in [0, 1)
    period_s : period of a periodic input, s, a whole number of samples, when every record is
        whole periods of the steady-state response to it: each record's last
        ``floor(T_record / period_s)`` periods are the segments (no window, no overlap), and
        the lines are the harmonics of ``1 / period_s``; None: Hann segments

    Returns
    -------
    FrequencyMeasurement
        on the points' frequencies (the input-power-weighted centroid of their lines), rad/s;
        per channel the H1 response, the coherence, and ``std_magnitude_db`` /
        ``std_phase_deg``: the random error of each point (from its noise power and
        equivalent number of averages, floored at 1 %) and its remaining smoothing bias, in
        quadrature; ``averages`` is the smallest number of equivalent averages;
        ``dropped_points`` counts, per channel, the points of coherence < 0.6 (kept in the
        measurement for plotting, left out of every comparison and fit)

    Raises
    ------
    MeasurementError
        naming the field (``records.<i>.<signal>``, ``band_rad_s``, ``period_s``...): signals
        of different lengths, non-finite samples (a gap), non-uniform time (the first bad
        index), records at different sample rates or with different outputs, a band outside
        what the records can resolve, records too short for the band or holding fewer than 4
        Hann segments (2 periods) in all, a period that is not a whole number of samples, fewer than
        3 points of coherence >= 0.6

    Notes
    -----
    The number of averages behind a point, ``n_d``, is the number of segments times the
    number of lines merged into it, each corrected for correlation: consecutive Hann segments
    overlap (Welch 1967: at 50 % overlap neighbours' spectra correlate by ``rho = 0.028``),
    and neighbouring lines of one Hann-windowed segment are correlated (``rho = 4/9`` for
    adjacent lines), so ``n_d`` is the equivalent number of independent averages
    ``K / (1 + 2 sum_j (1 - j/K) rho_j)``. Whole periods without a window are independent at
    every harmonic.

    Welch's segments assume that their input content is random and independent. A periodic
    input (a multisine or a sweep flown repeatedly) cut into segments that are not whole
    periods leaks between harmonics, and the same leakage recurs in every record, which no
    averaging or coherence shows: give ``period_s`` for such data.

    References
    ----------
    P. D. Welch, "The use of fast Fourier transform for the estimation of power spectra",
    IEEE Trans. Audio Electroacoustics 15 (1967) 70-73. R. Pintelon and J. Schoukens,
    *System Identification: A Frequency Domain Approach*, 2nd ed., Wiley, 2012, ch. 2
    (periodic excitations measured over whole periods).
    """
    names = _check_records(records)
    if points is not None and points < MIN_USABLE_POINTS:
        raise MeasurementError(f"{points=} must be at least {MIN_USABLE_POINTS}", field="points")
    plan = plan_segments(
        records, band_rad_s=band_rad_s, nperseg=nperseg, overlap=overlap, period_s=period_s
    )
    input_name = excited_input(records)
    spectra = _line_spectra(records, names, plan, input_name)
    smoothed = smooth(spectra, plan.band, points or DEFAULT_POINTS)
    for i, name in enumerate(names):  # before the measurement refuses an output's NaN estimates
        check_usable_channel(name, smoothed.coherence[i], field=f"records.0.{name}")
    channels = {
        (name if input_name == DEFAULT_INPUT else f"{name}/{input_name}"): ChannelMeasurement(
            response=smoothed.response[i],
            coherence=smoothed.coherence[i],
            std_magnitude_db=DB_PER_NEPER * smoothed.std_log[i],
            std_phase_deg=np.degrees(smoothed.std_log[i]),
        )
        for i, name in enumerate(names)
    }
    measurement = FrequencyMeasurement(
        omega=smoothed.omega,
        channels=channels,
        averages=float(np.min(smoothed.averages)),
        dropped_points={
            n: int(np.count_nonzero(~usable(c.coherence))) for n, c in channels.items()
        },
    )
    return measurement


def _omega(lines: np.ndarray | int, plan: SegmentPlan) -> np.ndarray:
    """Frequencies of the spectral lines ``lines``, rad/s."""
    return np.asarray(2.0 * np.pi * plan.sample_rate * np.asarray(lines) / plan.nperseg)


def _lines_in_band(plan: SegmentPlan) -> np.ndarray:
    """Indices of the spectral lines inside the band; raise if fewer than 3."""
    omega = _omega(np.arange(plan.nperseg // 2 + 1), plan)
    lines = np.flatnonzero((omega >= plan.band[0] * (1 - 1e-9)) & (omega <= plan.band[1]))
    if lines.size < MIN_USABLE_POINTS:
        raise MeasurementError(
            f"band_rad_s {list(plan.band)} holds {lines.size} spectral lines (spacing "
            f"{_omega(1, plan):.4g} rad/s); at least {MIN_USABLE_POINTS} are needed: widen it",
            field="band_rad_s",
        )
    return lines


# -- checks --------------------------------------------------------------------------------------
def _check_records(records: Sequence[TimeRecord]) -> tuple[str, ...]:
    """Validate every record; return the output names (the same in every record)."""
    if not records:
        raise MeasurementError("at least one record is needed", field="records")
    names = tuple(records[0].outputs)
    if not names:
        raise MeasurementError("the record has no output signal", field="records.0")
    for i, record in enumerate(records):
        if tuple(record.outputs) != names:
            raise MeasurementError(
                f"records.{i} has outputs {list(record.outputs)}, records.0 has {list(names)}; "
                "every record must hold the same outputs",
                field=f"records.{i}",
            )
        _check_record(i, record)
    return names


def excited_input(records: Sequence[TimeRecord]) -> str:
    """The one input the records excite (``delta_a`` or ``delta_r``).

    An input moves in a record when its standard deviation exceeds :data:`MOVING_FRACTION` of
    the larger input's; the other is held, and its residual motion enters the estimate as
    noise. Raises ``MeasurementError`` when both inputs move in a record (the single-input
    ratio ``G_yu / G_uu`` is then biased by the other input: that needs the multi-input
    estimate), when no input moves, or when records excite different inputs.
    """
    excited: list[str] = []
    for i, record in enumerate(records):
        spread = {name: float(np.std(values)) for name, values in record.inputs.items()}
        largest = max(spread.values())
        moving = [
            name for name, s in spread.items() if largest > 0 and s > MOVING_FRACTION * largest
        ]
        if not moving:
            raise MeasurementError(
                f"records.{i}: no input moves (delta_a and delta_r are constant)",
                field=f"records.{i}.{next(iter(spread))}",
            )
        if len(moving) > 1:
            raise MeasurementError(
                f"records.{i}: delta_a and delta_r both move (standard deviations "
                f"{spread['delta_a']:.3g} and {spread['delta_r']:.3g} rad); the responses to "
                "two inputs that move at once need a multi-input (conditioned) estimate, which "
                "the service does not make yet: fly one input at a time, holding the other, "
                "or send the estimated frequency responses",
                field=f"records.{i}.delta_r",
            )
        excited.append(moving[0])
    if len(set(excited)) > 1:
        other = next(i for i, name in enumerate(excited) if name != excited[0])
        raise MeasurementError(
            f"records.0 excites {excited[0]} and records.{other} {excited[other]}: one "
            "time-history measurement estimates the responses to one input; send the sweeps "
            "of the other input as a measurement of their own",
            field=f"records.{other}",
        )
    return excited[0]


def _check_record(i: int, record: TimeRecord) -> None:
    t = np.asarray(record.t, dtype=float)
    if t.ndim != 1 or t.size < MIN_SAMPLES:
        raise MeasurementError(
            f"a record needs at least {MIN_SAMPLES} samples, got {t.size}", field=f"records.{i}.t"
        )
    if not record.inputs:
        raise MeasurementError(
            "a record needs an input: delta_a or delta_r", field=f"records.{i}.delta_a"
        )
    for name, values in (("t", t), *record.inputs.items(), *record.outputs.items()):
        values = np.asarray(values, dtype=float)
        if values.shape != t.shape:
            raise MeasurementError(
                f"{name} has {values.size} samples, t has {t.size}", field=f"records.{i}.{name}"
            )
        _check_finite(values, t, f"records.{i}.{name}")
    _check_uniform(t, f"records.{i}.t")


def _check_finite(values: np.ndarray, t: np.ndarray, field: str) -> None:
    """Raise on a run of non-finite samples (a gap), naming its first and last index."""
    bad = ~np.isfinite(values)
    if not bad.any():
        return
    first = int(np.argmax(bad))
    last = first + int(np.argmax(~bad[first:])) - 1 if not bad[first:].all() else bad.size - 1
    at = f" (t = {t[first]:.6g} s)" if np.isfinite(t[first]) else ""
    raise MeasurementError(
        f"samples {first} to {last}{at} are not finite (a gap of {last - first + 1}); "
        "split the record at the gap into two records",
        field=field,
    )


def _check_uniform(t: np.ndarray, field: str) -> None:
    step = (t[-1] - t[0]) / (t.size - 1)
    if not step > 0:
        raise MeasurementError("time must increase", field=field)
    bad = np.flatnonzero(np.abs(np.diff(t) - step) > UNIFORM_TOLERANCE * step)
    if bad.size:
        k = int(bad[0]) + 1
        raise MeasurementError(
            f"time is not uniformly sampled: first bad index {k}, t[{k}] - t[{k - 1}] = "
            f"{t[k] - t[k - 1]:.6g} s against a mean step of {step:.6g} s",
            field=field,
        )


def _sample_rate(records: Sequence[TimeRecord]) -> float:
    """The common sample rate, Hz; raise if records differ by more than 1 %."""
    rates = [(r.t.size - 1) / (r.t[-1] - r.t[0]) for r in records]
    for i, rate in enumerate(rates):
        if abs(rate - rates[0]) > UNIFORM_TOLERANCE * rates[0]:
            raise MeasurementError(
                f"records.{i} is sampled at {rate:.6g} Hz, records.0 at {rates[0]:.6g} Hz; "
                "resample to one rate",
                field=f"records.{i}.t",
            )
    return float(np.mean(rates))


# -- the segment plan ----------------------------------------------------------------------------
def _count_segments(sizes: Sequence[int], nperseg: int, noverlap: int) -> tuple[int, ...]:
    return tuple(max((n - noverlap) // (nperseg - noverlap), 0) for n in sizes)


def _default_nperseg(sizes: Sequence[int], overlap: float) -> int:
    """The longest segment (at most the shortest record) giving ``TARGET_SEGMENTS`` in all."""
    low, high = MIN_SAMPLES, min(sizes)
    while low < high:
        mid = (low + high + 1) // 2
        if sum(_count_segments(sizes, mid, int(overlap * mid))) >= TARGET_SEGMENTS:
            low = mid
        else:
            high = mid - 1
    return low


def _fast_nperseg(
    sizes: Sequence[int], overlap: float, band: tuple[float, float] | None, rate: float
) -> int:
    """Default segment length: the longest giving ``TARGET_SEGMENTS`` in all (the finest
    resolution, hence the least smoothing of lightly damped modes, that keeps 8 averages), but
    at least two cycles of the band's low edge; moved to a nearby FFT-friendly size (a large
    prime length can make the FFT ten times slower) when that keeps both conditions."""
    longest = _default_nperseg(sizes, overlap)
    needed = 0 if band is None else int(np.ceil(CYCLES_PER_SEGMENT * 2.0 * np.pi * rate / band[0]))
    if needed > longest:
        fast = fft.next_fast_len(needed, real=True)
        return fast if fast <= min(sizes) else needed
    fast = fft.prev_fast_len(longest, real=True)
    return fast if fast >= max(needed, MIN_SAMPLES) else longest


def plan_segments(
    records: Sequence[TimeRecord],
    *,
    band_rad_s: tuple[float, float] | None = None,
    nperseg: int | None = None,
    overlap: float = 0.5,
    period_s: float | None = None,
) -> SegmentPlan:
    """The segment length, overlap and band of an estimate (see
    :func:`estimate_frequency_response`); raise ``MeasurementError`` when the records cannot
    resolve the band."""
    if not 0.0 <= overlap < 1.0:
        raise MeasurementError(f"{overlap=} must be in [0, 1)", field="overlap")
    rate = _sample_rate(records)
    sizes = [r.t.size for r in records]
    if band_rad_s is not None:
        _check_band(band_rad_s, rate, max(sizes))
    if period_s is not None:
        return _periodic_plan(sizes, rate, band_rad_s, period_s, nperseg)
    if nperseg is None:
        nperseg = _fast_nperseg(sizes, overlap, band_rad_s, rate)
    lowest = CYCLES_PER_SEGMENT * 2.0 * np.pi * rate / nperseg
    band = band_rad_s or (lowest, 2.0 * np.pi * TOP_OF_BAND * rate)
    if band[0] < lowest * (1.0 - 1e-9):
        raise MeasurementError(
            f"{nperseg=} samples hold {band[0] * nperseg / (2 * np.pi * rate):.3g} cycles of "
            f"the band's low edge; at least {CYCLES_PER_SEGMENT:g} are needed",
            field="nperseg",
        )
    noverlap = int(overlap * nperseg)
    segments = _count_segments(sizes, nperseg, noverlap)
    _check_segments(segments, sizes, nperseg, rate, band)
    return SegmentPlan(rate, nperseg, noverlap, (float(band[0]), float(band[1])), segments)


def _periodic_plan(
    sizes: Sequence[int],
    rate: float,
    band: tuple[float, float] | None,
    period_s: float,
    nperseg: int | None,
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
    band = band or (2.0 * np.pi * rate / period, 2.0 * np.pi * TOP_OF_BAND * rate)
    segments = tuple(n // period for n in sizes)
    if sum(segments) < MIN_PERIODS:
        raise MeasurementError(
            f"the records hold {sum(segments)} whole period(s) of {period / rate:.6g} s in all; "
            f"at least {MIN_PERIODS} are needed: add records or periods, or leave period_s out "
            "(Hann-windowed segments)",
            field="period_s",
        )
    return SegmentPlan(rate, period, 0, (float(band[0]), float(band[1])), segments, "boxcar")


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
    segments: Sequence[int], sizes: Sequence[int], nperseg: int, rate: float, band: tuple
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


# -- spectra -------------------------------------------------------------------------------------
def _line_spectra(
    records: Sequence[TimeRecord], names: Sequence[str], plan: SegmentPlan, input_name: str
) -> LineSpectra:
    """The spectra of the excited lines in the band, summed over every segment of every
    record; lines whose input power is below ``EXCITED_POWER`` of the strongest are left out
    (a multisine's unexcited harmonics, beyond a sweep's ends: no estimate exists there)."""
    lines = _lines_in_band(plan)
    gxx = np.zeros(lines.size)
    gxy = np.zeros((len(names), lines.size), dtype=complex)
    gyy = np.zeros((len(names), lines.size))
    for record, count in zip(records, plan.segments, strict=True):
        if count == 0:
            continue
        signals = np.stack([record.inputs[input_name], *(record.outputs[n] for n in names)])
        Z = _transforms(signals, plan, count)[:, lines, :]  # scaling cancels in H1, gamma^2
        x, y = Z[0], Z[1:]
        gxx += np.einsum("fk,fk->f", x.conj(), x).real
        gxy += np.einsum("fk,cfk->cf", x.conj(), y)
        gyy += np.einsum("cfk,cfk->cf", y.conj(), y).real
    excited = gxx > EXCITED_POWER * gxx.max()
    window = signal.get_window(plan.window, plan.nperseg)
    return LineSpectra(
        omega=_omega(lines[excited], plan),
        gxx=gxx[excited],
        gxy=gxy[:, excited],
        gyy=gyy[:, excited],
        resolution=float(_omega(1, plan)),
        window=window,
        segments=sum(plan.segments),
        segment_averages=segment_averages(window, plan.noverlap, plan.segments),
    )


def _transforms(signals: np.ndarray, plan: SegmentPlan, count: int) -> np.ndarray:
    """Spectra of the ``count`` segments of one record, shape (signals, frequencies, count)."""
    with fft.set_workers(-1):
        if plan.window == "boxcar":  # whole periods: the exact DFT at the harmonics
            periods = signals[:, signals.shape[1] - count * plan.nperseg :]
            spectra = fft.rfft(periods.reshape(signals.shape[0], count, plan.nperseg), axis=-1)
            return np.swapaxes(spectra, 1, 2)
        _, _, Z = signal.stft(
            signals, window="hann", nperseg=plan.nperseg, noverlap=plan.noverlap,
            detrend="constant", boundary=None, padded=False,
        )  # fmt: skip
        return Z

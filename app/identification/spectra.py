"""Frequency responses estimated from measured time histories: conditioned spectral estimates
with composite windows.

Every record (manoeuvre) is cut into segments: Hann-windowed and overlapping (Welch's method),
or, for records that are whole periods of a periodic input flown to its steady state, one
period each with no window, whose DFT at the harmonics is exact (no leakage: a periodic signal
is a sum of those harmonics); long Hann segments are cut from the records filtered and halved
in rate, which leaves their spectra within single precision (:data:`HALF_RATE_SAMPLES`). The
auto and cross spectra of all segments of all records are summed at each spectral line (each
record counts by its number of segments), the lines are merged onto a log-spaced grid
(:mod:`app.identification.binning`), and the estimate at each point is the conditioned
(multiple-input) response

    H = G_xx^-1 G_xy

over the cross-spectral matrix ``G_xx`` of the inputs that move (Bendat and Piersol, *Random
Data*, 4th ed., ch. 7 and sec. 9.3): with one input, the H1 estimate ``G_xy / G_xx``. Records
that excite the aileron and records that excite the rudder are pooled into one matrix, so each
pair is estimated from the records that excite its input, conditioned on the other input
wherever it moves too. Welch segments of several lengths are combined per point
(:mod:`app.identification.composite`), and each point carries its partial coherence and a
standard deviation covering its random error and smoothing bias.
"""

from collections.abc import Collection, Iterable, Iterator, Sequence
from dataclasses import dataclass, replace
from functools import cached_property, lru_cache
from typing import Any, Literal

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import fft, signal

from app.identification.binning import (
    SEPARABILITY_AVERAGES,
    LineSpectra,
    line_separability,
    segment_averages,
    smooth,
)
from app.identification.compare import (
    COHERENCE_THRESHOLD,
    MIN_USABLE_POINTS,
    usable,
    usable_shortfall,
)
from app.identification.composite import combine
from app.identification.errors import MeasurementError
from app.identification.excitation import excited_band
from app.identification.held import check_held_names, unrecorded_inputs
from app.identification.measurement import (
    DB_PER_NEPER,
    ChannelMeasurement,
    Estimation,
    FrequencyMeasurement,
    TimeRecord,
)
from app.identification.periodicity import MIN_PERIODS, MOVING_FRACTION, detect_period
from app.physics.channels import DEFAULT_INPUT, INPUTS, OUTPUTS, STATES, pair_name

Conditioning = Literal["multi_input", "single_input"]

MIN_SAMPLES = 16
"""Fewest samples a record may have."""

UNIFORM_TOLERANCE = 0.01
"""Largest departure of one sampling step from the record's mean step, as a fraction of it."""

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

DEFAULT_POINTS = 100
"""Default number of log-spaced frequency bins."""

EXCITED_POWER = 1e-4
"""Lines where an input's power is below this fraction of its strongest line's are left out:
the input does not excite them (a multisine's other harmonics, beyond a sweep's ends)."""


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
        whole record, end-matched (:func:`end_matched`) and zero-padded to the longest, one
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


def estimate_frequency_response(
    records: Sequence[TimeRecord],
    *,
    band_rad_s: tuple[float, float] | None = None,
    points: int | None = None,
    nperseg: int | None = None,
    windows_s: Sequence[float] | None = None,
    overlap: float = OVERLAP,
    period_s: float | None = None,
    conditioning: Conditioning = "multi_input",
    held: Collection[str] = (),
) -> FrequencyMeasurement:
    """Conditioned estimates of every ``output / input`` pair and their partial coherences,
    from uniformly sampled records.

    Every input that moves in some record (:func:`moving_inputs`) is an input of the estimate;
    the channels are named as pairs, a bare output for the aileron's (``"beta"``),
    ``"<output>/delta_r"`` for the rudder's. A pair that keeps fewer than 3 points of coherence
    >= 0.6 (its output does not respond to its input in the band, or too weakly for the noise:
    ``ay`` to an aileron without side force) is left out of the channels and listed in
    ``estimation.dropped_pairs``; the others are estimated as if it were there (conditioning on
    every moving input).

    Parameters
    ----------
    records : manoeuvres, all at one sample rate and with the same outputs (rad, rad/s,
        ft/s^2); an input column a record lacks is taken as held at trim (zero), and
        listed in ``estimation.unrecorded``
    band_rad_s : ``(low, high)`` of the reported grid, rad/s; None: from two cycles of the
        longest window (with ``period_s``, the first harmonic) to ``2 pi * 0.2 * sample_rate``,
        narrowed to the band every moving input excites
        (:func:`~app.identification.excitation.excited_band`: power per log frequency within
        30 dB of its peak), stated in ``estimation.band`` and ``estimation.excited_band``
    points : number of log-spaced bins in the band (default 100); bins that hold no excited
        spectral line are left out, so the grid may be shorter
    nperseg : samples per Hann segment, for a single-window estimate; None: composite windows
    windows_s : lengths of the composite windows, s; None: :data:`WINDOW_COUNT` log-spaced
        from the longest whose segments are worth 8 independent ones (at least two cycles of
        the band's low edge)
        to :data:`SHORTEST_WINDOW_CYCLES` cycles of the band's top
    overlap : fraction of a Hann segment shared with the next, in [0, 1) (default 0.8)
    period_s : period of a periodic input, s, a whole number of samples, when every record is
        whole periods of the steady-state response to it: each record's last
        ``floor(T_record / period_s)`` periods are the segments (no window, no overlap), and
        the lines are the harmonics of ``1 / period_s``; None: the period the inputs repeat
        with, when they do (:func:`~app.identification.periodicity.detect_period`, with neither
        ``nperseg`` nor ``windows_s``), else Hann segments
    conditioning : ``"multi_input"``: each pair conditioned on the other input
        (``H = G_xx^-1 G_xy``); ``"single_input"``: the single-input ratio ``G_iy / G_ii`` of
        each input, biased when both move at once (for comparison)
    held : inputs the request states were held at trim where a record lacks their column
        (:mod:`app.identification.held`); each must be lacking in some record

    Returns
    -------
    FrequencyMeasurement
        on the points' frequencies (the input-power-weighted centroid of their lines), rad/s;
        per pair the response, the partial coherence, and ``std_magnitude_db`` /
        ``std_phase_deg``: the random error of each point (floored at 1 %) and its remaining
        smoothing bias, in quadrature; ``averages`` is the smallest number of equivalent
        averages; ``dropped_points`` counts, per channel, the points of coherence < 0.6 (kept
        for plotting, left out of every comparison and fit); ``estimation`` tells how the
        estimate was made (inputs, records per input, windows, multiple and input coherences,
        the frequencies left out because the inputs could not be separated, the pairs left out
        because they keep fewer than 3 points of coherence >= 0.6, each with why)

    Raises
    ------
    MeasurementError
        naming the field (``records.<i>.<signal>``, ``band_rad_s``, ``period_s``...): signals
        of different lengths, non-finite samples (a gap), non-uniform time (the first bad
        index), records at different sample rates or with different outputs, a record in which
        no input moves, a band outside what the records can resolve, records too short for the
        band or holding fewer than 4 Hann segments (2 periods) in all, a period that is not a
        whole number of samples, no pair with 3 points of coherence >= 0.6 (the message lists
        every pair and how many it keeps)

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
    (periodic excitations measured over whole periods). J. S. Bendat and A. G. Piersol,
    *Random Data*, 4th ed., Wiley, 2010, ch. 7 (multiple-input systems).

    Examples
    --------
    An aileron chirp of the Navion, 0.3-12 rad/s over 120 s at 50 Hz, with sensor noise:

    >>> from app.physics import NAVION, LateralModel
    >>> from app.identification import chirp, estimate_frequency_response, noisy_time_histories
    >>> aileron = chirp(0.02, (0.3, 12.0), duration=120.0, sample_rate=50.0)  # rad
    >>> noise = {"beta": 2e-4, "p": 1e-3, "r": 5e-4, "phi": 5e-4}  # rad, rad/s
    >>> records = noisy_time_histories(LateralModel(NAVION), aileron, 50.0, noise, seed=1)
    >>> measurement = estimate_frequency_response(records)
    >>> sorted(measurement.channels)
    ['beta', 'p', 'phi', 'r']
    >>> f"{measurement.omega[0]:.2f}-{measurement.omega[-1]:.2f} rad/s"  # the excited band
    '0.52-12.02 rad/s'
    """
    names = _check_records(records)
    unrecorded = unrecorded_inputs(records)
    check_held_names(held, unrecorded)
    if points is not None and points < MIN_USABLE_POINTS:
        raise MeasurementError(f"{points=} must be at least {MIN_USABLE_POINTS}", field="points")
    if conditioning not in ("multi_input", "single_input"):
        raise MeasurementError(
            f"conditioning must be 'multi_input' or 'single_input', got {conditioning!r}",
            field="conditioning",
        )
    sources = moving_inputs(records)
    inputs = tuple(sources)
    excited = excited_band(records, inputs)
    options = {"band_rad_s": band_rad_s, "nperseg": nperseg, "windows_s": windows_s,
               "overlap": overlap, "excited_rad_s": excited}  # fmt: skip
    plans = _detected_periodic_plan(records, options) if period_s is None else None
    plans = plans or plan_windows(records, period_s=period_s, **options)  # type: ignore[arg-type]
    band = plans[0].band
    signals = _Signals(_signals(records, names, inputs))
    estimates = [
        smooth(
            _line_spectra(signals, len(inputs), plan, conditioned=conditioning == "multi_input"),
            band,
            points or DEFAULT_POINTS,
        )
        for plan in plans
    ]
    lengths = [plan.nperseg / plan.sample_rate for plan in plans]
    pairs = [(name, input_name) for name in names for input_name in inputs]
    veto = None
    if conditioning == "multi_input" and len(inputs) == 2:
        veto = _separability_veto(signals, plans, records, points or DEFAULT_POINTS)
    composite = combine(
        estimates,
        lengths,
        time_correlation(plans, [r.t.size for r in records]),
        veto,
    )
    if composite.omega.size < MIN_USABLE_POINTS:
        first, second = inputs
        raise MeasurementError(
            f"the inputs {first} and {second} are too correlated to separate their responses "
            f"at all but {composite.omega.size} points (coherence between them > 0.9 over "
            f"{SEPARABILITY_AVERAGES:g} averages or more). These records give each input's "
            f"response with the other input moving as it was flown ({first}'s with {second} "
            f"following it, H_a + (G_ar / G_aa) H_r): request it with conditioning "
            "'single_input'. A rudder sweep flown with a feedback on the aileron (a "
            "wings-leveller) determines the closed loop's responses to the rudder, "
            "delta_a/delta_r among them: request conditioning 'closed_loop', compared with the "
            "model closed by the feedback identified from the records or stated (feedback), "
            "or fit the records with POST /v1/fit/time-domain. To separate them, send records "
            "in which each input moves alone with these, or fly the inputs independently",
            field="records",
        )
    dropped = _unusable_pairs(pairs, composite.coherence)
    if len(dropped) == len(pairs):
        name, input_name = pairs[0]
        reasons = "; ".join(f"{pair_name(pair)} ({why})" for pair, why in dropped.items())
        raise MeasurementError(
            f"no pair keeps the {MIN_USABLE_POINTS} points with coherence >= "
            f"{COHERENCE_THRESHOLD} it needs: {reasons}. Excite the inputs more strongly in this "
            "band, or record outputs that respond to them",
            field=f"records.{sources[input_name][0]}.{name}",
        )
    channels = {
        _channel(name, input_name): ChannelMeasurement(
            response=composite.response[i],
            coherence=composite.coherence[i],
            std_magnitude_db=DB_PER_NEPER * composite.std_log[i],
            std_phase_deg=np.degrees(composite.std_log[i]),
        )
        for i, (name, input_name) in enumerate(pairs)
        if _channel(name, input_name) not in dropped
    }
    estimation = Estimation(
        conditioning=conditioning,
        inputs=inputs,
        sources=sources,
        windows_s=tuple(plan.nperseg / plan.sample_rate for plan in plans),
        period_s=plans[0].nperseg / plans[0].sample_rate if plans[0].window == "boxcar" else None,
        multiple_coherence={name: composite.multiple_coherence[c] for c, name in enumerate(names)},
        input_coherence=composite.input_coherence,
        inseparable_omega=composite.inseparable_omega,
        band=band,
        excited_band=excited,
        period_detected=period_s is None and plans[0].window == "boxcar",
        dropped_pairs=dropped,
        unrecorded=unrecorded,
        held=tuple(name for name in INPUTS if name in held),
    )
    return FrequencyMeasurement(
        omega=composite.omega,
        channels=channels,
        averages=float(np.min(composite.averages)),
        dropped_points={
            n: int(np.count_nonzero(~usable(c.coherence))) for n, c in channels.items()
        },
        estimation=estimation,
    )


def _detected_periodic_plan(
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


def _unusable_pairs(pairs: Sequence[tuple[str, str]], coherence: np.ndarray) -> dict[str, str]:
    """The pairs (``(output, input)``, each with its row of ``coherence``) that keep fewer
    than 3 points of coherence >= 0.6, by channel name, each with why (a NaN coherence, that
    of a constant output, is not usable)."""
    dropped = {}
    for (output, input_name), row in zip(pairs, coherence, strict=True):
        if (shortfall := usable_shortfall(row)) is not None:
            dropped[_channel(output, input_name)] = (
                f"{shortfall}: {output} not excited by {input_name} in this band"
            )
    return dropped


def _channel(output: str, input_name: str) -> str:
    """A pair's channel name: the bare output for the aileron's, ``output/input`` otherwise."""
    return output if input_name == DEFAULT_INPUT else f"{output}/{input_name}"


def _omega(lines: np.ndarray | int, plan: SegmentPlan) -> np.ndarray:
    """Frequencies of the spectral lines ``lines``, rad/s."""
    return np.asarray(2.0 * np.pi * plan.sample_rate * np.asarray(lines) / plan.nperseg)


def _lines_in_band(plan: SegmentPlan) -> slice:
    """The spectral lines inside the band that the window serves (from
    :attr:`SegmentPlan.lowest`), consecutive; raise if fewer than 3."""
    omega = _omega(np.arange(plan.nperseg // 2 + 1), plan)
    low = max(plan.band[0], plan.lowest)
    lines = np.flatnonzero((omega >= low * (1 - 1e-9)) & (omega <= plan.band[1]))
    if lines.size < MIN_USABLE_POINTS:
        raise MeasurementError(
            f"band_rad_s {list(plan.band)} holds {lines.size} spectral lines (spacing "
            f"{_omega(1, plan):.4g} rad/s); at least {MIN_USABLE_POINTS} are needed: widen it",
            field="band_rad_s",
        )
    return slice(int(lines[0]), int(lines[-1]) + 1)


# -- checks --------------------------------------------------------------------------------------
def _check_records(records: Sequence[TimeRecord]) -> tuple[str, ...]:
    """Validate every record; return the output names (the same in every record, in any
    column order), in the order of :data:`~app.physics.channels.OUTPUTS`."""
    if not records:
        raise MeasurementError("at least one record is needed", field="records")
    held = list(records[0].outputs)
    if not held:
        raise MeasurementError("the record has no output signal", field="records.0")
    for i, record in enumerate(records):
        if set(record.outputs) != set(held):
            common = [o for o in _ordered(held) if o in record.outputs]
            raise MeasurementError(
                f"records.{i} has outputs {_ordered(record.outputs)}, records.0 has "
                f"{_ordered(held)}: the records are pooled into one estimate of every pair, so "
                "every record must hold the same outputs. Estimate the outputs they share "
                f"({common}) from all of them, with the other columns left out, and the "
                "others from the records that hold them, as a separate estimate",
                field=f"records.{i}",
            )
        check_record(record, f"records.{i}")
    return tuple(_ordered(held))


def _ordered(names: Iterable[str]) -> list[str]:
    """``names`` in the order of :data:`~app.physics.channels.OUTPUTS`, any other (a surface
    taken as a response, as the closed-loop estimate takes ``delta_a``) after them in its own
    order."""
    names = list(names)
    return [o for o in OUTPUTS if o in names] + [n for n in names if n not in OUTPUTS]


def moving_inputs(records: Sequence[TimeRecord]) -> dict[str, tuple[int, ...]]:
    """The inputs that move, each with the indices of the records in which it moves.

    An input moves in a record when its standard deviation exceeds ``MOVING_FRACTION`` (1 %) of
    the larger input's: a held input then moves at most 1 % as much as the excited one. Every
    input that moves in some record is an input of the estimate (the records are pooled and
    each pair is conditioned on the other input); a held input's residual motion in a record
    enters it as measured. Raises ``MeasurementError`` when no input moves in a record.
    """
    moving: dict[str, list[int]] = {name: [] for name in INPUTS}
    for i, record in enumerate(records):
        spread = {name: float(np.std(values)) for name, values in record.inputs.items()}
        largest = max(spread.values())
        if not largest > 0:
            raise MeasurementError(
                f"records.{i}: no input moves (delta_a and delta_r are constant)",
                field=f"records.{i}.{next(iter(spread))}",
            )
        for name, s in spread.items():
            if s > MOVING_FRACTION * largest:
                moving[name].append(i)
    return {name: tuple(indices) for name, indices in moving.items() if indices}


def check_record(record: TimeRecord, where: str = "") -> None:
    """Raise ``MeasurementError`` unless ``record`` has at least ``MIN_SAMPLES`` samples, an
    input, signals as long as its time, no gap and uniform time; ``field`` is
    ``<where>.<signal>`` (``"records.0.t"``), or the signal's name when ``where`` is empty."""

    def at(name: str) -> str:
        return f"{where}.{name}" if where else name

    t = np.asarray(record.t, dtype=float)
    if t.ndim != 1 or t.size < MIN_SAMPLES:
        raise MeasurementError(
            f"a record needs at least {MIN_SAMPLES} samples, got {t.size}", field=at("t")
        )
    if not record.inputs:
        raise MeasurementError("a record needs an input: delta_a or delta_r", field=at("delta_a"))
    for name, values in (("t", t), *record.inputs.items(), *record.outputs.items()):
        values = np.asarray(values, dtype=float)
        if values.shape != t.shape:
            raise MeasurementError(
                f"{name} has {values.size} samples, t has {t.size}", field=at(name)
            )
        _check_finite(values, t, at(name))
    _check_uniform(t, at("t"))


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


# -- the segment plans --------------------------------------------------------------------------
def _count_segments(sizes: Sequence[int], nperseg: int, noverlap: int) -> tuple[int, ...]:
    return tuple(max((n - noverlap) // (nperseg - noverlap), 0) for n in sizes)


def _longest_nperseg(sizes: Sequence[int], overlap: float) -> int:
    """The longest segment (at most the longest record) whose segments in all are equivalent
    to ``TARGET_SEGMENTS`` independent ones."""

    def enough(n: int) -> bool:
        noverlap = int(overlap * n)
        window = window_samples("hann", n)
        segments = _count_segments(sizes, n, noverlap)
        return segment_averages(window, noverlap, segments) >= TARGET_SEGMENTS

    low, high = MIN_SAMPLES, max(sizes)
    while low < high:
        mid = (low + high + 1) // 2
        if enough(mid):
            low = mid
        else:
            high = mid - 1
    return low


def _fast(nperseg: int, *, least: int = MIN_SAMPLES) -> int:
    """A nearby FFT-friendly length, at most ``nperseg`` and at least ``least`` when one exists
    (a large prime length can make the FFT ten times slower)."""
    fast = fft.prev_fast_len(nperseg, real=True)
    return fast if fast >= least else nperseg


def _default_windows(
    sizes: Sequence[int], overlap: float, band: tuple[float | None, float] | None, rate: float
) -> list[int]:
    """Default window lengths, samples: see :func:`estimate_frequency_response`; ``band``'s
    low edge None: the longest window's own (two of its cycles)."""
    longest = _fast(min(_longest_nperseg(sizes, overlap), max(sizes) // 2))
    if band is not None and band[0] is not None:
        needed = int(np.ceil(CYCLES_PER_SEGMENT * 2.0 * np.pi * rate / band[0]))
        if needed > longest:
            fast = fft.next_fast_len(needed, real=True)
            longest = fast if fast <= max(sizes) else needed
    top = band[1] if band is not None else 2.0 * np.pi * TOP_OF_BAND * rate
    shortest = int(np.ceil(SHORTEST_WINDOW_CYCLES * 2.0 * np.pi * rate / top))
    shortest = min(max(shortest, MIN_SAMPLES), longest)
    lengths = np.geomspace(longest, shortest, WINDOW_COUNT) if shortest < longest else [longest]
    shorter = {_fast(int(round(n)), least=int(round(n * 0.9))) for n in lengths[1:]}
    return [longest, *sorted(shorter - {longest}, reverse=True)]


REST_FRACTION = 0.02
"""The ends of a record that :func:`settled_outputs` looks at, as a fraction of its samples."""

REST_LEVEL = 0.1
"""An output has settled at a record's ends when its RMS about a straight line over each end
(:data:`REST_FRACTION` of the samples) is at most this fraction of its RMS over the record
about its starting level: whatever still oscillates there (a Dutch roll still ringing, noise)
then carries a tenth of the response's share of the record's transform at most."""


def settled(records: Sequence[TimeRecord]) -> bool:
    """True when the aircraft's state has settled at both ends of every record (see
    :data:`REST_LEVEL`): its measured state outputs (``beta, p, r, phi``; every output when it
    has none of them) keep close to a straight line there, at rest as after a manoeuvre flown
    from trim back to trim, or drifting slowly, as in a spiral. Such records' whole transforms,
    end-matched (:func:`end_matched`), need no window. A lateral acceleration, ``C x + D u``,
    follows the state but for its feedthrough of an input still moving at the end, which its
    end-matching averages out: it is not asked to settle."""
    for record in records:
        edge = max(2, int(REST_FRACTION * record.t.size))
        states = [name for name in record.outputs if name in STATES] or list(record.outputs)
        if not all(_settled(record.outputs[name], edge) for name in states):
            return False
    return True


def _settled(values: np.ndarray, edge: int) -> bool:
    """``values`` keep within :data:`REST_LEVEL` of their spread of a straight line over their
    first and last ``edge`` samples."""
    spread = np.sqrt(np.mean((values - np.mean(values[:edge])) ** 2))
    ends = np.concatenate([_about_line(values[:edge]), _about_line(values[-edge:])])
    return bool(np.sqrt(np.mean(ends**2)) <= REST_LEVEL * spread)


def _about_line(values: np.ndarray) -> np.ndarray:
    """``values`` less their least-squares straight line over their own samples."""
    n = np.arange(values.size) - (values.size - 1) / 2.0
    return np.asarray(values - np.mean(values) - n * (n @ values) / (n @ n))


def end_matched(record: np.ndarray, edge: int) -> np.ndarray:
    """A record's signals (``(signals, N)``, inputs and outputs alike) for its whole transform:
    each less the ramp ``z_0 + (z_N - z_0) n / N`` between its levels at the start and one
    sample past the end, each from the least-squares straight line over its first or last
    ``edge`` samples.

    Why the ramp: for ``x' = A x + B u``, ``y = C x + D u`` started at trim, the finite
    transform over ``[0, T]`` at its lines (``e^{-j w T} = 1``) is
    ``Y = H U - C (j w I - A)^-1 x(T)``: the state left at the end adds a transient. A ramp
    from 0 to ``z(T)`` transforms to ``-z(T) / (j w)``. Two ends of a manoeuvre, and their sum:

    - the state drifting in a slow mode (``|lambda| << w``, a spiral), the input back at trim:
      the transient is ``-y(T) / (j w - lambda)``, the output's ramp less
      ``lambda / (j w - lambda)`` of it (under 1 % at 0.4 rad/s for ``lambda = -0.003`` 1/s);
    - an input held at ``u(T)`` and the state at its equilibrium, ``x(T) = -A^-1 B u(T)``: the
      transient is ``(H(jw) - H(0)) u(T) / (j w)``, and with ``y(T) = H(0) u(T)`` the two
      ramps leave ``Y = H U`` exactly.

    The ramps also remove each signal's trim level, which keeps a record zero-padded to a
    longer one free of a step."""
    out = np.array(record, dtype=np.float64)
    n = out.shape[1]
    start = _line_at(out[:, :edge], -(edge - 1) / 2.0)  # at sample 0
    end = _line_at(out[:, -edge:], (edge + 1) / 2.0)  # at sample n, one past the last
    out -= start[:, None] + (end - start)[:, None] * (np.arange(n) / n)
    return out.astype(record.dtype)


def _line_at(values: np.ndarray, offset: float) -> np.ndarray:
    """Per row of ``values``, its least-squares straight line at ``offset`` samples from the
    middle of its samples."""
    k = np.arange(values.shape[1]) - (values.shape[1] - 1) / 2.0
    return np.asarray(np.mean(values, axis=1) + offset * (values @ k) / (k @ k))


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
    :func:`estimate_frequency_response`); windows that hold fewer than 4 segments in all are
    left out. By default the first is each whole record, end-matched and with no window, when
    the aircraft's state has settled at both ends of every record (:func:`settled`).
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
    rate = _sample_rate(records)
    if windows_s is None:
        sizes = [r.t.size for r in records]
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
        segments = _count_segments(sizes, n, noverlap)
        plan = SegmentPlan(longest.sample_rate, n, noverlap, longest.band, segments)
        lines = _omega(np.arange(n // 2 + 1), plan)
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
    estimate (see :func:`estimate_frequency_response`; ``excited_rad_s`` as in
    :func:`plan_windows`); raise ``MeasurementError`` when the records cannot resolve the
    band."""
    if not 0.0 <= overlap < 1.0:
        raise MeasurementError(f"{overlap=} must be in [0, 1)", field="overlap")
    rate = _sample_rate(records)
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
    segments = _count_segments(sizes, nperseg, noverlap)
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


# -- spectra -------------------------------------------------------------------------------------
def _signals(
    records: Sequence[TimeRecord], names: Sequence[str], inputs: Sequence[str]
) -> list[np.ndarray]:
    """Each record's inputs then outputs, ``(q + C, N)``, less their means, in single precision
    (the transforms' precision: see :func:`_segment_spectra`); an input a record lacks is held
    at zero."""
    out = []
    for record in records:
        stacked = np.zeros((len(inputs) + len(names), record.t.size), dtype=np.float32)
        channels = [record.inputs.get(name) for name in inputs] + [record.outputs[n] for n in names]
        for row, values in zip(stacked, channels, strict=True):
            if values is not None:
                np.subtract(values, np.mean(values), out=row, casting="same_kind")
        out.append(stacked)
    return out


@dataclass
class _Signals:
    """The records' signals (:func:`_signals`), and the same at half the sample rate
    (:func:`_halve`), made once, when a window first needs them."""

    full: list[np.ndarray]

    @cached_property
    def halved(self) -> list[np.ndarray]:
        return [_halve(record) for record in self.full]


def _separability_veto(
    signals: "_Signals", plans: Sequence[SegmentPlan], records: Sequence[TimeRecord], points: int
) -> tuple[np.ndarray, np.ndarray] | None:
    """The input coherence of the longest Hann window the records allow (half the longest,
    CIFER's limit), conditioned line by line (:func:`~app.identification.binning.
    line_separability`), which vetoes the bins where the inputs move together; None when no
    Hann window of the estimate is shorter, or it holds fewer than 4 segments.

    The inputs of a feedback record are separated by nothing but leakage in short segments:
    the aileron of a wings-leveller is the loop's response to the rudder, but a segment also
    holds the loop's ringing from before it began, which its rudder spectrum does not explain.
    That share falls as the segment lengthens (a rudder chirp flown with a leveller, at 2.5
    rad/s: 1 - g^2 = 0.5, 0.2 and 0.05 for 6, 13.5 and 33 s segments), while inputs moved
    independently stay apart at any length. Conditioned on it, the outputs' ringing is taken
    for the aileron's response: Cn_r was fitted at -0.015 for -0.139, 6 sigma off."""
    hann = [plan for plan in plans if plan.window == "hann"]
    sizes = [r.t.size for r in records]
    n = _fast(max(sizes) // 2)
    if not hann or n <= hann[0].nperseg:
        return None
    noverlap = int(OVERLAP * n)
    plan = replace(hann[0], nperseg=n, noverlap=noverlap,
                   segments=_count_segments(sizes, n, noverlap))  # fmt: skip
    if sum(plan.segments) < MIN_SEGMENTS:
        return None
    return line_separability(_line_spectra(signals, 2, plan, conditioned=True), plan.band,
                             points)  # fmt: skip


def _line_spectra(
    signals: _Signals, q: int, plan: SegmentPlan, *, conditioned: bool
) -> LineSpectra:
    """The spectral matrices of the excited lines in the band, summed over every segment of
    every record (the first ``q`` signals the inputs), transformed at half the sample rate
    where the plan allows it (:func:`_half_rate_plan`); lines where an input's power is below
    ``EXCITED_POWER`` of its strongest are left out (a multisine's unexcited harmonics, beyond
    a sweep's ends: no estimate exists there)."""
    lines = _lines_in_band(plan)
    halved = _half_rate_plan(plan)
    transformed, source = (plan, signals.full) if halved is None else (halved, signals.halved)
    if plan.window == "record":
        source = [end_matched(r, max(2, int(REST_FRACTION * r.shape[1]))) for r in source]
    auto = np.zeros((source[0].shape[0], lines.stop - lines.start))  # every signal's
    cross = np.zeros((q, *auto.shape), dtype=complex)
    for record, count in zip(source, plan.segments, strict=True):
        if count == 0:
            continue
        for Z in _segment_spectra(record, transformed, count, lines):  # scale cancels in ratios
            _add_products(Z, q, cross, auto)
    gxx, gxy, gyy = _hermitian(cross[:, :q], auto[:q]), cross[:, q:], auto[q:]
    power = auto[:q]  # (q, L): each input's
    excited = np.all(power > EXCITED_POWER * power.max(axis=-1, keepdims=True), axis=0)
    window = window_samples(plan.taper, plan.nperseg)
    return LineSpectra(
        omega=_omega(np.arange(lines.start, lines.stop)[excited], plan),
        gxx=gxx[..., excited],
        gxy=gxy[..., excited],
        gyy=gyy[:, excited],
        resolution=float(_omega(1, plan)),
        window=window,
        segments=sum(plan.segments),
        segment_averages=segment_averages(window, plan.noverlap, plan.segments),
        conditioned=conditioned,
        noise_from_bins=plan.window == "record",
    )


def _add_products(spectra: np.ndarray, q: int, cross: np.ndarray, auto: np.ndarray) -> None:
    """Add a chunk's products to the sums over its segments: ``auto[j] += |Z_j|^2`` of every
    signal, and ``cross[i, j] += X_i^* Z_j`` of each input ``i`` with every signal after it
    (``j > i``; :func:`_hermitian` completes ``G_xx``). ``spectra``: ``(signals, segments,
    lines)``, taken to double before any product (products rounded in single precision would
    each err by 6e-8, which the noise power ``G_yy - |G_xy|^2 / G_xx`` of a coherent line
    multiplies by ``1 / (1 - g^2)``)."""
    spectra = spectra.astype(complex)
    real, imag = spectra.real, spectra.imag
    auto += np.einsum("skl,skl->sl", real, real) + np.einsum("skl,skl->sl", imag, imag)
    for i in range(q):
        cross[i, i + 1 :] += np.add.reduce(spectra[i].conj() * spectra[i + 1 :], axis=1)


def _hermitian(upper: np.ndarray, diagonal: np.ndarray) -> np.ndarray:
    """``G_xx`` ``(q, q, L)`` from its terms above the diagonal (``upper[i, j]``, ``j > i``)
    and its real diagonal."""
    gxx = upper.copy()
    for i in range(upper.shape[0]):
        gxx[i, i] = diagonal[i]
        gxx[i + 1 :, i] = gxx[i, i + 1 :].conj()
    return gxx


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


CHUNK_SAMPLES = 500_000
"""Most samples (segments times their length times signals) transformed at once: bounds the
memory of the segment spectra (some 10 MB in all) whatever the record's length; chunks of
4,000,000 samples, beyond the processor's cache, took a quarter longer."""


def _segment_spectra(
    signals: np.ndarray, plan: SegmentPlan, count: int, lines: slice
) -> Iterator[np.ndarray]:
    """Spectra at ``lines`` of the ``count`` segments of one record, in chunks of segments,
    each ``(signals, segments, lines)``: Hann-windowed overlapping segments from the record's
    start (Welch), or its last ``count`` whole periods with no window (exact at the
    harmonics). No segment's mean is removed: a constant reaches only lines 0 and 1 of a
    periodic Hann window (line 0 without one), and a window's lines start at two cycles. The
    segments are transformed in single precision (half the time; an error of a few 1e-7 of the
    record's strongest line, below the 1 % floor of every stated error down to lines 80 dB
    weaker) on one thread (the service's worker processes share the machine's cores)."""
    if plan.window == "record":  # zero-padded to the longest record
        segments = np.zeros((signals.shape[0], 1, plan.nperseg), dtype=signals.dtype)
        segments[:, 0, : signals.shape[1]] = signals
        window = None
    elif plan.window == "boxcar":
        segments = signals[:, signals.shape[1] - count * plan.nperseg :]
        segments = segments.reshape(signals.shape[0], count, plan.nperseg)
        window = None
    else:
        step = plan.nperseg - plan.noverlap
        view = sliding_window_view(signals, plan.nperseg, axis=-1)
        segments = view[:, : (count - 1) * step + 1 : step]
        window = window_samples("hann", plan.nperseg)
    chunk = max(1, CHUNK_SAMPLES // (signals.shape[0] * plan.nperseg))
    scale = np.asarray(1.0 if window is None else window, dtype=np.float32)
    for first in range(0, count, chunk):
        part = segments[:, first : first + chunk] * scale
        yield fft.rfft(part, axis=-1, workers=1)[..., lines]


# -- half the sample rate ------------------------------------------------------------------------
HALF_RATE_SAMPLES = 2048
"""Hann windows of at least this many samples are transformed at half the sample rate
(:func:`_half_rate_plan`). A halved segment's DFT at a line is the full one's plus the windowed
spectrum folded about the new Nyquist frequency (a quarter of the sample rate): what the
filter (:func:`half_band`) passes from 0.3 of the sample rate, 9e-8 at most, and the Hann
window's leakage into the fold of what it passes with a gain above one half, from a quarter of
the sample rate down, at least ``d = 0.05 N`` lines from the band's top: ``1 / (pi d^3)``, at
most 3e-7 at 2,048 samples, below the transforms' own single precision (a few 1e-7)."""

HALF_BAND_PASS = 0.2
"""The half-band filter passes up to this fraction of the sample rate (the default band's top,
:data:`TOP_OF_BAND`) and stops from ``0.5 - HALF_BAND_PASS`` up: there the halved rate's
mirror of the band begins."""

HALF_BAND_TAPS = 26
"""Coefficients of the half-band filter on each side at odd offsets (103 taps in all, every
other one zero): with :data:`HALF_BAND_BETA`, a gain of 1 within 9e-8 up to
:data:`HALF_BAND_PASS` and below 9e-8 from 0.3 of the sample rate (tested)."""

HALF_BAND_BETA = 14.5
"""Kaiser window parameter of the half-band filter (about 140 dB of side-lobe rejection)."""


def _half_rate_plan(plan: SegmentPlan) -> SegmentPlan | None:
    """``plan`` at half the sample rate (half the samples per segment and per step: the same
    segments and lines), when its segments can be cut from the halved records
    (:func:`_halve`) within single precision: Hann segments of at least
    :data:`HALF_RATE_SAMPLES`, an even number of samples in even steps, on a band that ends
    inside the filter's passband; None otherwise (the windows then see every sample)."""
    step = plan.nperseg - plan.noverlap
    top = 2.0 * np.pi * HALF_BAND_PASS * plan.sample_rate
    if (plan.window != "hann" or plan.nperseg < HALF_RATE_SAMPLES or plan.nperseg % 2
            or step % 2 or plan.band[1] > top):  # fmt: skip
        return None
    return replace(plan, sample_rate=plan.sample_rate / 2, nperseg=plan.nperseg // 2,
                   noverlap=plan.noverlap // 2)  # fmt: skip


@lru_cache(maxsize=1)
def half_band() -> np.ndarray:
    """The half-band low-pass filter's coefficients at the odd offsets ``1, 3, ..., 51`` (its
    centre is 1/2, its other even offsets 0): the ideal half-band ``sin(pi n / 2) / (pi n)``
    under a Kaiser window of 103 taps (see :data:`HALF_BAND_TAPS`), read-only."""
    offsets = 2 * np.arange(1, HALF_BAND_TAPS + 1) - 1
    reach = int(offsets[-1])
    window = signal.windows.kaiser(2 * reach + 1, HALF_BAND_BETA)[reach + offsets]
    coefficients: np.ndarray = 0.5 * np.sinc(offsets / 2.0) * window
    coefficients.setflags(write=False)
    return coefficients


def _halve(signals: np.ndarray) -> np.ndarray:
    """``signals`` ``(rows, N)`` low-pass filtered by :func:`half_band` and kept at their even
    samples, ``(rows, ceil(N / 2))``: ``y[m] = x[2m] / 2 + sum_i h_i (x[2m - i] + x[2m + i])``
    over the odd offsets ``i``, a convolution of the odd samples (samples beyond the record
    taken as zero, which a Hann segment's ends weigh by less than 1e-6). In single precision,
    as the transforms are: the halved records are rounded once more than the records, which
    adds up to as much round-off again (2e-5 relative at most in the benchmark's estimates
    against double precision, 1.5e-5 at the full rate)."""
    coefficients = half_band()
    kernel = np.concatenate([coefficients[::-1], coefficients]).astype(signals.dtype)
    even, odd = signals[:, 0::2], signals[:, 1::2]
    filtered = signal.oaconvolve(odd, kernel[None], mode="full", axes=-1)
    start = coefficients.size - 1
    return np.asarray(0.5 * even + filtered[:, start : start + even.shape[1]])

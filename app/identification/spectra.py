"""Frequency responses estimated from measured time histories: conditioned spectral estimates
with composite windows.

Every record (manoeuvre) is cut into segments: Hann-windowed and overlapping (Welch's method),
or, for records that are whole periods of a periodic input flown to its steady state, one
period each with no window, whose DFT at the harmonics is exact (no leakage: a periodic signal
is a sum of those harmonics); long Hann segments are cut from the records filtered and halved
in rate, which leaves their spectra within single precision
(:data:`~app.identification.half_rate.HALF_RATE_SAMPLES`). The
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

The steps have modules of their own: the records' checks and which inputs move
(:mod:`~app.identification.records`), the whole record made exact for one transform
(:mod:`~app.identification.end_matching`), the windows and their segments
(:mod:`~app.identification.segment_plans`), long segments at half the sample rate
(:mod:`~app.identification.half_rate`); this module transforms and sums the segments and makes
the estimate.
"""

from collections.abc import Collection, Iterator, Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import fft

from app.identification.binning import (
    SEPARABILITY_AVERAGES,
    LineSpectra,
    line_separability,
    segment_averages,
    smooth,
)
from app.identification.composite import combine
from app.identification.end_matching import REST_FRACTION, end_matched
from app.identification.errors import MeasurementError
from app.identification.excitation import excited_band
from app.identification.half_rate import half_rate_plan, halve
from app.identification.held import check_held_names, unrecorded_inputs
from app.identification.measurement import (
    COHERENCE_THRESHOLD,
    DB_PER_NEPER,
    MIN_USABLE_POINTS,
    ChannelMeasurement,
    Estimation,
    FrequencyMeasurement,
    TimeRecord,
    usable,
    usable_shortfall,
)
from app.identification.records import check_records, moving_inputs
from app.identification.segment_plans import (
    MIN_SEGMENTS,
    OVERLAP,
    SegmentPlan,
    count_segments,
    detected_periodic_plan,
    fast_length,
    line_omega,
    lines_in_band,
    plan_windows,
    time_correlation,
    window_samples,
)
from app.physics.channels import DEFAULT_INPUT, INPUTS, pair_name

Conditioning = Literal["multi_input", "single_input"]


DEFAULT_POINTS = 100
"""Default number of log-spaced frequency bins."""


EXCITED_POWER = 1e-4
"""Lines where an input's power is below this fraction of its strongest line's are left out:
the input does not excite them (a multisine's other harmonics, beyond a sweep's ends)."""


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

    Every input that moves in some record (:func:`~app.identification.records.moving_inputs`) is an
    input of the estimate;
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
    windows_s : lengths of the composite windows, s; None:
    :data:`~app.identification.segment_plans.WINDOW_COUNT` log-spaced
        from the longest whose segments are worth 8 independent ones (at least two cycles of
        the band's low edge)
        to :data:`~app.identification.segment_plans.SHORTEST_WINDOW_CYCLES` cycles of the band's top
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
    names = check_records(records)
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
    plans = detected_periodic_plan(records, options) if period_s is None else None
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
    still = {name for name in names if all(np.ptp(r.outputs[name]) == 0 for r in records)}
    dropped = _unusable_pairs(pairs, composite.coherence, still)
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


def _unusable_pairs(
    pairs: Sequence[tuple[str, str]], coherence: np.ndarray, still: Collection[str]
) -> dict[str, str]:
    """The pairs (``(output, input)``, each with its row of ``coherence``) that keep fewer
    than 3 points of coherence >= 0.6, by channel name, each with why (a NaN coherence, that
    of a constant output, is not usable); ``still``: the outputs constant in every record."""
    dropped = {}
    for (output, input_name), row in zip(pairs, coherence, strict=True):
        if (shortfall := usable_shortfall(row)) is not None:
            why = (
                f"{output} does not move (it is constant in every record)"
                if output in still
                else f"{output} not excited by {input_name} in this band"
            )
            dropped[_channel(output, input_name)] = f"{shortfall}: {why}"
    return dropped


def _channel(output: str, input_name: str) -> str:
    """A pair's channel name: the bare output for the aileron's, ``output/input`` otherwise."""
    return output if input_name == DEFAULT_INPUT else f"{output}/{input_name}"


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
    (:func:`~app.identification.half_rate.halve`), made once, when a window first needs them."""

    full: list[np.ndarray]

    @cached_property
    def halved(self) -> list[np.ndarray]:
        return [halve(record) for record in self.full]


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
    n = fast_length(max(sizes) // 2)
    if not hann or n <= hann[0].nperseg:
        return None
    noverlap = int(OVERLAP * n)
    plan = replace(hann[0], nperseg=n, noverlap=noverlap,
                   segments=count_segments(sizes, n, noverlap))  # fmt: skip
    if sum(plan.segments) < MIN_SEGMENTS:
        return None
    return line_separability(_line_spectra(signals, 2, plan, conditioned=True), plan.band,
                             points)  # fmt: skip


def _line_spectra(
    signals: _Signals, q: int, plan: SegmentPlan, *, conditioned: bool
) -> LineSpectra:
    """The spectral matrices of the excited lines in the band, summed over every segment of
    every record (the first ``q`` signals the inputs), transformed at half the sample rate
    where the plan allows it (:func:`~app.identification.half_rate.half_rate_plan`); lines where an
    input's power is below
    ``EXCITED_POWER`` of its strongest are left out (a multisine's unexcited harmonics, beyond
    a sweep's ends: no estimate exists there)."""
    lines = lines_in_band(plan)
    halved = half_rate_plan(plan)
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
        omega=line_omega(np.arange(lines.start, lines.stop)[excited], plan),
        gxx=gxx[..., excited],
        gxy=gxy[..., excited],
        gyy=gyy[:, excited],
        resolution=float(line_omega(1, plan)),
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

"""The period of a periodic input, found in the records themselves.

A periodic input (a multisine, a sweep flown repeatedly) is estimated exactly over whole
periods (:func:`app.identification.spectra.estimate_frequency_response` with ``period_s``);
Welch's Hann segments leak between its harmonics and bias the estimate. :func:`detect_period`
finds that period, to the sample, in the inputs of the records.

Method. For a lag of ``P`` samples, the relative repetition residual of an input ``u`` (its
mean removed) over the overlap is

    e(P) = ||u[n + P] - u[n]||^2 / (||u[n + P]||^2 + ||u[n]||^2),   0 <= n < N - P,

0 for a signal that repeats every ``P`` samples, about 1 for samples ``P`` apart that are
uncorrelated. ``e(P) = 1 - 2 r(P) / (E_tail(P) + E_head(P))`` with ``r`` the autocorrelation
(one FFT of the zero-padded input) and the overlaps' energies from a cumulative sum, so every
lag up to half the record costs ``O(N log N)`` in all. The numerators and denominators are
summed over the records (each input by itself), and an input's residual is the largest over
the inputs that move (taken one at a time: once one of them repeats at no lag, no period is
left to find, and the others are not transformed). Lags inside the autocorrelation's main
lobe (before ``r`` first reaches 0) are passed over: samples close together are alike in any
smooth signal. The period is the
lag of least residual in the first run of lags whose residual is below
:data:`MAX_RESIDUAL` (the fundamental: ``2P`` repeats as well as ``P``, but comes later),
moved to the nearest least residual computed directly in double precision, and accepted when
every record's every moving input repeats at it to within that threshold.

Records of one period each are not detected. Their inputs can be compared (the same input to
within noise), but whether each record is a period of the steady state, whose exact DFT the
estimate relies on, is a question about the outputs: the DFT of one period of a response is
``H U_k`` plus a transient term ``T(omega_k) (x(0) - x(N))`` (Pintelon and Schoukens, 2012,
sec. 2.4), and a one-shot manoeuvre flown from trim has the same input in every record and
``x(N) != x(0)``. The end of a steady-state period joins its start, but a join within the
output noise does not bound that term: a jump ``J`` at the join puts ``J N / (2 pi k)`` at
harmonic ``k``, against noise ``sigma sqrt(N)``, so a jump as small as the noise still biases
the low harmonics by ``sqrt(N) / (2 pi k)`` noise standard deviations (about 9 at ``k = 1`` for
3000 samples). No test of the outputs at the join is sensitive enough, so for such records
(those of :func:`app.identification.synthesize.noisy_time_histories`) the period must be
stated.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import fft

from app.identification.measurement import TimeRecord
from app.identification.signals import MIN_SAMPLES

MIN_PERIODS = 2
"""Fewest whole periods of its input a record must hold: repetition is seen only over an
overlap of at least one period, and the exact estimate needs two periods to measure the noise
(:data:`MIN_PERIODS`). Lags up to ``N // MIN_PERIODS`` of the shortest record are searched,
so every record holds a whole multiple (at least two) of the period found."""

MOVING_FRACTION = 0.01
"""An input is tested when its standard deviation exceeds 1 % of the larger input's, as the
estimate decides which inputs move (:data:`MOVING_FRACTION`); a held input is sensor noise
about trim, which never repeats."""

INPUT_NOISE_RMS = 0.2
"""Largest input noise, as a fraction of the input's RMS, with which an input still counts as
repeating. Measured surface deflections carry a few % of noise (sensor resolution,
quantisation); 20 % leaves a factor of 16 in power above 5 %."""

MAX_RESIDUAL = INPUT_NOISE_RMS**2 / (1.0 + INPUT_NOISE_RMS**2)
"""Largest relative residual of a period, 0.038: a periodic signal of power ``S`` measured with
independent noise of variance ``sigma^2`` has ``e = 2 sigma^2 / (2 (S + sigma^2))
= rho^2 / (1 + rho^2)``, ``rho = sigma / sqrt(S)``, here at ``rho = INPUT_NOISE_RMS``. A
non-periodic input needs a correlation of 0.96 between samples one lag apart, beyond its
correlation's main lobe, to pass; and an input whose period is not a whole number of samples
(or drifts) passes only when its mismatch is no larger than that noise."""


@dataclass(frozen=True)
class PeriodDetection:
    """A period found in the inputs of the records.

    Attributes
    ----------
    period_s : the period, s (``samples / sample_rate``): the ``period_s`` of the estimate
    samples : the period in samples, a whole number
    residual : relative repetition residual at the period, pooled over the records, largest
        over the inputs (0: exact repetition; ``rho^2 / (1 + rho^2)`` for input noise of
        ``rho`` times the input's RMS)
    periods : whole periods in all records (``sum floor(N_i / samples)``)
    inputs : the inputs tested (``delta_a``, ``delta_r``): those that move in some record
    """

    period_s: float
    samples: int
    residual: float
    periods: int
    inputs: tuple[str, ...]


def detect_period(records: Sequence[TimeRecord]) -> PeriodDetection | None:
    """The period shared by the inputs of every record, or None when they do not repeat.

    Parameters
    ----------
    records : uniformly sampled manoeuvres, as :func:`estimate_frequency_response` takes them
        (at one sample rate, finite samples); each must hold at least ``MIN_PERIODS`` whole
        periods. The outputs are not looked at: a record may begin with a transient.

    Returns
    -------
    PeriodDetection
        the fundamental period, a whole number of samples, at which every input that moves
        repeats to within ``MAX_RESIDUAL`` in every record; None when no input moves, a record
        is shorter than ``MIN_PERIODS * MIN_SAMPLES`` samples, or no lag of at least
        ``MIN_SAMPLES`` (and at most half the shortest record) repeats

    Notes
    -----
    The method is in the module's docstring; it costs ``O(N log N)`` per input of ``N``
    samples. The sample rate is the records' mean, as the estimate takes it, so that
    ``period_s * sample_rate`` is ``samples``.
    """
    if not records:
        return None
    moving = [_moving_inputs(record) for record in records]
    names = tuple(sorted({name for inputs in moving for name in inputs}))
    longest_lag = min(record.t.size for record in records) // MIN_PERIODS
    if not names or longest_lag < MIN_SAMPLES:
        return None
    residual = np.zeros(longest_lag + 1)
    for name in names:
        residual = np.maximum(residual, _pooled_residual(moving, name, longest_lag))
        if not np.any(residual[MIN_SAMPLES:] <= MAX_RESIDUAL):
            return None  # this input repeats at no lag, so the inputs together cannot either
    candidate = _fundamental(residual)
    if candidate is None:
        return None
    samples, pooled = _refine(moving, names, candidate, longest_lag)
    checked = [_residual_at(u, samples) for inputs in moving for u in inputs.values()]
    if max(checked) > MAX_RESIDUAL:
        return None
    rate = float(np.mean([(r.t.size - 1) / (r.t[-1] - r.t[0]) for r in records]))
    return PeriodDetection(
        period_s=samples / rate,
        samples=samples,
        residual=pooled,
        periods=sum(record.t.size // samples for record in records),
        inputs=names,
    )


def _moving_inputs(record: TimeRecord) -> dict[str, np.ndarray]:
    """The record's inputs that move (``MOVING_FRACTION``), each less its mean."""
    inputs = {name: np.asarray(u, dtype=float) for name, u in record.inputs.items()}
    spread = {name: float(np.std(u)) for name, u in inputs.items()}
    largest = max(spread.values(), default=0.0)
    return {
        name: u - u.mean()
        for name, u in inputs.items()
        if largest > 0 and spread[name] > MOVING_FRACTION * largest
    }


def _pooled_residual(
    moving: Sequence[dict[str, np.ndarray]], name: str, longest_lag: int
) -> np.ndarray:
    """The relative repetition residual of input ``name`` at every lag ``0 .. longest_lag``,
    its energies summed over the records in which it moves."""
    numerator, denominator = np.zeros(longest_lag + 1), np.zeros(longest_lag + 1)
    for inputs in moving:
        if name in inputs:
            n, d = _lag_energies(inputs[name], longest_lag)
            numerator += n
            denominator += d
    return numerator / denominator


def _lag_energies(u: np.ndarray, longest_lag: int) -> tuple[np.ndarray, np.ndarray]:
    """``||u[n + P] - u[n]||^2`` and ``||u[n + P]||^2 + ||u[n]||^2`` over the overlap, for
    every lag ``P = 0 .. longest_lag`` samples: the autocorrelation by one FFT, zero-padded so
    that no lag wraps round, and the overlaps' energies by a cumulative sum. The FFT is in
    single precision (half the time; its error, ~1e-6 of the energy, is far below
    ``MAX_RESIDUAL``): :func:`_refine` recomputes the lags it chooses between in double. One
    thread (the service's worker processes share the machine's cores)."""
    size = u.size
    nfft = fft.next_fast_len(size + longest_lag, real=True)
    spectrum = fft.rfft(u.astype(np.float32), nfft, workers=1)
    power = spectrum.real**2 + spectrum.imag**2
    correlation = fft.irfft(power, nfft, workers=1)[: longest_lag + 1]
    energy = np.concatenate(([0.0], np.cumsum(u**2)))
    lags = np.arange(longest_lag + 1)
    overlap = energy[size - lags] + (energy[size] - energy[lags])  # head, then tail
    return overlap - 2.0 * correlation, overlap


def _fundamental(residual: np.ndarray) -> int | None:
    """The lag of least residual in the first run of lags below ``MAX_RESIDUAL``, past the
    main lobe (the first lag of residual >= 1, zero correlation) and at least ``MIN_SAMPLES``;
    None when no lag qualifies."""
    decorrelated = np.flatnonzero(residual >= 1.0)
    if decorrelated.size == 0:
        return None
    start = max(int(decorrelated[0]), MIN_SAMPLES)
    below = residual[start:] <= MAX_RESIDUAL
    if not below.any():
        return None
    first = int(np.argmax(below))
    run = below[first:]
    length = run.size if run.all() else int(np.argmin(run))
    return start + first + int(np.argmin(residual[start + first : start + first + length]))


def _refine(
    moving: Sequence[dict[str, np.ndarray]], names: Sequence[str], lag: int, longest_lag: int
) -> tuple[int, float]:
    """The lag of least pooled residual next to ``lag`` (descending one sample at a time from
    it, computed directly in double precision) and that residual."""
    best = _pooled_at(moving, names, lag)
    for step in (-1, 1):
        while MIN_SAMPLES <= lag + step <= longest_lag:
            trial = _pooled_at(moving, names, lag + step)
            if trial >= best:
                break
            lag, best = lag + step, trial
    return lag, best


def _pooled_at(moving: Sequence[dict[str, np.ndarray]], names: Sequence[str], lag: int) -> float:
    """The residual at ``lag`` samples pooled over the records, largest over the inputs."""
    pooled = []
    for name in names:
        parts = np.array([_energies_at(i[name], lag) for i in moving if name in i])
        pooled.append(parts[:, 0].sum() / parts[:, 1].sum())
    return float(max(pooled))


def _energies_at(u: np.ndarray, lag: int) -> tuple[float, float]:
    """``||u[n + lag] - u[n]||^2`` and ``||u[n + lag]||^2 + ||u[n]||^2`` over the overlap."""
    head, tail = u[: u.size - lag], u[lag:]
    return float(np.sum((tail - head) ** 2)), float(np.sum(head**2) + np.sum(tail**2))


def _residual_at(u: np.ndarray, lag: int) -> float:
    """The relative repetition residual of ``u`` at ``lag`` samples, computed directly."""
    difference, overlap = _energies_at(u, lag)
    return difference / overlap

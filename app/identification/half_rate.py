"""Long Hann segments transformed at half the sample rate: the records filtered by a half-band
filter and halved, which leaves the segments' spectra within single precision
(:data:`HALF_RATE_SAMPLES`) at half the work."""

from dataclasses import replace
from functools import lru_cache

import numpy as np
from scipy import signal

from app.identification.segment_plans import SegmentPlan

HALF_RATE_SAMPLES = 2048
"""Hann windows of at least this many samples are transformed at half the sample rate
(:func:`half_rate_plan`). A halved segment's DFT at a line is the full one's plus the windowed
spectrum folded about the new Nyquist frequency (a quarter of the sample rate): what the
filter (:func:`half_band`) passes from 0.3 of the sample rate, 9e-8 at most, and the Hann
window's leakage into the fold of what it passes with a gain above one half, from a quarter of
the sample rate down, at least ``d = 0.05 N`` lines from the band's top: ``1 / (pi d^3)``, at
most 3e-7 at 2,048 samples, below the transforms' own single precision (a few 1e-7)."""


HALF_BAND_PASS = 0.2
"""The half-band filter passes up to this fraction of the sample rate (the default band's top,
:data:`~app.identification.segment_plans.TOP_OF_BAND`) and stops from ``0.5 - HALF_BAND_PASS`` up:
there the halved rate's
mirror of the band begins."""


HALF_BAND_TAPS = 26
"""Coefficients of the half-band filter on each side at odd offsets (103 taps in all, every
other one zero): with :data:`HALF_BAND_BETA`, a gain of 1 within 9e-8 up to
:data:`HALF_BAND_PASS` and below 9e-8 from 0.3 of the sample rate (tested)."""


HALF_BAND_BETA = 14.5
"""Kaiser window parameter of the half-band filter (about 140 dB of side-lobe rejection)."""


def half_rate_plan(plan: SegmentPlan) -> SegmentPlan | None:
    """``plan`` at half the sample rate (half the samples per segment and per step: the same
    segments and lines), when its segments can be cut from the halved records
    (:func:`halve`) within single precision: Hann segments of at least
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


def halve(signals: np.ndarray) -> np.ndarray:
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

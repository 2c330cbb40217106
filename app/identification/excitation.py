"""The band the inputs of flight records excite, from their auto-spectra.

A point of the estimate's log-spaced grid averages the lines of its bin, whose number grows as
``omega``; each line's coherence with white output noise grows with the input's power
``G_xx(omega)`` there. A point's random error therefore varies as ``1 / sqrt(omega G_xx)``:
the input's power per unit of log frequency is what a point sees. The excited band of an
input is where that power is within :data:`EXCITED_FRACTION` of its peak; the excited band
of the records is the part every moving input excites (a pair's estimate needs every input's
lines, :data:`~app.identification.spectra.EXCITED_POWER`). The coherence is not part of the
rule: a point of low coherence inside the band is kept and flagged (``dropped_points``).
"""

from collections.abc import Sequence

import numpy as np
from scipy import fft

from app.identification.measurement import TimeRecord

EXCITED_FRACTION = 1e-3
"""An input excites a log-frequency bin when its power there is at least this fraction of its
strongest bin's (30 dB below): a point there has a random error ``sqrt(1000) = 32`` times the
best point's, nothing a fit gains from. A tapered logarithmic sweep (flat power per log
frequency) falls through it within one bin (12 %) of its end frequency; a white input (power
per log frequency ``~ omega``) only at a thousandth of its top, a pulse's ``~ 1 / omega``
roll-off a thousand times above its corner."""

BINS_PER_DECADE = 20
"""Log-frequency bins per decade of the auto-spectra (12 % wide): wide enough to smooth the
lines' scatter, narrow enough to place a sweep's end within a bin."""


def excited_band(records: Sequence[TimeRecord], inputs: Sequence[str]) -> tuple[float, float]:
    """The band every one of ``inputs`` excites in ``records``, ``(low, high)`` rad/s: from the
    lower edge of the lowest to the upper edge of the highest bin where each input's power per
    log frequency is at least :data:`EXCITED_FRACTION` of its peak, intersected over the inputs.

    Each input's power is its periodogram ``|X(omega)|^2`` (the whole record, mean removed, no
    window: the finest resolution, no leakage of a Hann window's main lobe), summed over the
    records and the lines of each bin, ``BINS_PER_DECADE`` per decade from one cycle of the
    longest record to Nyquist. Records share one sample rate (checked by the caller). When the
    inputs excite no common bin, the union of their bands is returned (the estimate then finds
    too few lines and says so)."""
    rate = (records[0].t.size - 1) / (records[0].t[-1] - records[0].t[0])
    longest = max(r.t.size for r in records)
    low, nyquist = 2.0 * np.pi * rate / longest, np.pi * rate
    count = max(2, int(np.ceil(BINS_PER_DECADE * np.log10(nyquist / low))))
    edges = np.geomspace(low, nyquist, count + 1)
    bands = [_band(_bin_power(records, name, rate, edges), edges) for name in inputs]
    lows, highs = zip(*bands, strict=True)
    if max(lows) < min(highs):
        return max(lows), min(highs)
    return min(lows), max(highs)


def _bin_power(
    records: Sequence[TimeRecord], name: str, rate: float, edges: np.ndarray
) -> np.ndarray:
    """Input ``name``'s periodogram summed over the records and over the lines of each bin
    (transformed in single precision on one thread, as the estimate's segments are: the
    threshold is 30 dB down, far above its round-off)."""
    power = np.zeros(edges.size - 1)
    for record in records:
        values = record.inputs.get(name)
        if values is None:
            continue
        centred = np.asarray(values - np.mean(values), dtype=np.float32)
        spectrum = np.abs(fft.rfft(centred, workers=1)) ** 2
        omega = 2.0 * np.pi * rate * np.arange(spectrum.size) / values.size
        index = np.searchsorted(edges, omega, side="right") - 1
        inside = (index >= 0) & (index < power.size)
        power += np.bincount(index[inside], weights=spectrum[inside], minlength=power.size)
    return power


def _band(power: np.ndarray, edges: np.ndarray) -> tuple[float, float]:
    """The edges of the lowest and highest bins of ``power`` within the fraction of its peak."""
    excited = np.flatnonzero(power >= EXCITED_FRACTION * power.max())
    return float(edges[excited[0]]), float(edges[excited[-1] + 1])

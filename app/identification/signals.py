"""Aileron input signals for flight-test-like time histories: one period of a periodic input.

Both signals are built for a periodic steady-state simulation (see
:mod:`app.identification.synthesize`): the record of ``N = round(duration * sample_rate)``
samples is one period of an input repeated forever, its mean is removed (the model has no
finite response at zero frequency: ``phi / delta_a ~ 1/s``), and it is scaled so that its
largest sample is ``amplitude`` in magnitude.
"""

from typing import Literal

import numpy as np
from scipy import signal as scipy_signal

from app.physics.errors import PhysicsError

MIN_SAMPLES = 16
"""Fewest samples a record may have."""

MIN_HARMONICS = 3
"""Fewest excited harmonics of a multisine (fewer cannot identify a frequency response)."""

CHIRP_TAPER = 0.1
"""Fraction of a chirp record inside its cosine tapers (half at each end), so that the
periodic extension of the sweep has no jump."""


class SignalError(PhysicsError):
    """An input-signal recipe that cannot be realised on the requested sample grid."""


def sample_count(duration: float, sample_rate: float) -> int:
    """Number of samples in one period: ``round(duration * sample_rate)``, at least 16.

    Parameters
    ----------
    duration : length of the record, s (> 0)
    sample_rate : samples per second, Hz (> 0)
    """
    for name, value in (("duration_s", duration), ("sample_rate_hz", sample_rate)):
        if not (np.isfinite(value) and value > 0):
            raise SignalError(f"{name} must be finite and positive, got {value}", field=name)
    samples = duration * sample_rate
    if not np.isfinite(samples):
        message = f"duration_s * sample_rate_hz = {samples}: too many samples to count"
        raise SignalError(message, field="sample_rate_hz")
    n = int(round(samples))
    if n < MIN_SAMPLES:
        raise SignalError(
            f"duration_s * sample_rate_hz gives {n} samples; at least {MIN_SAMPLES} are needed",
            field="duration_s",
        )
    return n


def check_band(band: tuple[float, float], n: int, sample_rate: float) -> None:
    """Raise unless ``0 < low < high < Nyquist`` and one period of ``low`` fits in the record."""
    low, high = band
    nyquist = np.pi * sample_rate  # rad/s
    lowest = 2.0 * np.pi * sample_rate / n  # rad/s: one cycle per record
    if not (np.isfinite(low) and np.isfinite(high) and 0.0 < low < high):
        raise SignalError(f"band_rad_s must satisfy 0 < low < high, got {band}", field="band_rad_s")
    if high >= nyquist:
        raise SignalError(
            f"band_rad_s upper edge {high} rad/s must be below the Nyquist frequency "
            f"{nyquist:.6g} rad/s of sample_rate_hz={sample_rate}",
            field="band_rad_s",
        )
    if low < lowest * (1.0 - 1e-9):
        raise SignalError(
            f"band_rad_s lower edge {low} rad/s is below {lowest:.6g} rad/s, one cycle per "
            "record; lengthen duration_s or raise the lower edge",
            field="band_rad_s",
        )


def _check_amplitude(amplitude: float) -> None:
    if not (np.isfinite(amplitude) and amplitude > 0):
        raise SignalError(
            f"amplitude_rad must be finite and positive, got {amplitude}", field="amplitude_rad"
        )


def _to_peak(u: np.ndarray, amplitude: float) -> np.ndarray:
    """Remove the mean, then scale so that ``max |u| = amplitude``."""
    u = u - u.mean()
    return np.asarray(u * (amplitude / np.max(np.abs(u))))


def multisine(
    amplitude: float, band: tuple[float, float], duration: float, sample_rate: float
) -> np.ndarray:
    """A Schroeder-phased multisine: equal-amplitude harmonics of ``1 / duration`` in a band.

    Parameters
    ----------
    amplitude : peak aileron deflection, rad
    band : ``(low, high)``, rad/s: harmonics ``omega_k = 2 pi k / period`` with
        ``low <= omega_k <= high`` are excited
    duration : record length (one period), s; the period is ``N / sample_rate``
    sample_rate : Hz

    Returns
    -------
    delta_a : rad, ``N`` samples at ``t = i / sample_rate``

    Notes
    -----
    ``u(t) = sum_k cos(omega_k t + phi_k)``, ``phi_k = -pi k (k - 1) / K`` for the ``K``
    harmonics (Schroeder 1970), which keeps the peak factor low, then scaled to ``amplitude``.
    Every harmonic is an exact DFT bin of the record, so the spectrum has no leakage; the sum
    is evaluated by an inverse FFT.

    References
    ----------
    M. R. Schroeder, "Synthesis of low-peak-factor signals and binary sequences with low
    autocorrelation", IEEE Trans. Information Theory 16 (1970) 85-89.
    """
    _check_amplitude(amplitude)
    n = sample_count(duration, sample_rate)
    check_band(band, n, sample_rate)
    period = n / sample_rate
    bins = np.arange(1, n // 2 + 1)
    omega = 2.0 * np.pi * bins / period
    harmonics = bins[(omega >= band[0] * (1 - 1e-12)) & (omega <= band[1] * (1 + 1e-12))]
    if harmonics.size < MIN_HARMONICS:
        raise SignalError(
            f"band_rad_s {band} holds {harmonics.size} harmonics of 1/duration_s "
            f"(spacing {2 * np.pi / period:.4g} rad/s); at least {MIN_HARMONICS} are needed: "
            "lengthen duration_s or widen the band",
            field="band_rad_s",
        )
    k = np.arange(1, harmonics.size + 1)
    phases = -np.pi * k * (k - 1) / harmonics.size
    spectrum = np.zeros(n // 2 + 1, dtype=complex)
    spectrum[harmonics] = np.exp(1j * phases)  # irfft: sum_k cos(2 pi k i / N + phi_k), times 2/N
    return _to_peak(np.fft.irfft(spectrum, n=n), amplitude)


def chirp(
    amplitude: float,
    band: tuple[float, float],
    duration: float,
    sample_rate: float,
    *,
    sweep: Literal["linear", "logarithmic"] = "logarithmic",
) -> np.ndarray:
    """A frequency sweep from ``band[0]`` to ``band[1]`` over the record, tapered at its ends.

    Parameters
    ----------
    amplitude : peak aileron deflection, rad
    band : ``(low, high)``: start and end instantaneous frequencies, rad/s
    duration : record length (one period), s
    sample_rate : Hz
    sweep : instantaneous frequency linear or exponential (``"logarithmic"``) in time

    Returns
    -------
    delta_a : rad, ``N`` samples at ``t = i / sample_rate``

    Notes
    -----
    ``sin`` of the sweep phase (``scipy.signal.chirp``), multiplied by a periodic Tukey window
    with ``CHIRP_TAPER`` of the record in its tapers so that the periodic extension starts and
    ends at rest, then mean-removed and scaled to ``amplitude``. The sweep is thus applied
    periodically: the response computed from it is the periodic steady state.
    """
    _check_amplitude(amplitude)
    n = sample_count(duration, sample_rate)
    check_band(band, n, sample_rate)
    if sweep not in ("linear", "logarithmic"):
        raise SignalError(f"sweep must be 'linear' or 'logarithmic', got {sweep!r}", field="sweep")
    t = np.arange(n) / sample_rate
    f0, f1 = band[0] / (2.0 * np.pi), band[1] / (2.0 * np.pi)  # Hz
    u = scipy_signal.chirp(t, f0, n / sample_rate, f1, method=sweep, phi=-90.0)
    u = u * scipy_signal.windows.tukey(n, CHIRP_TAPER, sym=False)
    return _to_peak(u, amplitude)

"""Orthogonal multisines: inputs made of disjoint harmonics of one record, phased for a low peak.

Each input is a sum of cosines at harmonics ``omega_k = 2 pi k / T`` of the record length
``T``; the harmonics of a band are dealt to the inputs in turn (input ``i`` of ``m`` takes the
``i``-th, ``(i + m)``-th, ... of them), so that over the record every pair of inputs has zero
inner product and each input's harmonics are its own DFT bins (Morelli [1]_, as SIDPAC's
``mkmsswp``). The phases start as Schroeder's for the given power spectrum [2]_ and are then
improved for the relative peak factor by the time-frequency swapping (clipping) iteration of
Van der Ouderaa et al. [3]_, and finally shifted in time so that the input starts (and, being
periodic, ends) at zero.

References
----------
.. [1] E. A. Morelli, "Multiple input design for real-time parameter estimation in the
   frequency domain", 13th IFAC Symposium on System Identification, Rotterdam, 2003.
.. [2] M. R. Schroeder, "Synthesis of low-peak-factor signals and binary sequences with low
   autocorrelation", IEEE Trans. Information Theory 16 (1970) 85-89.
.. [3] E. Van der Ouderaa, J. Schoukens, J. Renneboog, "Peak factor minimization using a
   time-frequency domain swapping algorithm", IEEE Trans. Instrumentation and Measurement 37
   (1988) 145-147.
"""

import numpy as np

from app.identification.signals import MIN_HARMONICS, SignalError, check_band

CLIP_LEVEL = 0.9
"""Each swapping iteration clips the signal at this fraction of its largest and smallest
values, then keeps the phases of the clipped signal's harmonics."""

SWAP_ITERATIONS = 300
"""Swapping iterations; the phases of the lowest relative peak factor met are kept."""


def interleaved_harmonics(
    band: tuple[float, float], n: int, sample_rate: float, inputs: int
) -> list[np.ndarray]:
    """The DFT bins of each of ``inputs`` inputs: the band's harmonics dealt in turn.

    Parameters
    ----------
    band : ``(low, high)``, rad/s; harmonics ``omega_k = 2 pi k sample_rate / n`` inside it
    n : samples in the record (one period)
    sample_rate : Hz
    inputs : number of inputs ``m`` (>= 1)

    Returns
    -------
    One integer array of bins ``k`` per input, each with at least ``MIN_HARMONICS``.
    """
    check_band(band, n, sample_rate)
    k = np.arange(1, (n - 1) // 2 + 1)  # below Nyquist: a Nyquist bin is not a free sinusoid
    omega = 2.0 * np.pi * sample_rate * k / n
    bins = k[(omega >= band[0] * (1 - 1e-12)) & (omega <= band[1] * (1 + 1e-12))]
    if bins.size < MIN_HARMONICS * inputs:
        raise SignalError(
            f"band_rad_s {band} holds {bins.size} harmonics of 1/duration_s (spacing "
            f"{2 * np.pi * sample_rate / n:.4g} rad/s); {inputs} inputs need at least "
            f"{MIN_HARMONICS * inputs}: lengthen duration_s or widen the band",
            field="band_rad_s",
        )
    return [bins[i::inputs] for i in range(inputs)]


def schroeder_phases(power: np.ndarray) -> np.ndarray:
    """Schroeder's low-peak phases for harmonics of relative power ``power`` (sums to 1), rad.

    ``phi_k = -2 pi sum_{l < k} (k - l) p_l`` (Schroeder 1970, eq. 11); with equal powers
    ``p_l = 1 / K`` it is ``-pi k (k - 1) / K``.
    """
    p = np.asarray(power, dtype=float) / np.sum(power)
    k = np.arange(1, p.size + 1)
    return np.asarray(
        -2.0 * np.pi * np.array([np.sum((kk - k[: kk - 1]) * p[: kk - 1]) for kk in k])
    )


def synthesise(n: int, bins: np.ndarray, amplitude: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """``u_i = sum_k a_k cos(2 pi k_b i / n + phi_k)`` at ``i = 0 .. n-1`` (an inverse FFT)."""
    spectrum = np.zeros(n // 2 + 1, dtype=complex)
    spectrum[bins] = 0.5 * n * amplitude * np.exp(1j * phase)
    return np.fft.irfft(spectrum, n=n)


def relative_peak_factor(u: np.ndarray) -> float:
    """``(max u - min u) / (2 sqrt(2) rms(u))``: 1 for a single sinusoid (Morelli 2003)."""
    u = np.asarray(u, dtype=float)
    return float(np.ptp(u) / (2.0 * np.sqrt(2.0) * np.sqrt(np.mean(u**2))))


def low_peak_phases(n: int, bins: np.ndarray, amplitude: np.ndarray) -> np.ndarray:
    """Phases of the harmonics ``bins`` (amplitudes ``amplitude``) of least relative peak factor
    met by the swapping iteration from Schroeder's phases, rad, shifted to start at zero.

    Notes
    -----
    Each iteration synthesises the signal, clips it to ``CLIP_LEVEL`` of its extremes and takes
    the phases of the clipped signal's harmonics (amplitudes kept): the clipping removes the
    peaks, the projection back onto the harmonics restores the spectrum (Van der Ouderaa et
    al. 1988). The iteration is deterministic.
    """
    phase = schroeder_phases(amplitude**2)
    best, best_factor = phase, relative_peak_factor(synthesise(n, bins, amplitude, phase))
    for _ in range(SWAP_ITERATIONS):
        u = synthesise(n, bins, amplitude, phase)
        clipped = np.clip(u, CLIP_LEVEL * u.min(), CLIP_LEVEL * u.max())
        phase = np.angle(np.fft.rfft(clipped)[bins])
        factor = relative_peak_factor(synthesise(n, bins, amplitude, phase))
        if factor < best_factor:
            best, best_factor = phase, factor
    return start_at_zero(n, bins, amplitude, best)


def start_at_zero(n: int, bins: np.ndarray, amplitude: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """The phases shifted in time so that the signal crosses zero at its first sample.

    A shift ``tau`` (in samples) adds ``2 pi k tau / n`` to harmonic ``k``'s phase: the
    spectrum's magnitudes, hence the peak factor and the orthogonality, are unchanged. The
    sign change whose sample is nearest zero is taken, then the crossing refined by
    Newton steps on the trigonometric sum itself.
    """
    u = synthesise(n, bins, amplitude, phase)
    crossings = np.flatnonzero(np.sign(u) != np.sign(np.roll(u, -1)))
    if not crossings.size:  # a signal with no zero crossing has a mean, which none here has
        raise SignalError("the multisine has no zero crossing", field="band_rad_s")
    i = crossings[np.argmin(np.abs(u[crossings]))]
    tau = i + u[i] / (u[i] - u[(i + 1) % n])  # samples, by linear interpolation
    w = 2.0 * np.pi * bins / n  # rad per sample
    for _ in range(8):
        value = np.sum(amplitude * np.cos(w * tau + phase))
        slope = -np.sum(amplitude * w * np.sin(w * tau + phase))
        tau -= value / slope
    return np.asarray(np.angle(np.exp(1j * (phase + w * tau))))

"""Measurements as the identification layer sees them: a frequency response with its random
error, and the time histories of a manoeuvre."""

from dataclasses import dataclass, field

import numpy as np

DB_PER_NEPER = 20.0 / np.log(10.0)  # dB per unit of ln|H|: 8.686


@dataclass(frozen=True)
class ChannelMeasurement:
    """One channel of a measured frequency response (per rad of aileron).

    Attributes
    ----------
    response : complex ``x / delta_a`` at each frequency (rad/rad or (rad/s)/rad)
    coherence : magnitude-squared coherence, in [0, 1] (1 when not measured)
    std_magnitude_db, std_phase_deg : per-point standard deviations given by the user, dB and
        deg, overriding the coherence-based random error; None when not given
    """

    response: np.ndarray
    coherence: np.ndarray
    std_magnitude_db: np.ndarray | None = None
    std_phase_deg: np.ndarray | None = None


@dataclass(frozen=True)
class FrequencyMeasurement:
    """A measured frequency response on one grid.

    Attributes
    ----------
    omega : frequencies, rad/s, strictly increasing
    channels : channel name (``beta``, ``p``, ``r``, ``phi``) -> its data
    averages : number of independent averages behind each estimate (``n_d`` of the random-error
        formula); None when unknown, in which case the noise scale must be estimated from the
        residuals (and significance tests use F rather than chi-square)
    dropped_points : per channel, points removed for low coherence during estimation
    """

    omega: np.ndarray
    channels: dict[str, ChannelMeasurement]
    averages: float | None = None
    dropped_points: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class TimeRecord:
    """One manoeuvre, uniformly sampled.

    Attributes
    ----------
    t : sample times, s, uniformly spaced
    delta_a : aileron input, rad
    outputs : channel -> measured response (rad, rad/s, rad/s, rad); NaN marks a missing
        sample, which the estimation (:mod:`app.identification.spectra`) refuses as a gap
    """

    t: np.ndarray
    delta_a: np.ndarray
    outputs: dict[str, np.ndarray]


def h1_relative_error(coherence: np.ndarray, averages: float | None) -> np.ndarray:
    """Normalised random error of an H1 frequency-response estimate.

    ``eps = sqrt(1 - gamma^2) / (|gamma| sqrt(2 n_d))`` (Bendat and Piersol, Random Data,
    eq. 9.90): the standard deviation of ``ln|H|`` and of the phase in rad. With ``averages``
    None, ``n_d = 1`` gives the shape only, to be scaled by an estimated noise factor.
    Coherence 1 gives 0: callers floor it (a perfect estimate has no random error).
    """
    gamma2 = np.clip(np.asarray(coherence, dtype=float), 1e-12, 1.0)
    n_d = 1.0 if averages is None else float(averages)
    return np.sqrt((1.0 - gamma2) / gamma2) / np.sqrt(2.0 * n_d)

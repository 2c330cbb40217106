"""Weighted log-magnitude and phase residuals of a model against a measured frequency response.

The fit minimises ``chi^2 = sum r^2`` over the usable points of every measured channel, with

    r_mag   = (ln|T_model| - ln|T_meas|) / sigma_ln      (= dB difference / (8.686 sigma_ln))
    r_phase = wrap(arg T_model - arg T_meas) / sigma_phase

and the standard deviations from the measurement: a per-point standard deviation the user gave,
else the random error of an H1 estimate from its coherence and number of averages
(``sigma_ln = sigma_phase = eps``, floored at 1 %). The noise model and the coherence cut are
those of the comparison (:mod:`app.identification.compare`), so that the fit's chi-square and
the comparison's failing bands judge a model by the same standard deviations.
"""

from dataclasses import dataclass
from typing import cast

import numpy as np

from app.identification.errors import MeasurementError
from app.identification.measurement import (
    DB_PER_NEPER,
    ChannelMeasurement,
    FrequencyMeasurement,
    check_usable,
    random_error,
    usable,
)
from app.physics.channels import PAIRS, pair_name


@dataclass(frozen=True)
class WeightedData:
    """The usable points of a measurement, with their standard deviations.

    Attributes
    ----------
    omega : frequencies, rad/s, shape ``(n,)``
    names : the measured channels as the measurement names them (``"beta"``, ``"r/delta_r"``)
    pairs : their indices into :data:`~app.physics.channels.PAIRS`, ``(C,)``, in that order
    usable : shape ``(C, n)``: True where the point enters the fit (coherence >= 0.6, the
        flight-test convention of the comparison)
    log_magnitude : ``ln|T_meas|``, Np, ``(C, n)``
    phase : ``arg T_meas``, rad, ``(C, n)``
    sigma_log_magnitude, sigma_phase : standard deviations of ``ln|T|`` (Np) and of the phase
        (rad), ``(C, n)``
    scale_known : False when some standard deviation came from the coherence without a number
        of averages: then it has the right shape over frequency but an unknown common factor
        (``n_d = 1`` is used), which the fit estimates from the residuals
    """

    omega: np.ndarray
    names: tuple[str, ...]
    pairs: np.ndarray
    usable: np.ndarray
    log_magnitude: np.ndarray
    phase: np.ndarray
    sigma_log_magnitude: np.ndarray
    sigma_phase: np.ndarray
    scale_known: bool

    @property
    def size(self) -> int:
        """Number of residuals: two (magnitude, phase) per usable point."""
        return 2 * int(np.count_nonzero(self.usable))

    @property
    def runs(self) -> tuple[int, ...]:
        """Lengths of the runs of :meth:`residuals` that follow one channel along frequency:
        each channel's usable points for the magnitudes, then again for the phases."""
        return tuple(int(n) for n in np.count_nonzero(self.usable, axis=1)) * 2

    @classmethod
    def from_measurement(cls, measurement: FrequencyMeasurement) -> "WeightedData":
        """The usable points of ``measurement`` and their standard deviations.

        Raises ``MeasurementError`` when a channel keeps fewer than 3 usable points, and at
        ``conditioning`` for a closed-loop estimate (its channels are the closed loop's: a
        fit of them is not implemented; ``POST /v1/fit/time-domain`` fits such records).
        """
        if measurement.estimation is not None and measurement.estimation.closed_loop is not None:
            raise MeasurementError(
                "a closed-loop estimate (conditioning closed_loop) can be compared with a model "
                "closed by its feedback, not fitted here: fit its records with POST "
                "/v1/fit/time-domain (output error, the measured surfaces driving the model)",
                field="conditioning",
            )
        check_usable(measurement)
        names = sorted(measurement.channels, key=lambda c: PAIRS.index(pair_name(c)))
        data = [measurement.channels[c] for c in names]
        sigmas = [_sigmas(channel, measurement.averages) for channel in data]
        response = np.stack([channel.response for channel in data])
        return cls(
            omega=np.asarray(measurement.omega, dtype=float),
            names=tuple(names),
            pairs=np.array([PAIRS.index(pair_name(c)) for c in names], dtype=int),
            usable=np.stack([usable(channel.coherence) for channel in data]),
            log_magnitude=np.log(np.abs(response)),
            phase=np.angle(response),
            sigma_log_magnitude=np.stack([s[0] for s in sigmas]),
            sigma_phase=np.stack([s[1] for s in sigmas]),
            scale_known=measurement.averages is not None
            or all(c.std_magnitude_db is not None and c.std_phase_deg is not None for c in data),
        )

    def residuals(self, log_response: np.ndarray) -> np.ndarray:
        """The weighted residuals of a model, shape ``(size,)``: magnitudes, then phases.

        Parameters
        ----------
        log_response : ``ln T_model`` on ``omega`` for the measured pairs, shape ``(C, n)``:
            real part ``ln|T|`` (Np), imaginary part the phase (rad, any branch)
        """
        model = log_response
        magnitude = (model.real - self.log_magnitude) / self.sigma_log_magnitude
        phase = wrap(model.imag - self.phase) / self.sigma_phase
        return np.concatenate([magnitude[self.usable], phase[self.usable]])

    def jacobian(self, log_derivatives: np.ndarray) -> np.ndarray:
        """The derivatives of :meth:`residuals`, shape ``(size, P)``.

        Parameters
        ----------
        log_derivatives : ``d ln T_model / d theta_k`` for each of ``P`` parameters, shape
            ``(P, C, n)``: real part ``d ln|T|``, imaginary part ``d arg T`` (per unit of
            ``theta_k``)
        """
        model = log_derivatives
        magnitude = model.real / self.sigma_log_magnitude
        phase = model.imag / self.sigma_phase
        return np.concatenate([magnitude[:, self.usable], phase[:, self.usable]], axis=1).T


def _sigmas(channel: ChannelMeasurement, averages: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Standard deviations of ``ln|T|`` (Np) and of the phase (rad) of one channel: the given
    ones, else the H1 random error (coherence 1 gives the 1 % floor, a finite weight)."""
    eps = random_error(channel.coherence, averages)
    magnitude = eps if channel.std_magnitude_db is None else channel.std_magnitude_db / DB_PER_NEPER
    phase = eps if channel.std_phase_deg is None else np.deg2rad(channel.std_phase_deg)
    return np.broadcast_to(magnitude, eps.shape), np.broadcast_to(phase, eps.shape)


def wrap(angle: np.ndarray) -> np.ndarray:
    """``angle`` (rad) wrapped into ``[-pi, pi)``: a phase difference on any 360-degree branch."""
    # cast, not np.asarray: a scalar angle gives a numpy scalar, returned as such
    return cast(np.ndarray, np.mod(np.asarray(angle) + np.pi, 2.0 * np.pi) - np.pi)

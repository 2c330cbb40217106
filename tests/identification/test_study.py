"""The chi-square of an unfitted model against analytic values: a measurement that is the
model's exact response offset by known log-magnitude and phase errors."""

import numpy as np
import pytest

from app.identification.measurement import ChannelMeasurement, FrequencyMeasurement
from app.identification.study import chi_square
from app.physics.aircraft import NAVION
from app.physics.channels import OUTPUTS
from app.physics.model import LateralModel

OMEGA = np.logspace(-1, 1.3, 40)  # rad/s
MODEL = LateralModel(NAVION)


def offset_measurement(log_offset: float, phase_offset: float, coherence: np.ndarray):
    """The model's aileron response of every output times ``exp(log_offset + j phase_offset)``,
    20 averages."""
    response = MODEL.frequency_response(OMEGA)[:, 0] * np.exp(log_offset + 1j * phase_offset)
    channels = {c: ChannelMeasurement(response[i], coherence) for i, c in enumerate(OUTPUTS)}
    return FrequencyMeasurement(OMEGA, channels, averages=20.0)


def test_the_exact_response_has_zero_chi_square():
    measurement = offset_measurement(0.0, 0.0, np.full(OMEGA.size, 0.9))
    chi2, residuals = chi_square(MODEL, measurement)
    assert chi2 == pytest.approx(0.0, abs=1e-18)
    assert residuals == 2 * len(measurement.channels) * OMEGA.size


def test_known_offsets_give_the_chi_square_of_the_h1_random_error():
    coherence = np.full(OMEGA.size, 0.9)
    coherence[:5] = 0.5  # below 0.6: left out
    eps = np.sqrt((1 - 0.9) / 0.9) / np.sqrt(2 * 20)  # Bendat and Piersol eq. 9.90
    delta, phi = 0.02, np.radians(1.5)  # 0.17 dB, 1.5 deg
    measurement = offset_measurement(delta, phi, coherence)
    chi2, residuals = chi_square(MODEL, measurement)
    used = len(measurement.channels) * (OMEGA.size - 5)
    assert residuals == 2 * used
    assert chi2 == pytest.approx(used * ((delta / eps) ** 2 + (phi / eps) ** 2), rel=1e-9)

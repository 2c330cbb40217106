"""Weighted residuals against hand-computed values: dB and phase differences over the H1 random
error, user standard deviations, the coherence cut, the floor and phase branches."""

import numpy as np
import pytest

from app.identification.measurement import ChannelMeasurement, FrequencyMeasurement
from app.identification.residuals import WeightedData, wrap
from app.physics.aircraft import NAVION
from app.physics.channels import STATES
from app.physics.model import LateralModel

OMEGA = np.array([0.5, 1.0, 2.0, 5.0, 10.0])  # rad/s
MODEL = np.log(LateralModel(NAVION).frequency_response(OMEGA)[:4, 0])  # ln T of STATES, (4, 5)


def _measurement(
    offset_db: float, offset_deg: float, coherence, averages, **std
) -> FrequencyMeasurement:
    """Every channel equals the model shifted by ``offset_db`` and ``offset_deg``."""
    shift = 10.0 ** (offset_db / 20.0) * np.exp(1j * np.deg2rad(offset_deg))
    channel = dict(coherence=np.broadcast_to(np.asarray(coherence, float), OMEGA.shape), **std)
    channels = {
        name: ChannelMeasurement(response=np.exp(MODEL[k]) * shift, **channel)
        for k, name in enumerate(STATES)
    }
    return FrequencyMeasurement(omega=OMEGA, channels=channels, averages=averages)


def test_residuals_are_differences_over_the_h1_random_error() -> None:
    """Bendat and Piersol eq. 9.90 with gamma^2 = 0.8, n_d = 10: eps = sqrt(0.2/0.8)/sqrt(20)."""
    data = WeightedData.from_measurement(_measurement(1.0, 3.0, 0.8, 10))
    eps = np.sqrt(0.25) / np.sqrt(20.0)
    r = data.residuals(MODEL)
    assert r.shape == (40,)
    np.testing.assert_allclose(r[:20], -1.0 / (20.0 / np.log(10.0)) / eps, rtol=1e-12)
    np.testing.assert_allclose(r[20:], -np.deg2rad(3.0) / eps, rtol=1e-12)
    assert data.scale_known


def test_user_standard_deviations_replace_the_coherence_error() -> None:
    std = dict(std_magnitude_db=np.full(5, 0.5), std_phase_deg=np.full(5, 2.0))
    data = WeightedData.from_measurement(_measurement(-1.0, 4.0, 0.9, None, **std))
    r = data.residuals(MODEL)
    np.testing.assert_allclose(r[:20], 1.0 / 0.5, rtol=1e-12)
    np.testing.assert_allclose(r[20:], -4.0 / 2.0, rtol=1e-12)
    assert data.scale_known  # both standard deviations given: no scale to estimate


def test_unknown_averages_leave_the_scale_to_estimate() -> None:
    data = WeightedData.from_measurement(_measurement(0.0, 0.0, 0.8, None))
    assert not data.scale_known
    np.testing.assert_allclose(data.sigma_phase, np.sqrt(0.25 / 2.0))  # n_d = 1: the shape


def test_points_below_coherence_0_6_are_left_out() -> None:
    coherence = [0.9, 0.59, 0.6, 0.3, 1.0]
    data = WeightedData.from_measurement(_measurement(1.0, 0.0, coherence, 5))
    assert data.size == 2 * 4 * 3
    assert data.usable[:, [0, 2, 4]].all() and not data.usable[:, [1, 3]].any()


def test_coherence_one_is_floored_at_a_finite_weight() -> None:
    data = WeightedData.from_measurement(_measurement(0.01, 0.0, 1.0, 5))
    """The comparison's 1 % floor: 0.087 dB and 0.57 deg."""
    np.testing.assert_allclose(data.residuals(MODEL)[:20], -0.01 / (20.0 / np.log(10.0)) / 1e-2)


@pytest.mark.parametrize("branch", [-2, 1, 3])
def test_phase_residuals_do_not_depend_on_the_branch(branch: int) -> None:
    data = WeightedData.from_measurement(_measurement(0.0, 170.0, 0.9, 10))
    shifted = MODEL + 2j * np.pi * branch
    np.testing.assert_allclose(data.residuals(shifted), data.residuals(MODEL), atol=1e-9)
    np.testing.assert_allclose(
        data.residuals(MODEL)[20:] * data.sigma_phase[0, 0], np.deg2rad(-170)
    )


def test_jacobian_rows_follow_the_residual_layout() -> None:
    """``d ln T = 1 + 2j`` for parameter 0, ``-3j`` for parameter 1, at every point."""
    data = WeightedData.from_measurement(_measurement(0.0, 0.0, [0.9, 0.9, 0.5, 0.9, 0.9], 10))
    derivatives = np.stack([np.full((4, 5), 1 + 2j), np.full((4, 5), -3j)])
    J = data.jacobian(derivatives)
    sigma = data.sigma_phase[0, 0]
    assert J.shape == (data.size, 2) == (32, 2)
    np.testing.assert_allclose(J[:16], [[1.0 / sigma, 0.0]] * 16)
    np.testing.assert_allclose(J[16:], [[2.0 / sigma, -3.0 / sigma]] * 16)


def test_wrap_maps_into_minus_pi_to_pi() -> None:
    angles = np.array([np.pi, -np.pi, 3 * np.pi / 2, -7.0, 0.1])
    wrapped = wrap(angles)
    assert np.all((wrapped >= -np.pi) & (wrapped < np.pi))
    np.testing.assert_allclose(np.exp(1j * wrapped), np.exp(1j * angles))

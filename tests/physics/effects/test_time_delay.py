"""``time_delay``: the steady aircraft (python-control) times ``exp(-j omega tau)``."""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects.time_delay import TimeDelay
from app.physics.model import LateralModel
from app.physics.modes import modes

RELATIVE_TOLERANCE = 1e-10  # every channel and frequency


@pytest.mark.parametrize("tau", [0.03, 0.25])
def test_time_delay_multiplies_every_channel_by_exp_minus_j_omega_tau(
    tau, omega, navion_steady_matrices, control_response, worst_relative_error
):
    A, B = navion_steady_matrices
    steady = control_response(control.ss(A, B[:, None], np.eye(4), np.zeros((4, 1))), omega)
    expected = steady * np.exp(-1j * omega * tau)

    model = LateralModel(NAVION, (TimeDelay({"tau": tau}),))

    assert (
        worst_relative_error(model.frequency_response(omega)[:4, 0], expected) < RELATIVE_TOLERANCE
    )


def test_time_delay_keeps_magnitude_and_lowers_phase_by_omega_tau(omega):
    tau = 0.1
    steady = LateralModel(NAVION).frequency_response(omega)[:4, 0]
    delayed = LateralModel(NAVION, (TimeDelay({"tau": tau}),)).frequency_response(omega)[:4, 0]

    np.testing.assert_allclose(np.abs(delayed), np.abs(steady), rtol=1e-13)
    phase_change = np.unwrap(np.angle(delayed / steady), axis=-1)
    np.testing.assert_allclose(phase_change, np.broadcast_to(-omega * tau, (4, omega.size)),
                               rtol=1e-12)  # fmt: skip


def test_time_delay_moves_no_mode():
    steady = [m.eigenvalue for m in modes(LateralModel(NAVION))]

    delayed = [m.eigenvalue for m in modes(LateralModel(NAVION, (TimeDelay({"tau": 0.2}),)))]

    assert delayed == steady

"""``actuator_lag``: the steady aircraft in series with ``1 / (tau s + 1)``, by python-control."""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects.actuator_lag import ActuatorLag
from app.physics.model import LateralModel

RELATIVE_TOLERANCE = 1e-10  # every channel and frequency


@pytest.mark.parametrize("tau", [0.05, 0.3])
def test_actuator_lag_is_a_first_order_lag_in_series(
    tau, omega, navion_steady_matrices, control_response, worst_relative_error
):
    A, B = navion_steady_matrices
    aircraft = control.ss(A, B[:, None], np.eye(4), np.zeros((4, 1)))
    expected = control_response(aircraft * control.tf(1.0, [tau, 1.0]), omega)

    model = LateralModel(NAVION, (ActuatorLag({"tau": tau}),))

    assert (
        worst_relative_error(model.frequency_response(omega)[:4, 0], expected) < RELATIVE_TOLERANCE
    )


def test_actuator_lag_halves_the_power_at_its_corner_frequency(navion_steady_matrices):
    tau = 0.1
    steady = LateralModel(NAVION).frequency_response(np.array([1.0 / tau]))[:4, 0]
    lagged = LateralModel(NAVION, (ActuatorLag({"tau": tau}),)).frequency_response(
        np.array([1.0 / tau])
    )[:4, 0]

    np.testing.assert_allclose(lagged / steady, 1.0 / (1.0 + 1j), rtol=1e-14)

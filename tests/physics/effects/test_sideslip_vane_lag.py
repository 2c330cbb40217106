"""``sideslip_vane_lag``: ``1 / (tau s + 1)`` in series with the ``beta`` output only."""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects.sideslip_vane_lag import SideslipVaneLag
from app.physics.model import LateralModel

RELATIVE_TOLERANCE = 1e-10  # every channel and frequency


@pytest.mark.parametrize("tau", [0.02, 0.2])
def test_sideslip_vane_lag_filters_the_beta_output(
    tau, omega, navion_steady_matrices, control_response, worst_relative_error
):
    A, B = navion_steady_matrices
    outputs = np.eye(4)
    measured_beta = control.tf(1.0, [tau, 1.0]) * control.ss(A, B[:, None], outputs[:1], 0.0)
    others = control.ss(A, B[:, None], outputs[1:], np.zeros((3, 1)))
    expected = np.vstack([control_response(measured_beta, omega), control_response(others, omega)])

    model = LateralModel(NAVION, (SideslipVaneLag({"tau": tau}),))

    assert (
        worst_relative_error(model.frequency_response(omega)[:4, 0], expected) < RELATIVE_TOLERANCE
    )

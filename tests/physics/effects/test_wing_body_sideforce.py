"""``wing_body_sideforce`` against the seed's steady matrices with ``Cy_beta_wf`` added by hand."""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects.wing_body_sideforce import WingBodySideforce
from app.physics.model import LateralModel

RELATIVE_TOLERANCE = 1e-10  # every channel and frequency


@pytest.mark.parametrize("cy_beta_wf", [-0.4, -1.3, 0.2])
def test_wing_body_sideforce_matches_python_control(
    cy_beta_wf,
    omega,
    navion_numbers,
    navion_steady_matrices,
    coefficient_scales,
    control_response,
    worst_relative_error,
):
    A, B = navion_steady_matrices
    A = A.copy()
    A[0, 0] += coefficient_scales(navion_numbers)["y"] * cy_beta_wf  # seed eq. 7, beta column
    system = control.ss(A, B[:, None], np.eye(4), np.zeros((4, 1)))
    expected = control_response(system, omega)

    model = LateralModel(NAVION, (WingBodySideforce({"Cy_beta_wf": cy_beta_wf}),))

    assert (
        worst_relative_error(model.frequency_response(omega)[:4, 0], expected) < RELATIVE_TOLERANCE
    )

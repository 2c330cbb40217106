"""``aileron_sideforce`` against the seed's steady matrices with ``Cy_da`` added by hand."""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects.aileron_sideforce import AileronSideforce
from app.physics.model import LateralModel
from app.physics.modes import modes

RELATIVE_TOLERANCE = 1e-10  # every channel and frequency


@pytest.mark.parametrize("cy_da", [0.05, -0.3])
def test_aileron_sideforce_matches_python_control(
    cy_da, omega, navion_numbers, navion_steady_matrices, coefficient_scales,
    control_response, worst_relative_error,
):  # fmt: skip
    A, B = navion_steady_matrices
    B = B.copy()
    B[0] += coefficient_scales(navion_numbers)["y"] * cy_da  # seed eq. 7, input column
    expected = control_response(control.ss(A, B[:, None], np.eye(4), np.zeros((4, 1))), omega)

    model = LateralModel(NAVION, (AileronSideforce({"Cy_da": cy_da}),))

    assert (
        worst_relative_error(model.frequency_response(omega)[:4, 0], expected) < RELATIVE_TOLERANCE
    )


def test_aileron_sideforce_moves_no_mode(navion_steady_matrices):
    poles = np.linalg.eigvals(navion_steady_matrices[0])

    got = [m.eigenvalue for m in modes(LateralModel(NAVION, (AileronSideforce({"Cy_da": 0.3}),)))]

    # modes() lists the upper member of the Dutch-roll pair only
    expected = sorted((z for z in poles if z.imag >= 0), key=lambda z: (z.real, z.imag))
    np.testing.assert_allclose(sorted(got, key=lambda z: (z.real, z.imag)), expected, rtol=1e-10)

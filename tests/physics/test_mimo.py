"""The two-input, five-output model against python-control on matrices written out here.

The reference ``A, B, C, D`` are typed from docs/model.md's equations (body axes at a trim with
``alpha0``, ``theta0``, the product of inertia, a lateral accelerometer away from the CG and
derivatives about a moment reference point away from it), independently of the app's
assembly; python-control computes their frequency response.
"""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION, Aircraft
from app.physics.channels import INPUTS, OUTPUTS
from app.physics.model import LateralModel
from tests.reference import WHOLE_AIRFRAME, written_out_state_space

OMEGA_GRID = np.logspace(-2, 2, 1000)  # rad/s
CONTROL_TOLERANCE = 1e-10  # relative, every pair and frequency


def _python_control(A, B, C, D) -> np.ndarray:
    response = control.frequency_response(control.ss(A, B, C, D), OMEGA_GRID)
    return response.frdata  # (outputs, inputs, n)


def _worst(got: np.ndarray, expected: np.ndarray) -> float:
    return float(np.max(np.abs(got - expected) / np.abs(expected)))


def test_whole_airframe_mimo_matches_python_control():
    aircraft = Aircraft(**WHOLE_AIRFRAME)
    expected = _python_control(*written_out_state_space(WHOLE_AIRFRAME))

    got = LateralModel(aircraft).frequency_response(OMEGA_GRID)

    assert got.shape == (len(OUTPUTS), len(INPUTS), OMEGA_GRID.size)
    assert _worst(got, expected) < CONTROL_TOLERANCE


def test_state_space_is_the_written_out_system():
    A, B, C, D = LateralModel(Aircraft(**WHOLE_AIRFRAME)).state_space(0j)

    for got, expected in zip((A, B, C, D), written_out_state_space(WHOLE_AIRFRAME), strict=True):
        np.testing.assert_allclose(got.real, expected, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("dropped", ["alpha0", "theta0", "Ixz", "sensor_x"])
def test_each_term_moves_the_response(dropped):
    """The comparison above is sensitive to every term it checks."""
    reference = _python_control(*written_out_state_space(WHOLE_AIRFRAME))
    without = LateralModel(Aircraft(**{**WHOLE_AIRFRAME, dropped: 0.0}))

    assert _worst(without.frequency_response(OMEGA_GRID), reference) > 1e-3


def test_navion_has_no_rudder_and_its_aileron_block_is_the_seed():
    response = LateralModel(NAVION).frequency_response(OMEGA_GRID)
    written = {**_NAVION_AS_WHOLE_AIRFRAME}
    expected = _python_control(*written_out_state_space(written))

    assert np.all(response[:, INPUTS.index("delta_r")] == 0)
    aileron = INPUTS.index("delta_a")
    assert _worst(response[:, aileron], expected[:, aileron]) < CONTROL_TOLERANCE


# The seed's steady Navion written as a whole airframe: its tail's sideslip terms folded in
# (seed eqs. 5-6, the printed cw as moment reference length), trim and Ixz zero.
_TAIL = 12.5 / 184.0 * -2.08 * (1 + 0.1177)
_NAVION_AS_WHOLE_AIRFRAME = {
    "mass": 91.55, "Ix": 1284.08, "Iz": 3234.72, "Ixz": 0.0, "span": 33.38, "wing_area": 184.0,
    "V": 240.0, "rho": 0.00205, "alpha0": 0.0, "theta0": 0.0,
    "Cy_beta": _TAIL, "Cy_p": 4.7, "Cy_r": 5.24, "Cl_beta": -0.029 + 2.0 / 5.7 * _TAIL,
    "Cl_p": -0.49, "Cl_r": 0.11, "Cn_beta": -0.229 - 17.13 / 5.7 * _TAIL, "Cn_p": -0.04,
    "Cn_r": -0.09, "Cy_da": 0.0, "Cl_da": 0.154, "Cn_da": -0.004, "Cy_dr": 0.0, "Cl_dr": 0.0,
    "Cn_dr": 0.0, "sensor_x": 0.0, "sensor_z": 0.0,
}  # fmt: skip

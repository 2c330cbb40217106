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

OMEGA_GRID = np.logspace(-2, 2, 1000)  # rad/s
CONTROL_TOLERANCE = 1e-10  # relative, every pair and frequency
G = 32.174  # ft/s^2

# A light twin in a slow climb: numbers unlike the Navion's, alpha0 and theta0 well off zero.
WHOLE_AIRFRAME = {
    "mass": 160.0, "Ix": 8900.0, "Iz": 17800.0, "Ixz": 420.0, "span": 41.0,
    "wing_area": 250.0, "V": 190.0, "rho": 0.00211, "alpha0": 0.105, "theta0": 0.142,
    "Cy_beta": -0.72, "Cy_p": -0.05, "Cy_r": 0.38, "Cl_beta": -0.11, "Cl_p": -0.48,
    "Cl_r": 0.12, "Cn_beta": 0.13, "Cn_p": -0.06, "Cn_r": -0.19,
    "Cy_da": 0.0, "Cl_da": 0.17, "Cn_da": -0.012, "Cy_dr": 0.21, "Cl_dr": 0.015,
    "Cn_dr": -0.092, "sensor_x": 3.2, "sensor_z": -0.8,
    "moment_reference_x": 0.6, "moment_reference_z": 0.2,
}  # fmt: skip


def _written_out(n: dict[str, float]) -> tuple[np.ndarray, ...]:
    """``A, B, C, D`` of docs/model.md eqs. (E1)-(E4) and (O1), whole-airframe form."""
    qs = 0.5 * n["rho"] * n["V"] ** 2 * n["wing_area"]
    hb = n["span"] / (2 * n["V"])
    xm, zm, b = n.get("moment_reference_x", 0.0), n.get("moment_reference_z", 0.0), n["span"]
    # coefficient per [beta, p, r] and per [da, dr], moments moved from the reference to the CG
    cy = np.array([n["Cy_beta"], n["Cy_p"] * hb, n["Cy_r"] * hb])
    cy_u = np.array([n["Cy_da"], n["Cy_dr"]])
    cl = np.array([n["Cl_beta"], n["Cl_p"] * hb, n["Cl_r"] * hb]) - zm / b * cy
    cn = np.array([n["Cn_beta"], n["Cn_p"] * hb, n["Cn_r"] * hb]) + xm / b * cy
    cl_u = np.array([n["Cl_da"], n["Cl_dr"]]) - zm / b * cy_u
    cn_u = np.array([n["Cn_da"], n["Cn_dr"]]) + xm / b * cy_u
    # [Ix -Ixz; -Ixz Iz] [p'; r'] = qSb [Cl; Cn]
    inertia = np.array([[n["Ix"], -n["Ixz"]], [-n["Ixz"], n["Iz"]]])
    moments = np.linalg.solve(inertia, qs * b * np.vstack([np.append(cl, 0.0), np.append(cn, 0.0)]))
    moments_u = np.linalg.solve(inertia, qs * b * np.vstack([cl_u, cn_u]))
    a0, t0 = n["alpha0"], n["theta0"]
    side = qs / (n["mass"] * n["V"]) * np.append(cy, 0.0)
    A = np.vstack([
        side + [0.0, np.sin(a0), -np.cos(a0), G * np.cos(t0) / n["V"]],
        moments,
        [0.0, 1.0, np.tan(t0), 0.0],
    ])  # fmt: skip
    B = np.vstack([qs / (n["mass"] * n["V"]) * cy_u, moments_u, [0.0, 0.0]])
    # ay = Y / m + x_s r' - z_s p'
    ay = n["V"] * side + n["sensor_x"] * A[2] - n["sensor_z"] * A[1]
    ay_u = qs / n["mass"] * cy_u + n["sensor_x"] * B[2] - n["sensor_z"] * B[1]
    C = np.vstack([np.eye(4), ay])
    D = np.vstack([np.zeros((4, 2)), ay_u])
    return A, B, C, D


def _python_control(A, B, C, D) -> np.ndarray:
    response = control.frequency_response(control.ss(A, B, C, D), OMEGA_GRID)
    return response.frdata  # (outputs, inputs, n)


def _worst(got: np.ndarray, expected: np.ndarray) -> float:
    return float(np.max(np.abs(got - expected) / np.abs(expected)))


def test_whole_airframe_mimo_matches_python_control():
    aircraft = Aircraft(**WHOLE_AIRFRAME)
    expected = _python_control(*_written_out(WHOLE_AIRFRAME))

    got = LateralModel(aircraft).frequency_response(OMEGA_GRID)

    assert got.shape == (len(OUTPUTS), len(INPUTS), OMEGA_GRID.size)
    assert _worst(got, expected) < CONTROL_TOLERANCE


def test_state_space_is_the_written_out_system():
    A, B, C, D = LateralModel(Aircraft(**WHOLE_AIRFRAME)).state_space(0j)

    for got, expected in zip((A, B, C, D), _written_out(WHOLE_AIRFRAME), strict=True):
        np.testing.assert_allclose(got.real, expected, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("dropped", ["alpha0", "theta0", "Ixz", "sensor_x"])
def test_each_term_moves_the_response(dropped):
    """The comparison above is sensitive to every term it checks."""
    reference = _python_control(*_written_out(WHOLE_AIRFRAME))
    without = LateralModel(Aircraft(**{**WHOLE_AIRFRAME, dropped: 0.0}))

    assert _worst(without.frequency_response(OMEGA_GRID), reference) > 1e-3


def test_navion_has_no_rudder_and_its_aileron_block_is_the_seed():
    response = LateralModel(NAVION).frequency_response(OMEGA_GRID)
    written = {**_NAVION_AS_WHOLE_AIRFRAME}
    expected = _python_control(*_written_out(written))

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

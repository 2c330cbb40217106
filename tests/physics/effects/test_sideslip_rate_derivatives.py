"""``sideslip_rate_derivatives`` against the descriptor form ``E x' = A x + B u`` solved here.

A term ``C_i,betadot (beta' bw / 2V)`` moves to the left-hand side of seed eqs. 7-9: the
``beta`` column of ``E`` gains ``-k_i C_i,betadot bw / 2V`` in the ``beta``, ``p`` and ``r``
rows (``k_i`` the dynamic-pressure factor of each equation).
"""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects.sideslip_rate_derivatives import SideslipRateDerivatives
from app.physics.model import LateralModel
from app.physics.modes import modes

RELATIVE_TOLERANCE = 1e-10  # every channel and frequency
VALUES = [
    {"Cy_betadot": 0.013, "Cl_betadot": 0.0046, "Cn_betadot": -0.039},
    {"Cy_betadot": -0.8, "Cl_betadot": 0.3, "Cn_betadot": 0.5},
]


def _mass_matrix(scales: dict[str, float], values: dict[str, float]) -> np.ndarray:
    E = np.eye(4)
    for row, axis in ((0, "y"), (1, "l"), (2, "n")):
        E[row, 0] -= scales[axis] * values[f"C{axis}_betadot"] * scales["half_span_time"]
    return E


@pytest.mark.parametrize("values", VALUES)
def test_sideslip_rate_derivatives_match_python_control(
    values, omega, navion_numbers, navion_steady_matrices, coefficient_scales,
    control_response, worst_relative_error,
):  # fmt: skip
    A, B = navion_steady_matrices
    E = _mass_matrix(coefficient_scales(navion_numbers), values)
    system = control.ss(np.linalg.solve(E, A), np.linalg.solve(E, B)[:, None], np.eye(4), 0.0)

    model = LateralModel(NAVION, (SideslipRateDerivatives(values),))

    got = model.frequency_response(omega)[:4, 0]
    assert worst_relative_error(got, control_response(system, omega)) < RELATIVE_TOLERANCE


def test_sideslip_rate_derivative_modes_are_the_descriptor_eigenvalues(
    navion_numbers, navion_steady_matrices, coefficient_scales
):
    A, _ = navion_steady_matrices
    E = _mass_matrix(coefficient_scales(navion_numbers), VALUES[1])
    poles = np.linalg.eigvals(np.linalg.solve(E, A))
    expected = sorted((z for z in poles if z.imag >= 0), key=lambda z: (z.real, z.imag))

    found = modes(LateralModel(NAVION, (SideslipRateDerivatives(VALUES[1]),)))

    assert all(m.converged for m in found)
    got = sorted((m.eigenvalue for m in found), key=lambda z: (z.real, z.imag))
    np.testing.assert_allclose(got, expected, rtol=1e-9)


def test_defaults_are_the_seed_exponential_sidewash_lag(navion_numbers):
    """The docstring's derivation: ``tau = G cw / (H V)`` with the seed's G, H (MODEL.md)."""
    n = navion_numbers
    tau = 3.04 * n["wing_chord"] / (1.330 * n["V"])
    cy = (n["tail_area"] / n["wing_area"] * n["Cy_beta_v"] * n["dsigma_dbeta"] * tau
          * 2.0 * n["V"] / n["span"])  # fmt: skip
    expected = {"Cy_betadot": cy, "Cl_betadot": n["Zv"] / n["wing_chord"] * cy,
                "Cn_betadot": -n["lv"] / n["wing_chord"] * cy}  # fmt: skip

    defaults = SideslipRateDerivatives().values

    for name, value in expected.items():
        assert defaults[name] == pytest.approx(value, rel=0.02)  # defaults carry 2 digits

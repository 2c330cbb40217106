"""``inertia_coupling`` against the mass-matrix form ``E x' = A x + B u`` solved here.

With a product of inertia the moment equations are ``Ix p' - Ixz r' = L`` and
``Iz r' - Ixz p' = N``; divided by ``Ix`` and ``Iz`` they keep the seed's steady ``A`` and
``B`` and put ``-Ixz / Ix`` and ``-Ixz / Iz`` off the diagonal of ``E``.
"""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION, Aircraft
from app.physics.effects.inertia_coupling import InertiaCoupling
from app.physics.model import LateralModel
from app.physics.modes import modes

RELATIVE_TOLERANCE = 1e-10  # every channel and frequency
SLUG_FT2_TO_KG_M2 = 14.5939029 * 0.3048**2


def _mass_matrix(numbers: dict[str, float], ixz: float) -> np.ndarray:
    E = np.eye(4)
    E[1, 2] = -ixz / numbers["Ix"]
    E[2, 1] = -ixz / numbers["Iz"]
    return E


def _navion_in_si(numbers: dict[str, float]) -> dict[str, float]:
    """The Navion's numbers in kg, m, s (derivatives unchanged)."""
    slug, ft = 14.5939029, 0.3048
    scale = {"mass": slug, "Ix": slug * ft**2, "Iz": slug * ft**2, "wing_area": ft**2,
             "tail_area": ft**2, "rho": slug / ft**3, "V": ft}  # fmt: skip
    lengths = ("span", "wing_chord", "tail_chord", "lv", "Zv")
    return {k: v * (ft if k in lengths else scale.get(k, 1.0)) for k, v in numbers.items()}


@pytest.mark.parametrize("ixz", [-100.0, 600.0])
def test_inertia_coupling_matches_the_mass_matrix_form(
    ixz, omega, navion_numbers, navion_steady_matrices, descriptor_response, worst_relative_error
):
    A, B = navion_steady_matrices
    expected = descriptor_response(_mass_matrix(navion_numbers, ixz), A, B, 1j * omega)

    model = LateralModel(NAVION, (InertiaCoupling({"dIxz": ixz}),))

    assert (
        worst_relative_error(model.frequency_response(omega)[:4, 0], expected) < RELATIVE_TOLERANCE
    )


def test_inertia_coupling_matches_python_control(
    omega, navion_numbers, navion_steady_matrices, control_response, worst_relative_error
):
    A, B = navion_steady_matrices
    E = _mass_matrix(navion_numbers, 400.0)
    system = control.ss(np.linalg.solve(E, A), np.linalg.solve(E, B)[:, None], np.eye(4), 0.0)

    model = LateralModel(NAVION, (InertiaCoupling({"dIxz": 400.0}),))

    got = model.frequency_response(omega)[:4, 0]
    assert worst_relative_error(got, control_response(system, omega)) < RELATIVE_TOLERANCE


def test_inertia_coupling_takes_ixz_in_kg_m2_for_an_si_aircraft(
    omega, navion_numbers, seed_state_space, descriptor_response, worst_relative_error
):
    si = _navion_in_si(navion_numbers)
    ixz = 400.0 * SLUG_FT2_TO_KG_M2
    A, B = seed_state_space(si, 9.80665)
    expected = descriptor_response(_mass_matrix(si, ixz), A, B, 1j * omega)

    model = LateralModel(Aircraft.from_seed(**si, units="si"), (InertiaCoupling({"dIxz": ixz}),))

    assert (
        worst_relative_error(model.frequency_response(omega)[:4, 0], expected) < RELATIVE_TOLERANCE
    )


def test_inertia_coupling_modes_are_the_mass_matrix_eigenvalues(
    navion_numbers, navion_steady_matrices
):
    A, _ = navion_steady_matrices
    poles = np.linalg.eigvals(np.linalg.solve(_mass_matrix(navion_numbers, 600.0), A))
    expected = sorted((z for z in poles if z.imag >= 0), key=lambda z: (z.real, z.imag))

    found = modes(LateralModel(NAVION, (InertiaCoupling({"dIxz": 600.0}),)))

    assert all(m.converged for m in found)
    got = sorted((m.eigenvalue for m in found), key=lambda z: (z.real, z.imag))
    np.testing.assert_allclose(got, expected, rtol=1e-9)

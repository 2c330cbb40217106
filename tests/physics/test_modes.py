"""The lateral modes against MODEL.md's eigenvalues and a dense numpy characteristic function.

References: MODEL.md's steady eigenvalues and unsteady Dutch-roll root (4 decimals, so 1e-4);
the eigenvalues of the state matrix written out in ``conftest.py`` from seed eqs. 5-13; and
``det(s I - A(s))`` and ``numpy.linalg.solve`` of the dense 4x4 system, built from
``state_space`` rather than from the structured solve in ``response``.
"""

import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.model import LateralModel
from app.physics.modes import modes

QUOTED = 1e-4  # MODEL.md quotes 4 decimals

STEADY_ROOTS = {"roll": -9.2381, "dutch_roll": -0.5951 + 4.8559j, "spiral": 0.0259}


def _by_name(model: LateralModel) -> dict:
    return {mode.name: mode for mode in modes(model)}


def test_steady_modes_are_the_eigenvalues_quoted_in_model_md(steady):
    found = _by_name(steady)

    assert set(found) == set(STEADY_ROOTS)
    for name, root in STEADY_ROOTS.items():
        assert abs(found[name].eigenvalue - root) < QUOTED, name
    assert abs(found["dutch_roll"].natural_frequency_rad_s - 4.8922) < QUOTED
    assert abs(found["dutch_roll"].damping_ratio - 0.1216) < QUOTED
    assert found["spiral"].time_constant_s < 0  # divergent


def test_steady_modes_are_the_eigenvalues_of_the_seed_state_matrix(
    steady, navion_numbers, seed_state_space
):
    A, _ = seed_state_space(navion_numbers, 32.174)
    expected = np.linalg.eigvals(A)
    expected = np.sort_complex(expected[expected.imag >= 0])

    got = np.sort_complex([mode.eigenvalue for mode in modes(steady)])

    np.testing.assert_allclose(got, expected, rtol=1e-10)


def test_unsteady_dutch_roll_root_is_quoted_in_model_md(unsteady):
    dutch_roll = _by_name(unsteady)["dutch_roll"]

    assert dutch_roll.converged
    assert abs(dutch_roll.eigenvalue - (-0.4147 + 4.9409j)) < QUOTED
    assert abs(dutch_roll.damping_ratio - 0.0836) < QUOTED
    assert abs(dutch_roll.natural_frequency_rad_s - 4.958) < 1e-3  # quoted to 3 decimals


def _characteristic(model: LateralModel, s: complex) -> complex:
    """``det(s I - A(s))`` by numpy's LU determinant of the dense matrix."""
    A = model.state_space(np.array([s]))[0]
    return complex(np.linalg.det(s * np.eye(4) - A[0]))


@pytest.mark.parametrize("name", ["roll", "dutch_roll", "spiral"])
def test_unsteady_modes_are_roots_of_the_characteristic_function(unsteady, name):
    root = _by_name(unsteady)[name].eigenvalue
    h = 1e-6 * abs(root)
    slope = (_characteristic(unsteady, root + h) - _characteristic(unsteady, root - h)) / (2 * h)

    newton_step = _characteristic(unsteady, root) / slope

    assert abs(newton_step) < 1e-10 * abs(root)


def test_unsteady_dutch_roll_is_less_damped_than_steady(steady, unsteady):
    steady_zeta = _by_name(steady)["dutch_roll"].damping_ratio
    unsteady_zeta = _by_name(unsteady)["dutch_roll"].damping_ratio

    # MODEL.md: unsteadiness lowers the Dutch-roll damping by about a third
    assert 0.25 < 1.0 - unsteady_zeta / steady_zeta < 0.4


S_POINTS = np.array([
    sigma + 1j * omega for sigma in (-2.0, -0.3, 0.0, 0.4) for omega in (0.1, 1.0, 4.9, 30.0)
])  # fmt: skip
"""Complex Laplace points (1/s), on and off the imaginary axis, some beside the Dutch roll."""


@pytest.mark.parametrize("model_name", ["steady", "unsteady"])
def test_response_agrees_with_dense_solve_at_complex_s(model_name, request):
    model = request.getfixturevalue(model_name)
    A, B, C, D = model.state_space(S_POINTS)
    states = np.linalg.solve(S_POINTS[:, None, None] * np.eye(4) - A, B)
    dense = np.moveaxis(C @ states + D, 0, -1)  # (outputs, inputs, points)

    got = model.response(S_POINTS)

    np.testing.assert_allclose(got, dense, rtol=1e-12, atol=0)


def test_four_real_roots_are_all_named(seed_state_space, navion_numbers):
    """With the span as tail-moment reference the Navion's Dutch roll splits into two real
    roots, one divergent; every eigenvalue of the independently written A keeps a name."""
    A, _ = seed_state_space(navion_numbers, 32.174, tail_reference="span")
    roots = np.sort(np.linalg.eigvals(A).real)
    found = modes(LateralModel(NAVION.with_values(tail_moment_reference="span")))
    assert sorted(m.eigenvalue.real for m in found) == pytest.approx(roots.tolist(), rel=1e-9)
    assert sorted(m.name for m in found) == ["directional", "directional", "roll", "spiral"]
    assert max(m.eigenvalue.real for m in found if m.name == "directional") > 0

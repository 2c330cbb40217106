"""Independent references for the effect tests, on top of ``tests/physics/conftest.py``.

The effects are checked against the seed's steady matrices written out there
(``seed_state_space``), extended here by hand in descriptor form ``E x' = A x + B u`` and
solved with plain numpy or python-control, never through the app's assembly.
"""

from collections.abc import Callable, Mapping

import control
import numpy as np
import pytest

G_IMPERIAL = 32.174  # ft/s^2


def _coefficient_scales(n: Mapping[str, float]) -> dict[str, float]:
    """Seed eqs. 7-9: state-derivative per unit coefficient, and ``bw / 2V``.

    ``y``: 1/s (``beta'`` per unit ``Cy``), ``l``, ``n``: 1/s^2 (``p'``, ``r'`` per unit ``Cl``,
    ``Cn``), ``half_span_time``: s.
    """
    dynamic = 0.5 * n["rho"] * n["V"] ** 2 * n["wing_area"]
    return {
        "y": dynamic / (n["mass"] * n["V"]),
        "l": dynamic * n["span"] / n["Ix"],
        "n": dynamic * n["span"] / n["Iz"],
        "half_span_time": n["span"] / (2.0 * n["V"]),
    }


def _descriptor_response(E: np.ndarray, A: np.ndarray, B: np.ndarray, s: np.ndarray):
    """``x / u`` of ``E x' = A x + B u`` at each ``s``: dense solves, shape ``(4, n)``."""
    return np.stack([np.linalg.solve(sk * E - A, B) for sk in s], axis=-1)


def _control_response(system: control.StateSpace, omega: np.ndarray) -> np.ndarray:
    """Frequency response of a single-input system by python-control, shape ``(outputs, n)``."""
    response = control.frequency_response(system, omega)
    np.testing.assert_array_equal(response.omega, omega)
    return response.frdata[:, 0, :]


def _worst_relative_error(got: np.ndarray, expected: np.ndarray) -> float:
    return float(np.max(np.abs(got - expected) / np.abs(expected)))


@pytest.fixture
def omega() -> np.ndarray:
    """Comparison grid, rad/s: 0.03 to 63 rad/s across the three modes."""
    return np.logspace(-1.5, 1.8, 240)


@pytest.fixture
def coefficient_scales() -> Callable[[Mapping[str, float]], dict[str, float]]:
    """``numbers -> {"y", "l", "n", "half_span_time"}`` from seed eqs. 7-9."""
    return _coefficient_scales


@pytest.fixture
def descriptor_response() -> Callable[..., np.ndarray]:
    """``(E, A, B, s) -> x / u`` (shape ``(4, n)``) by dense solves."""
    return _descriptor_response


@pytest.fixture
def control_response() -> Callable[[control.StateSpace, np.ndarray], np.ndarray]:
    """``(system, omega) -> response`` (shape ``(outputs, n)``) by python-control."""
    return _control_response


@pytest.fixture
def worst_relative_error() -> Callable[[np.ndarray, np.ndarray], float]:
    """Largest ``|got - expected| / |expected|`` over channels and frequencies."""
    return _worst_relative_error


@pytest.fixture
def navion_steady_matrices(navion_numbers, seed_state_space) -> tuple[np.ndarray, np.ndarray]:
    """The seed's steady ``A`` (4x4) and ``B`` (4,), written out from seed eqs. 5-13."""
    return seed_state_space(navion_numbers, G_IMPERIAL)

"""The lateral model's frequency response against independent references.

References: python-control on state-space matrices written out in ``conftest.py`` from seed
eqs. 5-13; MODEL.md's reference table and its reading of seed Fig. 2; the analytic limit
``Hs -> (dsigma/dbeta)_ss``, ``Hy -> (Cy_beta)_ss,v`` as ``omega -> 0``.
"""

import control
import numpy as np
import pytest
from scipy.optimize import brentq

from app.physics.aircraft import NAVION, Aircraft
from app.physics.channels import OUTPUTS
from app.physics.errors import SingularFrequencyError
from app.physics.model import LateralModel
from tests.reference import REFERENCE_TABLE

OMEGA_GRID = np.logspace(-2, 2, 1000)  # rad/s, the comparison grid
CONTROL_TOLERANCE = 1e-10  # relative, every channel and frequency

# A heavier aircraft in SI units (kg, m, s), with numbers unlike the Navion's everywhere.
SI_AIRCRAFT = {
    "mass": 5200.0, "Ix": 21000.0, "Iz": 56000.0, "span": 15.6, "wing_chord": 2.1,
    "tail_chord": 1.7, "wing_area": 31.0, "tail_area": 5.2, "lv": 7.4, "Zv": 1.3,
    "V": 118.0, "rho": 0.91,
    "Cy_r": 0.31, "Cy_p": -0.12, "Cl_r": 0.18, "Cl_p": -0.52, "Cl_da": 0.11,
    "Cn_r": -0.17, "Cn_p": -0.06, "Cn_da": -0.012,
    "Cl_beta_wf": -0.07, "Cn_beta_wf": -0.05, "Cy_beta_v": -3.1, "dsigma_dbeta": 0.08,
}  # fmt: skip
G_SI = 9.80665  # m/s^2


def _python_control_response(A: np.ndarray, B: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """``x / delta_a`` of ``(A, B)`` by python-control, shape ``(4, n)``."""
    system = control.ss(A, B[:, None], np.eye(4), np.zeros((4, 1)))
    response = control.frequency_response(system, omega)
    np.testing.assert_array_equal(response.omega, omega)
    return response.frdata[:, 0, :]


def _worst_relative_error(got: np.ndarray, expected: np.ndarray) -> dict[str, float]:
    error = np.abs(got - expected) / np.abs(expected)
    return {channel: float(e.max()) for channel, e in zip(OUTPUTS, error, strict=True)}


def test_steady_navion_matches_python_control(navion_numbers, seed_state_space):
    A, B = seed_state_space(navion_numbers, 32.174)
    expected = _python_control_response(A, B, OMEGA_GRID)

    worst = _worst_relative_error(LateralModel(NAVION).frequency_response(OMEGA_GRID), expected)

    assert all(e < CONTROL_TOLERANCE for e in worst.values()), worst


@pytest.mark.parametrize(("reference", "length"), [("mean_chord", "wing_chord"), ("span", "span")])
@pytest.mark.parametrize("name", ["navion", "si_aircraft"])
def test_steady_model_matches_python_control_for_any_aircraft(
    name, reference, length, navion_numbers, seed_state_space
):
    numbers, units, g = {
        "navion": (navion_numbers, "imperial", 32.174),
        "si_aircraft": (SI_AIRCRAFT, "si", G_SI),
    }[name]
    A, B = seed_state_space(numbers, g, length)
    aircraft = Aircraft(**numbers, units=units, tail_moment_reference=reference)
    expected = _python_control_response(A, B, OMEGA_GRID)

    worst = _worst_relative_error(LateralModel(aircraft).frequency_response(OMEGA_GRID), expected)

    assert all(e < CONTROL_TOLERANCE for e in worst.values()), worst


DB_TOLERANCE = 1e-3  # dB: the table's last digit
DEG_TOLERANCE = 1e-2  # deg


def _bode(model: LateralModel, omega: float, channel: str) -> tuple[float, float]:
    """Magnitude (dB) and phase (deg, in (-180, 180]) of one channel at one frequency."""
    h = model.frequency_response(np.array([omega]))[OUTPUTS.index(channel), 0]
    return 20.0 * np.log10(abs(h)), float(np.degrees(np.angle(h)))


def _phase_difference_deg(a: float, b: float) -> float:
    return (a - b + 180.0) % 360.0 - 180.0


@pytest.mark.parametrize(("omega", "channel", *"abcd"), REFERENCE_TABLE)
def test_models_reproduce_the_reference_table(steady, unsteady, omega, channel, a, b, c, d):
    for model, (db, deg) in ((steady, (a, b)), (unsteady, (c, d))):
        got_db, got_deg = _bode(model, omega, channel)
        assert abs(got_db - db) < DB_TOLERANCE
        assert abs(_phase_difference_deg(got_deg, deg)) < DEG_TOLERANCE


def _changes(steady: LateralModel, unsteady: LateralModel, omega: np.ndarray):
    """Unsteady minus steady: magnitude (dB) and phase (deg) per channel, shape (4, n)."""
    ratio = unsteady.frequency_response(omega) / steady.frequency_response(omega)
    return 20.0 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))


def test_unsteadiness_raises_beta_and_r_at_the_dutch_roll_resonance(steady, unsteady):
    db, _ = _changes(steady, unsteady, np.array([5.0]))
    beta, r = OUTPUTS.index("beta"), OUTPUTS.index("r")

    # MODEL.md quotes +3.3 dB (beta) and +3.7 dB (r), rounded to 0.1 dB
    assert abs(db[beta, 0] - 3.3) <= 0.05
    assert abs(db[r, 0] - 3.7) <= 0.05


def test_unsteadiness_changes_beta_and_r_magnitude_most_near_the_dutch_roll(steady, unsteady):
    omega = np.logspace(-2, 2, 2001)
    db, _ = _changes(steady, unsteady, omega)
    largest = np.abs(db).max(axis=1)
    where = omega[np.abs(db).argmax(axis=1)]
    beta, p, r, phi = (OUTPUTS.index(c) for c in ("beta", "p", "r", "phi"))

    assert min(largest[beta], largest[r]) > max(largest[p], largest[phi])
    # the Dutch roll is at 4.89 rad/s (steady) and 4.96 rad/s (unsteady)
    assert 4.5 < where[beta] < 5.5 and 4.5 < where[r] < 5.5


@pytest.mark.parametrize(("channel", "omega"), [("beta", 4.0), ("r", 4.0), ("r", 7.0), ("r", 10.0)])
def test_unsteadiness_shifts_phase_by_5_to_10_deg_off_the_resonance(
    steady, unsteady, channel, omega
):
    """MODEL.md's phase shifts of 5 to 10 deg between 4 and 10 rad/s, at the table's points.

    The statement does not hold everywhere in the band: at the resonance (5 rad/s) the shift
    is small, and beta's shift at 10 rad/s is 3.5 deg (reference table).
    """
    _, deg = _changes(steady, unsteady, np.array([omega]))

    assert 5.0 <= abs(deg[OUTPUTS.index(channel), 0]) <= 10.0


def test_unsteady_tends_to_steady_as_omega_falls(steady, unsteady):
    omega = np.array([1e-1, 1e-2, 1e-3, 1e-4, 1e-5])  # rad/s, falling
    difference = np.abs(unsteady.frequency_response(omega) / steady.frequency_response(omega) - 1)

    assert np.all(np.diff(difference, axis=1) < 0), difference
    assert np.all(difference[:, 3] < 1e-3), difference  # at 1e-4 rad/s


def _dutch_roll(aircraft: Aircraft) -> complex:
    eigenvalues = np.linalg.eigvals(LateralModel(aircraft).system_matrices(0j)[0])
    return complex(eigenvalues[np.argmax(eigenvalues.imag)])


def test_frequency_on_an_undamped_pole_raises_singular_frequency_error():
    # the yaw damping at which the Navion's Dutch roll loses all damping
    Cn_r = brentq(lambda c: _dutch_roll(NAVION.with_values(Cn_r=c)).real, -0.09, 1.0, xtol=1e-16)
    aircraft = NAVION.with_values(Cn_r=Cn_r)
    pole = _dutch_roll(aircraft)
    assert abs(pole.real) < 1e-12 * abs(pole)

    with pytest.raises(SingularFrequencyError, match="singular") as error:
        LateralModel(aircraft).frequency_response(np.array([1.0, pole.imag, 10.0]))
    assert error.value.field == "frequency"

    beside = LateralModel(aircraft).frequency_response(np.array([pole.imag * (1 + 1e-6)]))
    assert np.all(np.isfinite(beside))

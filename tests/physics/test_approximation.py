"""The rational approximation of non-rational models, checked through python-control against
the model's own frequency response on a grid other than the fit's."""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.approximation import approximate, pade
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel

AIRCRAFT = NAVION.with_values(Cy_dr=0.1, Cl_dr=0.01, Cn_dr=-0.07)
BAND = (0.1, 30.0)  # rad/s
OMEGA = np.geomspace(*BAND, 777)


def python_control_error(model: LateralModel, approximation) -> tuple[float, float]:
    """Worst magnitude (dB) and phase (deg) error of python-control's response of the JSON-like
    A, B, C, D over ``OMEGA``, at points within 60 dB of each pair's peak."""
    system = approximation.system
    ss = control.ss(*(np.asarray(m).tolist() for m in (system.A, system.B, system.C, system.D)))
    fitted = control.frequency_response(ss, OMEGA).frdata
    exact = model.frequency_response(OMEGA)
    peak = np.max(np.abs(exact), axis=-1, keepdims=True)
    counted = (np.abs(exact) > 1e-3 * peak) & (peak > 0)
    ratio = fitted[counted] / exact[counted]
    return (float(np.max(np.abs(20 * np.log10(np.abs(ratio))))),
            float(np.max(np.abs(np.angle(ratio, deg=True)))))  # fmt: skip


@pytest.mark.parametrize(
    ("effects", "lags_per_decade", "db", "deg"),
    [
        (SEED_UNSTEADY, 2, 0.2, 0.5),
        (SEED_UNSTEADY, 4, 0.01, 0.05),
        (("unsteady_tail_sideforce",), 2, 0.05, 0.2),
        (("unsteady_sidewash", "time_delay", "actuator_lag"), 4, 0.01, 0.1),
    ],
)
def test_python_control_reproduces_the_approximation_within_its_stated_error(
    effects, lags_per_decade, db, deg
):
    model = LateralModel(AIRCRAFT, tuple(CATALOG[name]() for name in effects))
    approximation = approximate(model, BAND, lags_per_decade=lags_per_decade)
    assert approximation.worst_magnitude_db < db
    assert approximation.worst_phase_deg < deg
    assert approximation.spurious_poles == ()
    magnitude_db, phase_deg = python_control_error(model, approximation)
    assert magnitude_db <= 1.05 * approximation.worst_magnitude_db + 1e-9
    assert phase_deg <= 1.05 * approximation.worst_phase_deg + 1e-9


def test_beta_dot_derivatives_have_an_exact_descriptor_realisation():
    model = LateralModel(AIRCRAFT, (CATALOG["sideslip_rate_derivatives"](),))
    approximation = approximate(model, BAND)
    assert approximation.lag_states == 0
    assert approximation.worst_magnitude_db < 1e-9 and approximation.worst_phase_deg < 1e-7


def test_pade_approximant_of_a_delay():
    num, den = pade(0.1, 3)
    omega = np.geomspace(0.1, 10.0, 50)
    ratio = np.polyval(num, 1j * omega) / np.polyval(den, 1j * omega)
    np.testing.assert_allclose(np.abs(ratio), 1.0, rtol=1e-12)  # all-pass
    np.testing.assert_allclose(np.angle(ratio), -0.1 * omega, atol=2e-5)  # omega tau <= 1
    assert np.all(np.roots(den).real < 0)


def test_a_band_must_be_increasing_and_positive():
    with pytest.raises(PhysicsError, match="0 < low < high"):
        approximate(LateralModel(AIRCRAFT), (10.0, 1.0))

"""The seed's unsteady transfers against direct numerical Fourier integrals of eqs. 1 and 2.

Duhamel's integral (seed eqs. 3, 4) makes the transfer of a step response ``d(t)`` equal to
``H(j omega) = j omega int_0^inf d(t) exp(-j omega t) dt``. Each indicial function is a constant
``k`` plus a part ``g(t)`` that decays (eq. 2) or falls as ``1 / (T0 - t)`` (eq. 1), so
``H = k + j omega int_0^inf g(t) exp(-j omega t) dt`` (``j omega`` times the transform of the
step is 1 exactly). The integral of ``g`` is computed numerically from the printed formula:
``scipy.integrate.quad`` with ``weight="cauchy"`` (QAWC) for the principal value on
``[0, 3 T0]`` around the singular point, ``weight="cos"``/``"sin"`` on a finite range (QAWO)
while the exponentials decay, and on the semi-infinite rest (QAWF, whose extrapolation over
cycles handles the slow ``1 / t`` tail).
"""

import numpy as np
import pytest
from scipy import integrate, special

from app.physics.aircraft import NAVION
from app.physics.effects.unsteady_sidewash import UnsteadySidewash, shifted_exponential_integral
from app.physics.effects.unsteady_tail_sideforce import UnsteadyTailSideforce
from app.physics.model import LateralModel

OMEGA = [0.05, 0.5, 2.0, 5.0, 20.0, 80.0]  # rad/s
TOLERANCE = 1e-6  # relative
QUAD = {"epsabs": 1e-13, "epsrel": 1e-12, "limit": 200}
SPLIT = 3.0  # the principal value is taken on [0, SPLIT * T0], T0 not at its midpoint
SETTLE = 1.0  # s: the exponentials of eqs. 1-2 have died out (time constants < 0.02 s)

a = NAVION
T0 = 2.0 * (a.lv - a.wing_chord) / a.V  # s, singular time of eq. 1


def _fourier(g, start: float, omega: float) -> complex:
    """``int_start^inf g(t) exp(-j omega t) dt``: QAWO up to ``start + SETTLE``, QAWF after."""
    stop = start + SETTLE
    real = integrate.quad(g, start, stop, weight="cos", wvar=omega, **QUAD)[0]
    imag = integrate.quad(g, start, stop, weight="sin", wvar=omega, **QUAD)[0]
    real += integrate.quad(g, stop, np.inf, weight="cos", wvar=omega, epsabs=1e-12)[0]
    imag += integrate.quad(g, stop, np.inf, weight="sin", wvar=omega, epsabs=1e-12)[0]
    return real - 1j * imag


def _principal_value_fourier(residue, g, omega: float) -> complex:
    """``PV int_0^inf g(t) exp(-j omega t) dt`` for ``g`` with a simple pole at ``T0``.

    ``residue(t) = (t - T0) g(t)`` is smooth; QAWC integrates ``residue(t) / (t - T0)``.
    """

    def part(t, which):
        value = residue(t) * np.exp(-1j * omega * t)
        return value.real if which == "real" else value.imag

    near = [
        integrate.quad(part, 0.0, SPLIT * T0, args=(which,), weight="cauchy", wvar=T0, **QUAD)[0]
        for which in ("real", "imag")
    ]
    return complex(*near) + _fourier(g, SPLIT * T0, omega)


def _sidewash_step(t, F: float, G: float, H: float):
    """Seed eq. 1 as printed, minus its steady value, per unit ``(dsigma/dbeta)_ss``."""
    return -F / (a.lv / a.wing_chord - 1.0 - a.V * t / (2.0 * a.wing_chord)) - G * np.exp(
        -H * a.V * t / a.wing_chord
    )


def _sidewash_residue(t, F: float, G: float, H: float):
    """``(t - T0)`` times :func:`_sidewash_step`, using ``lv/cw - 1 - V t/(2 cw) = V (T0 - t) /
    (2 cw)``: smooth through ``T0``, where the printed form is 0/0."""
    return 2.0 * F * a.wing_chord / a.V - (t - T0) * G * np.exp(-H * a.V * t / a.wing_chord)


def _sideforce_step(t, y: float, z: float):
    """Seed eq. 2 minus its steady value, per unit ``(Cy_beta)_ss,v``."""
    return -y * np.exp(-z * a.V * t / (a.tail_chord / 2.0))


def test_sidewash_residue_is_eq_1_times_t_minus_T0():
    t = np.array([0.0, 0.5, 0.99, 1.01, 2.0, 30.0]) * T0
    p = UnsteadySidewash().values

    np.testing.assert_allclose((t - T0) * _sidewash_step(t, **p), _sidewash_residue(t, **p),
                               rtol=1e-12)  # fmt: skip


@pytest.mark.parametrize("omega", OMEGA)
@pytest.mark.parametrize("params", [{}, {"F": -0.6, "G": 1.2, "H": 4.0}])
def test_sidewash_transfer_matches_fourier_integral_of_eq_1(omega, params):
    effect = UnsteadySidewash(params)
    p = effect.values
    integral = _principal_value_fourier(
        lambda t: _sidewash_residue(t, **p), lambda t: _sidewash_step(t, **p), omega
    )
    expected = a.dsigma_dbeta * (1.0 + 1j * omega * integral)

    got = LateralModel(a, (effect,)).terms(np.array([1j * omega])).sidewash[0]

    assert abs(got - expected) < TOLERANCE * abs(expected)


@pytest.mark.parametrize("omega", OMEGA)
@pytest.mark.parametrize("params", [{}, {"y": 0.4, "z": 2.5}])
def test_tail_sideforce_transfer_matches_fourier_integral_of_eq_2(omega, params):
    effect = UnsteadyTailSideforce(params)
    integral = _fourier(lambda t: _sideforce_step(t, **effect.values), 0.0, omega)
    expected = a.Cy_beta_v * (1.0 + 1j * omega * integral)

    got = LateralModel(a, (effect,)).terms(np.array([1j * omega])).tail_sideforce[0]

    assert abs(got - expected) < TOLERANCE * abs(expected)


def _singular_term_integral(omega: float) -> complex:
    """``PV int_0^inf exp(-j omega t) / (T0 - t) dt``, numerically."""
    return _principal_value_fourier(lambda t: -1.0, lambda t: 1.0 / (T0 - t), omega)


@pytest.mark.parametrize("omega", OMEGA)
def test_expi_branch_gives_the_principal_value_integral(omega):
    x = omega * T0
    expected = _singular_term_integral(omega)

    assert abs(np.exp(-1j * x) * special.expi(1j * x) - expected) < TOLERANCE * abs(expected)
    got = shifted_exponential_integral(np.array([1j * omega]), T0)[0]
    assert abs(got - expected) < TOLERANCE * abs(expected)


@pytest.mark.parametrize("omega", OMEGA)
def test_exp1_branch_misses_the_principal_value_integral_by_j_pi(omega):
    x = omega * T0
    wrong = np.exp(-1j * x) * -special.exp1(-1j * x)

    difference = np.exp(1j * x) * (_singular_term_integral(omega) - wrong)

    assert abs(difference - 1j * np.pi) < TOLERANCE * np.pi


@pytest.mark.parametrize("omega", OMEGA)
def test_singular_term_at_negative_frequency_is_the_conjugate(omega):
    """A real indicial function has ``H(-j omega) = conj(H(j omega))`` (the ``sici`` path)."""
    got = shifted_exponential_integral(np.array([-1j * omega, 1j * omega]), T0)

    assert abs(got[0] - np.conj(_singular_term_integral(omega))) < TOLERANCE * abs(got[0])
    assert got[0] == np.conj(got[1])


def test_the_series_near_the_axis_matches_complex_expi():
    """Off the axis (an FFT simulation's damped contour) the Taylor series from ``j x`` agrees
    with ``scipy.special.expi`` within 1e-11 of the value, its edges included, and the points
    outside its region go by ``expi`` itself."""
    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(-5e3, 5e3, 5000), [-10.0, 10.0, 10.0, -10.0]])
    delta = np.concatenate([rng.uniform(-0.1, 0.1, 5000), [0.1, -0.1, 0.1, -0.1]])
    outside = rng.uniform(-3.0, 3.0, 500) + 1j * rng.uniform(-30.0, 30.0, 500)
    z = np.concatenate([delta + 1j * x, outside])
    expected = np.exp(-z) * special.expi(z)

    got = shifted_exponential_integral(z / T0, T0)

    assert np.max(np.abs(got - expected) / np.abs(expected)) < 1e-11

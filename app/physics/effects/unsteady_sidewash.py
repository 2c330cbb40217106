"""Unsteady sidewash at the vertical tail (seed eqs. 1, 3 and 14)."""

import math
from collections.abc import Mapping
from typing import cast

import numpy as np
from scipy import special

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import Effect, Parameter
from app.physics.terms import LateralTerms

SERIES_MIN_X = 10.0
"""Smallest ``|Im(s T0)|`` at which the series of :func:`shifted_exponential_integral` is used."""

SERIES_MAX_DELTA = 0.1
"""Largest ``|Re(s T0)|`` at which the series of :func:`shifted_exponential_integral` is used."""

SERIES_TERMS = 6
"""Terms of that series: its remainder is below 5e-12 where it is used (about 2e-12 of the
value, whose modulus is near pi there)."""


def shifted_exponential_integral(s: np.ndarray, T0: Value) -> np.ndarray:
    """``exp(-s T0) Ei(s T0)``: the principal-value transform of ``1 / (T0 - t)``.

    Parameters
    ----------
    s : Laplace variable, rad/s
    T0 : time of the singular point, s (``T0 > 0``)

    Notes
    -----
    ``PV int_0^inf exp(-s t) / (T0 - t) dt = exp(-s T0) Ei(s T0)``. With real ``T0`` and
    ``z = s T0 = delta + j x``: on the imaginary axis (``delta = 0``) through
    ``Ei(j x) = Ci(|x|) + j sign(x) (Si(|x|) + pi/2)`` (``scipy.special.sici``, some 25 times
    cheaper than complex ``expi``); near it (``|delta| <= SERIES_MAX_DELTA``,
    ``|x| >= SERIES_MIN_X``, as in an FFT simulation's damped contour) by the Taylor series
    from ``j x``: ``Ei^(n)(z) = exp(z) h_(n-1)(1/z)`` with
    ``h_m(w) = sum_k (-1)^k m! / (m - k)! w^(k+1)`` (the derivatives of ``exp(z) / z``), so
    ``exp(-z) Ei(z) = exp(-delta) [exp(-j x) Ei(j x) + sum_n delta^n / n! h_(n-1)(1 / (j x))]``.
    Elsewhere complex ``scipy.special.expi``, analytic away from the negative real axis
    (docs/model.md: the ``-exp1(-z)`` branch differs by ``j pi`` and is wrong here).
    """
    s = np.asarray(s)
    if not np.isrealobj(T0):
        # cast, not np.asarray: a scalar s gives a numpy scalar, returned as such
        return cast(np.ndarray, np.exp(-s * T0) * special.expi(s * T0))
    z = np.asarray(s * T0, dtype=complex)
    if not np.any(z.real):
        return _on_the_axis(z.imag)
    series = (np.abs(z.imag) >= SERIES_MIN_X) & (np.abs(z.real) <= SERIES_MAX_DELTA)
    result = np.empty(z.shape, dtype=complex)
    rest = z[~series]
    result[~series] = np.exp(-rest) * special.expi(rest)
    x, delta = z.imag[series], z.real[series]
    result[series] = np.exp(-delta) * (_on_the_axis(x) + _series(delta, 1.0 / (1j * x)))
    return result


def _series(delta: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``sum_n delta^n / n! h_(n-1)(w)``, ``n = 1 .. SERIES_TERMS``, as a polynomial in ``w``
    (by Horner's rule) whose coefficient of ``w^(k+1)`` is
    ``(-1)^k sum_(n>k) delta^n / n! (n-1)! / (n-1-k)!``."""
    coefficients = [
        (-1) ** k
        * sum(delta**n * (math.perm(n - 1, k) / math.factorial(n))
              for n in range(k + 1, SERIES_TERMS + 1))
        for k in range(SERIES_TERMS)
    ]  # fmt: skip
    total = np.zeros_like(w)
    for coefficient in reversed(coefficients):
        total = (total + coefficient) * w
    return total


def _on_the_axis(x: np.ndarray) -> np.ndarray:
    """``exp(-j x) Ei(j x)`` for real ``x``."""
    si, ci = special.sici(np.abs(x))
    # cast, not np.asarray: a scalar x gives a numpy scalar, returned as such
    return cast(np.ndarray, np.exp(-1j * x) * (ci + 1j * np.sign(x) * (si + np.pi / 2)))


class UnsteadySidewash(Effect):
    """Sidewash at the tail that lags the sideslip as the wing-fuselage wake is convected aft.

    The indicial sidewash (seed eq. 1) is
    ``dsigma(t) = (dsigma/dbeta)_ss {1 - F / [lv/cw - 1 - V t / (2 cw)] - G exp(-H V t / cw)}``;
    through Duhamel's integral (eq. 3) the transfer to the tail is (eq. 14)
    ``sigma / beta = (dsigma/dbeta)_ss {1 - (2 F cw / V) s exp(-s T0) Ei(s T0)
    - G s / (s + H V / cw)}`` with ``T0 = 2 (lv - cw) / V``. It tends to the steady gradient
    as ``s -> 0`` and is not rational in ``s``.
    """

    name = "unsteady_sidewash"
    description = "Lagging sidewash at the vertical tail, seed eq. 1 (F, G, H; Ei term)."
    parameters = (
        Parameter("F", "1", 0.318, -5.0, 5.0, "Strength of the singular (wake-passage) term"),
        Parameter("G", "1", 3.04, -20.0, 20.0, "Strength of the exponential lag term"),
        Parameter("H", "1", 1.330, 1e-3, 50.0, "Decay rate of the exponential term, per cw/V"),
    )
    replaces = "sidewash"
    rational = False

    tail_fields = ("wing_chord",)

    def why_inapplicable(self, aircraft: Aircraft) -> str | None:
        reason = super().why_inapplicable(aircraft)
        if reason is None and not aircraft.sidewash_gradient:
            reason = "the aircraft's dsigma_dbeta is 0, so the term it makes unsteady is absent"
        if reason is None and not aircraft.lv > aircraft.wing_chord:
            reason = (
                f"lv={aircraft.lv} does not exceed wing_chord={aircraft.wing_chord}: the "
                "singular point T0 = 2 (lv - cw) / V of the indicial sidewash (seed eq. 1) "
                "would lie at or before t = 0"
            )
        return reason

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        a, s = aircraft, terms.s
        singular = (
            (2.0 * values["F"] * a.wing_chord / a.V)
            * s
            * shifted_exponential_integral(s, a.singular_time)
        )
        lag = values["G"] * s / (s + values["H"] * a.V / a.wing_chord)
        terms.sidewash = a.sidewash_gradient * (1.0 - singular - lag)

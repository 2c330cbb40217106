"""Unsteady sidewash at the vertical tail (seed eqs. 1, 3 and 14)."""

from collections.abc import Mapping

import numpy as np
from scipy import special

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import Effect, Parameter
from app.physics.terms import LateralTerms


def shifted_exponential_integral(s: np.ndarray, T0: Value) -> np.ndarray:
    """``exp(-s T0) Ei(s T0)``: the principal-value transform of ``1 / (T0 - t)``.

    Parameters
    ----------
    s : Laplace variable, rad/s
    T0 : time of the singular point, s (``T0 > 0``)

    Notes
    -----
    ``PV int_0^inf exp(-s t) / (T0 - t) dt = exp(-s T0) Ei(s T0)``. On the imaginary axis
    (``s = j omega``, real ``T0``) it uses ``Ei(j x) = Ci(|x|) + j sign(x) (Si(|x|) + pi/2)``
    through ``scipy.special.sici``, cheaper than complex ``expi``; elsewhere complex
    ``scipy.special.expi``, analytic away from the negative real axis (docs/model.md: the
    ``-exp1(-z)`` branch differs by ``j pi`` and is wrong here).
    """
    s = np.asarray(s)
    if np.isrealobj(T0) and not np.any(s.real):
        x = s.imag * T0
        si, ci = special.sici(np.abs(x))
        ei = ci + 1j * np.sign(x) * (si + np.pi / 2)
        return np.exp(-1j * x) * ei
    return np.exp(-s * T0) * special.expi(s * T0)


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

    needs_seed_tail = True

    def why_inapplicable(self, aircraft: Aircraft) -> str | None:
        reason = super().why_inapplicable(aircraft)
        if reason is None and aircraft.dsigma_dbeta == 0:
            reason = "the aircraft's dsigma_dbeta is 0, so the term it makes unsteady is absent"
        return reason

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        a, s = aircraft, terms.s
        singular = (
            (2.0 * values["F"] * a.wing_chord / a.V)
            * s
            * shifted_exponential_integral(s, a.singular_time)
        )
        lag = values["G"] * s / (s + values["H"] * a.V / a.wing_chord)
        terms.sidewash = a.dsigma_dbeta * (1.0 - singular - lag)

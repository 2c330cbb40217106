"""Derivatives with respect to the rate of sideslip: a quasi-steady lagging sidewash."""

from collections.abc import Mapping

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import Effect, Parameter
from app.physics.terms import LateralTerms


class SideslipRateDerivatives(Effect):
    """Side force and moments proportional to the rate of sideslip ``beta'``.

    A sidewash that lags the sideslip by a short time ``tau`` is, to first order in
    frequency, ``sigma = (dsigma/dbeta)_ss (beta - tau beta')``: the tail then sees a term in
    ``beta'``, the quasi-steady form of the seed's unsteady sidewash (eq. 1), as the
    ``Cm_alphadot`` of a lagging downwash [2]_.

    Parameters
    ----------
    Cy_betadot, Cl_betadot, Cn_betadot : float
        Derivatives with respect to ``beta' bw / 2V`` (dimensionless). Defaults 0.013, 0.0046
        and -0.039: the seed's tail terms with its exponential sidewash lag
        ``tau = G cw / (H V) = 0.054 s``, i.e. ``Cy_betadot = (Sv / Sw) Cy_beta_v
        (dsigma/dbeta)_ss tau 2V / bw``, ``Cl_betadot = (Zv / cw) Cy_betadot``,
        ``Cn_betadot = -(lv / cw) Cy_betadot`` (seed eqs. 5-6).

    Notes
    -----
    ``C_i = ... + C_i,betadot (beta' bw / 2V)`` for ``i = y, l, n``; in the frequency domain
    ``C_i,beta -> C_i,beta + C_i,betadot s bw / (2V)``. The model stays rational in ``s``.

    References
    ----------
    .. [1] Seed: "Model for Unsteadiness in Lateral Dynamics for Use in Parameter
       Estimation", J. Aircraft synoptic C80-122, eqs. 1, 5-6 and 11-13.
    .. [2] M. Tobak, "On the Use of the Indicial Function Concept in the Analysis of
       Unsteady Motions of Wings and Wing-Tail Combinations", NACA Report 1188, 1954.
    """

    name = "sideslip_rate_derivatives"
    description = "Side force and moments due to the rate of sideslip (quasi-steady sidewash lag)."
    parameters = (
        Parameter("Cy_betadot", "1", 0.013, -2.0, 2.0, "Side force per beta' bw / 2V"),
        Parameter("Cl_betadot", "1", 0.0046, -2.0, 2.0, "Rolling moment per beta' bw / 2V"),
        Parameter("Cn_betadot", "1", -0.039, -2.0, 2.0, "Yawing moment per beta' bw / 2V"),
    )

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        rate = terms.s * (aircraft.span / (2.0 * aircraft.V))  # beta' bw / 2V per beta
        for axis in ("Cy", "Cl", "Cn"):
            terms.add(f"{axis}_beta", values[f"{axis}_betadot"] * rate)

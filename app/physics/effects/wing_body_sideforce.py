"""Side force of the wing and fuselage in sideslip, neglected by the seed (eq. 11)."""

from collections.abc import Mapping

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import Effect, Parameter
from app.physics.terms import LateralTerms


class WingBodySideforce(Effect):
    """Side force of the wing-fuselage combination in sideslip.

    The seed's side-force equation (eq. 11) keeps only the vertical tail's sideslip term
    ``(Sv / Sw) (Cy)_v``; the fuselage and the wing (dihedral) also produce side force in
    sideslip. This effect adds their slope, a constant, so the model stays an ordinary 4x4
    state-space model.

    Parameters
    ----------
    Cy_beta_wf : float
        Wing-fuselage side-force slope, per rad. Default -0.4: the Navion's total
        ``Cy_beta`` of about -0.56 per rad [2]_ less the tail's
        ``(Sv / Sw) Cy_beta_v (1 - dsigma/dbeta) = -0.16`` per rad with the seed's numbers.

    Notes
    -----
    ``Cy = (Sv / Sw) (Cy)_v + Cy_beta_wf beta + Cy_r (r bw / 2V) + Cy_p (p bw / 2V)``, i.e.
    ``Cy_beta -> Cy_beta + Cy_beta_wf`` in seed eq. 7.

    References
    ----------
    .. [1] Seed: "Model for Unsteadiness in Lateral Dynamics for Use in Parameter
       Estimation", J. Aircraft synoptic C80-122, eqs. 7 and 11.
    .. [2] R. C. Nelson, *Flight Stability and Automatic Control*, 2nd ed., McGraw-Hill,
       1998, Appendix B (Navion lateral derivatives).
    """

    name = "wing_body_sideforce"
    description = "Side force of the wing and fuselage in sideslip (Cy_beta_wf), seed-neglected."
    parameters = (
        Parameter("Cy_beta_wf", "1/rad", -0.4, -3.0, 1.0, "Wing-fuselage side-force slope"),
    )

    whole_airframe_derivative = "Cy_beta"

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        terms.add("Cy_beta", values["Cy_beta_wf"])

"""Side force of the ailerons, absent from the seed's side-force equation (eq. 11)."""

from collections.abc import Mapping

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import Effect, Parameter
from app.physics.terms import LateralTerms


class AileronSideforce(Effect):
    """Side force from an aileron deflection.

    Deflected ailerons change the wing's spanwise load and its induced side force; the seed
    (eq. 11) has no control term in ``Cy``. The effect acts through the input only: it moves
    the transfer functions' zeros, never the modes (``changes_dynamics`` is False).

    Parameters
    ----------
    Cy_da : float
        Aileron side-force derivative, per rad. Default 0: the usual value for wing-mounted
        ailerons [2]_, and the neutral start of a fit.

    Notes
    -----
    ``Cy = ... + Cy_da delta_a``: the input column of seed eq. 7 gains
    ``(rho V Sw / 2m) Cy_da``.

    References
    ----------
    .. [1] Seed: "Model for Unsteadiness in Lateral Dynamics for Use in Parameter
       Estimation", J. Aircraft synoptic C80-122, eqs. 7 and 11.
    .. [2] R. C. Nelson, *Flight Stability and Automatic Control*, 2nd ed., McGraw-Hill,
       1998, Appendix B (Navion: ``Cy_da = 0``).
    """

    name = "aileron_sideforce"
    description = "Side force due to aileron deflection (Cy_da)."
    parameters = (Parameter("Cy_da", "1/rad", 0.0, -0.5, 0.5, "Aileron side-force derivative"),)
    changes_dynamics = False

    whole_airframe_derivative = "Cy_da"

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        terms.add("Cy_da", values["Cy_da"])

"""Roll-yaw inertia coupling through the product of inertia, absent from seed eqs. 8-9."""

from collections.abc import Mapping

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import Effect, Parameter
from app.physics.terms import LateralTerms


class InertiaCoupling(Effect):
    """The product of inertia ``Ixz`` that couples the roll and yaw equations.

    The seed's moment equations (eqs. 8-9) assume principal axes. With a product of inertia
    they read ``Ix p' - Ixz r' = L`` and ``Iz r' - Ixz p' = N``; the model solves them for
    ``p'`` and ``r'`` (primed derivatives, see :class:`app.physics.model.StateSpaceRows`).

    Parameters
    ----------
    Ixz : float
        Product of inertia ``int x z dm``, in the aircraft's unit system: slug ft^2 for an
        imperial aircraft, kg m^2 for an SI one (the unit follows ``Aircraft.units``; the
        default and bounds are numbers in that unit). Default -100: the stability-axis value
        ``(Ix - Iz) sin(2 alpha) / 2`` of the seed's inertias at ``alpha = 3 deg`` with a zero
        body-axis product [2]_. Bounds +-1000, inside ``sqrt(Ix Iz)`` (2038 slug ft^2 for the
        seed's Navion) so that the inertia tensor stays positive definite.

    Notes
    -----
    With ``D = 1 - Ixz^2 / (Ix Iz)``:
    ``p' = (L / Ix + (Ixz / Ix) N / Iz) / D``, ``r' = (N / Iz + (Ixz / Iz) L / Ix) / D``.

    References
    ----------
    .. [1] Seed: "Model for Unsteadiness in Lateral Dynamics for Use in Parameter
       Estimation", J. Aircraft synoptic C80-122, eqs. 8-9.
    .. [2] B. Etkin and L. D. Reid, *Dynamics of Flight: Stability and Control*, 3rd ed.,
       Wiley, 1996 (lateral equations of motion; transformation of the inertias between
       body and stability axes).
    """

    name = "inertia_coupling"
    description = "Product of inertia Ixz coupling roll and yaw (slug ft^2, kg m^2 in SI)."
    parameters = (
        Parameter("Ixz", "slug ft^2 (kg m^2 in SI)", -100.0, -1000.0, 1000.0, "Product of inertia"),
    )

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        terms.Ixz = terms.Ixz + values["Ixz"]

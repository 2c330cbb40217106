"""An unknown correction to the aircraft's product of inertia, which couples roll and yaw."""

from collections.abc import Mapping

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import Effect, Parameter
from app.physics.terms import LateralTerms


class InertiaCoupling(Effect):
    """A correction ``dIxz`` to the product of inertia the aircraft states.

    A known ``Ixz`` (weight and balance) is a mass property of the aircraft, not an effect:
    ``Aircraft.Ixz`` holds it, and the moment equations read ``Ix p' - Ixz r' = L`` and
    ``Iz r' - Ixz p' = N`` (docs/model.md). This effect is for an ``Ixz`` that is not known
    well: it adds ``dIxz`` to the aircraft's value, so a fit starts from the stated mass
    property and estimates the error in it.

    Parameters
    ----------
    dIxz : float
        Correction to the product of inertia ``int x z dm``, in the aircraft's unit system:
        slug ft^2 for an imperial aircraft, kg m^2 for an SI one (the default and bounds are
        numbers in that unit). Default 0: the aircraft's own value. Bounds +-1000: the
        magnitude of ``(Ix - Iz) sin(2 alpha) / 2`` for the seed's inertias at
        ``alpha = 20 deg``, inside ``sqrt(Ix Iz)`` (2038 slug ft^2 for the seed's Navion), so
        that the inertia tensor stays positive definite for light aircraft.

    Notes
    -----
    With ``I = Ixz + dIxz`` and ``D = 1 - I^2 / (Ix Iz)``:
    ``p' = (L / Ix + (I / Ix) N / Iz) / D``, ``r' = (N / Iz + (I / Iz) L / Ix) / D``.

    References
    ----------
    .. [1] Seed: "Model for Unsteadiness in Lateral Dynamics for Use in Parameter
       Estimation", J. Aircraft synoptic C80-122, eqs. 8-9.
    .. [2] B. Etkin and L. D. Reid, *Dynamics of Flight: Stability and Control*, 3rd ed.,
       Wiley, 1996 (lateral equations of motion; transformation of the inertias between
       body and stability axes).
    """

    name = "inertia_coupling"
    description = "Correction dIxz to the aircraft's product of inertia (slug ft^2, kg m^2 in SI)."
    parameters = (
        Parameter("dIxz", "slug ft^2 (kg m^2 in SI)", 0.0, -1000.0, 1000.0,
                  "Correction to the product of inertia"),
    )  # fmt: skip
    corrects_known = "Ixz"

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        terms.Ixz = terms.Ixz + values["dIxz"]

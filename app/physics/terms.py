"""The frequency-dependent terms from which the lateral system ``(s I - A(s)) x = B(s) u`` is
assembled (docs/model.md; seed eqs. 5-13).

The base aircraft fills them with its quasi-steady values; each effect (``app.physics.effects``)
then adds to or replaces some of them. Every term broadcasts against the Laplace variable
``s`` (shape ``(..., n)``), so that one assembly evaluates a whole batch of parameter sets.
"""

from dataclasses import dataclass, field

import numpy as np

from app.physics.aircraft import Aircraft, Value, nonzero
from app.physics.channels import INPUTS, OUTPUTS

FORCE_AXES = ("Cy", "Cl", "Cn")
MOTION_VARIABLES = ("beta", "p", "r", "da", "dr")
DERIVATIVE_SLOTS = tuple(f"{axis}_{var}" for axis in FORCE_AXES for var in MOTION_VARIABLES)
"""Names of the total non-dimensional derivatives, e.g. ``Cn_beta`` or ``Cl_dr``."""


@dataclass
class LateralTerms:
    """Non-dimensional derivatives and filters of one model at the frequencies ``s``.

    Attributes
    ----------
    s : Laplace variable, rad/s (complex)
    derivatives : total derivative per slot (``Cy_beta`` ... ``Cn_dr``), excluding the seed
        tail's sideslip contribution; per rad, rates non-dimensional by ``b / 2V``
    sidewash : ``sigma / beta`` at the tail, rad/rad (seed eq. 1; steady: ``dsigma_dbeta``);
        None without a described tail
    tail_sideforce : the tail's side-force slope ``(Cy)_v / alpha_v``, per rad (seed eq. 2;
        steady: ``Cy_beta_v``); None without a described tail
    steady_sidewash, steady_tail_sideforce : the two terms' values at ``s = 0`` (an effect
        replacing a term sets its own); a whole airframe's derivatives already hold the fin's
        steady force, so only the difference from these enters
    Ixz : product of inertia, slug ft^2 (kg m^2): the aircraft's, plus any effect's correction
    input_filter : per input ``delta_a, delta_r``: multiplies the measured input (actuator,
        delay), dimensionless
    output_filter : per output ``beta, p, r, phi, ay``: multiplies the measured response
        (sensors), dimensionless
    """

    s: np.ndarray
    derivatives: dict[str, Value]
    sidewash: Value
    tail_sideforce: Value
    steady_sidewash: Value
    steady_tail_sideforce: Value
    Ixz: Value = 0.0
    input_filter: list[Value] = field(default_factory=lambda: [1.0] * len(INPUTS))
    output_filter: list[Value] = field(default_factory=lambda: [1.0] * len(OUTPUTS))

    @classmethod
    def quasi_steady(cls, aircraft: Aircraft, s: np.ndarray) -> "LateralTerms":
        """The aircraft's constant derivatives (seed eqs. 11-13 in the seed form)."""
        a = aircraft
        derivatives: dict[str, Value] = {slot: getattr(a, slot) for slot in DERIVATIVE_SLOTS}
        sidewash = a.sidewash_gradient if a.has_fin else None
        return cls(
            s=s,
            derivatives=derivatives,
            sidewash=sidewash,
            tail_sideforce=a.Cy_beta_v,
            steady_sidewash=sidewash,
            steady_tail_sideforce=a.Cy_beta_v,
            Ixz=a.Ixz,
        )

    def add(self, slot: str, value: Value) -> None:
        """Add ``value`` to the derivative ``slot`` (e.g. ``"Cn_beta"``)."""
        self.derivatives[slot] = self.derivatives[slot] + value

    def total_derivatives(self, aircraft: Aircraft) -> dict[str, Value]:
        """All derivatives about the CG, with the seed tail's sideslip terms added.

        The derivatives given about a moment reference point ``(x_m, z_m)`` ahead of and below
        the CG are moved to it: ``Cl += -(z_m / b) Cy``, ``Cn += (x_m / b) Cy``. The seed's
        tail (seed eqs. 4-6): ``(Cy)_v / beta = tail_sideforce * (1 - sidewash)`` enters ``Cy``
        scaled by ``Sv / Sw``, ``Cn`` by ``-Sv lv / (Sw l_ref)`` and ``Cl`` by
        ``+Sv Zv / (Sw l_ref)``, with ``l_ref`` the tail-moment reference length (``cw`` as
        printed in the seed); its arms are from the CG. A whole airframe's fin (docs/model.md
        (F1)) enters the same way with ``l_ref = b``, but only as the difference of
        ``(Cy)_v / beta`` from its steady value: its steady share is in the derivatives.
        """
        a = aircraft
        total = dict(self.derivatives)
        if nonzero(a.moment_reference_x) or nonzero(a.moment_reference_z):
            for var in MOTION_VARIABLES:
                cy = total[f"Cy_{var}"]
                total[f"Cl_{var}"] = total[f"Cl_{var}"] - a.moment_reference_z / a.span * cy
                total[f"Cn_{var}"] = total[f"Cn_{var}"] + a.moment_reference_x / a.span * cy
        tail = self.tail_force(a) if a.has_fin else 0.0
        if nonzero(tail):
            area_ratio = a.tail_area / a.wing_area
            l_ref = a.tail_reference_length
            total["Cy_beta"] = total["Cy_beta"] + area_ratio * tail
            total["Cl_beta"] = total["Cl_beta"] + area_ratio * a.Zv / l_ref * tail
            total["Cn_beta"] = total["Cn_beta"] - area_ratio * a.lv / l_ref * tail
        return total

    def tail_force(self, aircraft: Aircraft) -> Value:
        """The tail's side force per rad of sideslip that the derivatives do not hold, per rad
        on ``Sv``: ``Hy (1 - Hs)`` (seed eq. 4) for the seed's tail; for a whole airframe's fin
        ``Hy (1 - Hs) - Hy(0) (1 - Hs(0))`` (docs/model.md (F1)), 0 without unsteady terms."""
        force = self.tail_sideforce * (1.0 - self.sidewash)
        if aircraft.has_seed_tail:
            return force
        return force - self.steady_tail_sideforce * (1.0 - self.steady_sidewash)

"""The aircraft and flight condition of the seed's lateral model (seed Table 1 and text).

Every number is held in one consistent unit system: imperial (slug, ft, s: the seed's) or SI
(kg, m, s). The equations are dimensionally homogeneous, so only the gravitational
acceleration depends on the system chosen.
"""

from dataclasses import dataclass, fields, replace
from typing import Any, Literal

GRAVITY = {"imperial": 32.174, "si": 9.80665}  # ft/s^2, m/s^2
"""Standard gravitational acceleration per unit system."""

# A number in the compute core: a float for one model, or a complex array that broadcasts
# against the frequency axis, for batched evaluation (complex-step Jacobians, parameter sweeps).
Value = Any

DERIVATIVES = (
    "Cy_r", "Cy_p", "Cl_r", "Cl_p", "Cl_da", "Cn_r", "Cn_p", "Cn_da",
    "Cl_beta_wf", "Cn_beta_wf", "Cy_beta_v", "dsigma_dbeta",
)  # fmt: skip
"""The aerodynamic derivatives of seed eqs. 11-13 and the steady tail terms, per rad."""


@dataclass(frozen=True)
class Aircraft:
    """Mass, geometry, flight condition and aerodynamic derivatives (seed Table 1).

    Attributes
    ----------
    mass : slug (kg in SI)
    Ix, Iz : roll and yaw moments of inertia, slug ft^2 (kg m^2)
    span, wing_chord, tail_chord : wing span ``bw``, wing mean chord ``cw``, tail mean chord
        ``cv``, ft (m)
    wing_area, tail_area : ``Sw``, ``Sv``, ft^2 (m^2)
    lv, Zv : tail quarter-chord point behind and above the centre of gravity, ft (m)
    V : true airspeed, ft/s (m/s); rho : air density, slug/ft^3 (kg/m^3)
    Cy_r ... Cn_da : rate and control derivatives of seed eqs. 11-13, per rad
    Cl_beta_wf, Cn_beta_wf : wing-fuselage sideslip derivatives, per rad
    Cy_beta_v : steady tail side-force slope ``(Cy_beta)_ss,v``, per rad (seed eq. 2)
    dsigma_dbeta : steady sidewash gradient ``(dsigma/dbeta)_ss``, rad/rad (seed eq. 1)
    units : ``"imperial"`` or ``"si"``; fixes the gravitational acceleration
    tail_moment_reference : reference length of the tail moments, seed eqs. 5-6: the printed
        ``"mean_chord"`` ``cw`` (default, see MODEL.md) or ``"span"`` ``bw``
    """

    mass: Value
    Ix: Value
    Iz: Value
    span: Value
    wing_chord: Value
    tail_chord: Value
    wing_area: Value
    tail_area: Value
    lv: Value
    Zv: Value
    V: Value
    rho: Value
    Cy_r: Value
    Cy_p: Value
    Cl_r: Value
    Cl_p: Value
    Cl_da: Value
    Cn_r: Value
    Cn_p: Value
    Cn_da: Value
    Cl_beta_wf: Value
    Cn_beta_wf: Value
    Cy_beta_v: Value
    dsigma_dbeta: Value
    units: Literal["imperial", "si"] = "imperial"
    tail_moment_reference: Literal["mean_chord", "span"] = "mean_chord"

    @property
    def gravity(self) -> float:
        """Gravitational acceleration, ft/s^2 (m/s^2 in SI)."""
        return GRAVITY[self.units]

    @property
    def singular_time(self) -> Value:
        """``T0 = 2 (lv - cw) / V``, s: where the seed's indicial sidewash (eq. 1) is singular."""
        return 2.0 * (self.lv - self.wing_chord) / self.V

    @property
    def tail_reference_length(self) -> Value:
        """Reference length of the tail moments (seed eqs. 5-6), ft (m)."""
        return self.wing_chord if self.tail_moment_reference == "mean_chord" else self.span

    def with_values(self, **values: Value) -> "Aircraft":
        """A copy with some fields replaced (values may be arrays, for batched evaluation)."""
        return replace(self, **values)


NUMERIC_FIELDS = tuple(
    f.name for f in fields(Aircraft) if f.name not in ("units", "tail_moment_reference")
)
"""Names of the aircraft's numeric fields, in declaration order."""

NAVION = Aircraft(
    mass=91.55, Ix=1284.08, Iz=3234.72, span=33.38, wing_chord=5.7, tail_chord=3.1,
    wing_area=184.0, tail_area=12.5, lv=17.13, Zv=2.0, V=240.0, rho=0.00205,
    Cy_r=5.24, Cy_p=4.7, Cl_r=0.11, Cl_p=-0.49, Cl_da=0.154,
    Cn_r=-0.09, Cn_p=-0.04, Cn_da=-0.004,
    Cl_beta_wf=-0.029, Cn_beta_wf=-0.229, Cy_beta_v=-2.08, dsigma_dbeta=-0.1177,
)  # fmt: skip
"""The seed's Navion-like light aircraft (Table 1 and text; reading fixed in MODEL.md)."""

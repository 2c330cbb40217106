"""The aircraft and its trim: mass properties, flight condition and aerodynamic derivatives.

Two forms describe the aerodynamics (``docs/model.md``, "The two forms of the aircraft"):

- **whole airframe** (``tail="none"``): the total derivatives ``Cy_beta`` ... ``Cn_dr`` as
  wind-tunnel tables, DATCOM, CFD or JSBSim give them, optionally with the vertical fin's
  description (:data:`FIN_FIELDS`), whose steady share is already inside the derivatives and
  on which the seed's unsteady tail effects act as the difference from that steady share;
- **seed split** (``tail="seed"``): the seed's wing-fuselage derivatives plus a vertical tail
  whose sideslip side force and sidewash are modelled separately (seed Table 1, eqs. 5-6).

Every number is held in one consistent unit system: imperial (slug, ft, s: the seed's) or SI
(kg, m, s). The equations are dimensionally homogeneous, so only the gravitational
acceleration depends on the system chosen.
"""

from dataclasses import dataclass, fields, replace
from typing import Any, Literal

import numpy as np

GRAVITY = {"imperial": 32.174, "si": 9.80665}  # ft/s^2, m/s^2
"""Standard gravitational acceleration per unit system."""

# A number in the compute core: a float for one model, or a complex array that broadcasts
# against the frequency axis, for batched evaluation (complex-step Jacobians, parameter sweeps).
Value = Any


def nonzero(value: Value) -> bool:
    """Whether a number, or any element of an array, is non-zero (a plain float without numpy's
    overhead: the assembly asks this at every Newton step of the modes)."""
    return bool(value) if isinstance(value, float | int) else bool(np.any(value))


RUDDER_DERIVATIVES = ("Cy_dr", "Cl_dr", "Cn_dr")
"""Control derivatives of the rudder, per rad."""

CONTROL_DERIVATIVES = {"delta_a": ("Cy_da", "Cl_da", "Cn_da"), "delta_r": RUDDER_DERIVATIVES}
"""Each input's control derivatives, per rad: the model responds to an input through them."""

WHOLE_AIRFRAME_DERIVATIVES = (
    "Cy_beta", "Cy_p", "Cy_r", "Cl_beta", "Cl_p", "Cl_r", "Cn_beta", "Cn_p", "Cn_r",
    "Cy_da", "Cl_da", "Cn_da", *RUDDER_DERIVATIVES,
)  # fmt: skip
"""The derivatives of the whole-airframe form, per rad (rates non-dimensional by ``b / 2V``)."""

SEED_DERIVATIVES = (
    "Cy_r", "Cy_p", "Cl_r", "Cl_p", "Cl_da", "Cn_r", "Cn_p", "Cn_da",
    "Cl_beta_wf", "Cn_beta_wf", "Cy_beta_v", "dsigma_dbeta", *RUDDER_DERIVATIVES,
)  # fmt: skip
"""The derivatives of the seed form (seed eqs. 11-13 and the steady tail terms), per rad; the
seed's aircraft has no side force in sideslip or aileron apart from the tail's (the catalog's
``wing_body_sideforce`` and ``aileron_sideforce`` add them)."""

SEED_NAMES = {"Cl_beta_wf": "Cl_beta", "Cn_beta_wf": "Cn_beta"}
"""The seed's names of the airframe's sideslip moments: without the tail they are the
wing-fuselage ``(Cl_beta)_wF``, ``(Cn_beta)_wF``."""

TAIL_FIELDS = ("wing_chord", "tail_chord", "tail_area", "lv", "Zv", "Cy_beta_v", "dsigma_dbeta")
"""The vertical tail's data: all required in the seed form; in the whole-airframe form the fin's
optional description (None where not given)."""

FIN_FIELDS = ("tail_area", "lv", "Zv", "Cy_beta_v")
"""The fin data every unsteady tail term needs: its area, its arms behind and above the CG and
its side-force slope; the side-force build-up also needs ``tail_chord``, the sidewash
``wing_chord`` and a non-zero ``dsigma_dbeta``."""


@dataclass(frozen=True)
class Aircraft:
    """Mass, geometry, trim and aerodynamic derivatives of one aircraft.

    Derivatives are about the centre of gravity (or about the moment reference point, when its
    offset from the CG is given), in body axes at the trim; per rad, rates non-dimensional by
    ``span / 2V``. Forces and moments: ``Y = qbar S Cy``, ``L = qbar S b Cl``,
    ``N = qbar S b Cn``, ``qbar = rho V^2 / 2``.

    Attributes
    ----------
    mass : slug (kg in SI)
    Ix, Iz : roll and yaw moments of inertia, slug ft^2 (kg m^2)
    Ixz : product of inertia ``int x z dm`` in body axes, slug ft^2 (kg m^2); it enters as
        ``Ix p' - Ixz r' = L`` and ``Iz r' - Ixz p' = N``
    span, wing_area : ``b`` ft (m) and ``S`` ft^2 (m^2)
    V : true airspeed, ft/s (m/s); rho : air density, slug/ft^3 (kg/m^3)
    alpha0, theta0 : trim angle of attack and pitch attitude, rad (0: the seed's stability axes)
    Cy_beta ... Cn_dr : derivatives (:data:`WHOLE_AIRFRAME_DERIVATIVES`); in the seed form the
        sideslip ones exclude the vertical tail (``Cl_beta`` is the seed's ``(Cl_beta)_wF``)
    sensor_x, sensor_z : position of the lateral accelerometer ahead of and below the CG,
        ft (m), body axes
    moment_reference_x, moment_reference_z : position of the moment reference point of the
        derivatives ahead of and below the CG, ft (m); 0 when they are about the CG
    tail : ``"seed"`` (the seed's vertical-tail split) or ``"none"`` (whole airframe)
    wing_chord, tail_chord : ``cw``, ``cv``, ft (m)
    tail_area : ``Sv``, ft^2 (m^2); lv, Zv : the tail's (fin's) aerodynamic centre behind and
        above the CG, ft (m)
    Cy_beta_v : steady tail side-force slope ``(Cy_beta)_ss,v``, per rad (seed eq. 2), on the
        tail area ``Sv``
    dsigma_dbeta : steady sidewash gradient ``(dsigma/dbeta)_ss``, rad/rad (seed eq. 1)
        (required in the seed form; optional fin description in the whole-airframe form)
    units : ``"imperial"`` or ``"si"``; fixes the gravitational acceleration
    tail_moment_reference : reference length of the seed tail's moments, seed eqs. 5-6: the
        printed ``"mean_chord"`` ``cw`` (default, see docs/model.md) or ``"span"`` ``b``; a
        whole airframe's fin always uses the span, its derivatives' reference
    """

    mass: Value
    Ix: Value
    Iz: Value
    span: Value
    wing_area: Value
    V: Value
    rho: Value
    Cy_p: Value
    Cy_r: Value
    Cl_p: Value
    Cl_r: Value
    Cn_p: Value
    Cn_r: Value
    Cl_da: Value
    Cn_da: Value
    Cy_beta: Value = 0.0
    Cl_beta: Value = 0.0
    Cn_beta: Value = 0.0
    Cy_da: Value = 0.0
    Cy_dr: Value = 0.0
    Cl_dr: Value = 0.0
    Cn_dr: Value = 0.0
    Ixz: Value = 0.0
    alpha0: Value = 0.0
    theta0: Value = 0.0
    sensor_x: Value = 0.0
    sensor_z: Value = 0.0
    moment_reference_x: Value = 0.0
    moment_reference_z: Value = 0.0
    tail: Literal["seed", "none"] = "none"
    wing_chord: Value = None
    tail_chord: Value = None
    tail_area: Value = None
    lv: Value = None
    Zv: Value = None
    Cy_beta_v: Value = None
    dsigma_dbeta: Value = None
    units: Literal["imperial", "si"] = "imperial"
    tail_moment_reference: Literal["mean_chord", "span"] = "mean_chord"

    def __post_init__(self) -> None:
        missing = [name for name in TAIL_FIELDS if getattr(self, name) is None]
        if self.tail == "seed" and missing:
            raise ValueError(f"the seed's tail split needs {missing}")

    @classmethod
    def from_seed(cls, **values: Any) -> "Aircraft":
        """An aircraft in the seed form from the seed's names (``Cl_beta_wf``, ``Cn_beta_wf``
        and the tail's data, as in seed Table 1)."""
        return cls(tail="seed", **{SEED_NAMES.get(k, k): v for k, v in values.items()})

    @property
    def has_seed_tail(self) -> bool:
        """Whether the aircraft is in the seed form (a separately modelled vertical tail)."""
        return self.tail == "seed"

    @property
    def has_fin(self) -> bool:
        """Whether the vertical tail is described (:data:`FIN_FIELDS`): always in the seed form;
        in the whole-airframe form when its fin is given."""
        return not self.fin_missing(FIN_FIELDS)

    def fin_missing(self, names: tuple[str, ...]) -> list[str]:
        """Which of the fin fields ``names`` the aircraft does not give."""
        return [name for name in names if getattr(self, name) is None]

    @property
    def derivative_names(self) -> tuple[str, ...]:
        """The derivatives a fit may free: the seed form's or the whole airframe's."""
        return SEED_DERIVATIVES if self.has_seed_tail else WHOLE_AIRFRAME_DERIVATIVES

    @property
    def controlled_inputs(self) -> tuple[str, ...]:
        """The inputs with a non-zero control derivative (:data:`CONTROL_DERIVATIVES`): those
        the model responds to."""
        return tuple(
            name
            for name, derivatives in CONTROL_DERIVATIVES.items()
            if any(nonzero(getattr(self, d)) for d in derivatives)
        )

    def derivative(self, name: str) -> Value:
        """The value of the derivative ``name`` (a seed name such as ``Cl_beta_wf`` too)."""
        return getattr(self, SEED_NAMES.get(name, name))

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
        """Reference length of the tail moments (seed eqs. 5-6), ft (m): the seed form's choice;
        the span for a whole airframe's fin (the reference of its derivatives)."""
        if self.has_seed_tail and self.tail_moment_reference == "mean_chord":
            return self.wing_chord
        return self.span

    @property
    def sidewash_gradient(self) -> Value:
        """``(dsigma/dbeta)_ss``, rad/rad: 0 for a fin whose sidewash is not given."""
        return 0.0 if self.dsigma_dbeta is None else self.dsigma_dbeta

    def with_values(self, **values: Value) -> "Aircraft":
        """A copy with some fields or derivatives replaced (values may be arrays, for batched
        evaluation); the seed's names (``Cn_beta_wf``) are accepted."""
        return replace(self, **{SEED_NAMES.get(k, k): v for k, v in values.items()})


NUMERIC_FIELDS = tuple(
    f.name for f in fields(Aircraft) if f.name not in ("tail", "units", "tail_moment_reference")
)
"""Names of the aircraft's numeric fields, in declaration order."""

NAVION = Aircraft(
    mass=91.55, Ix=1284.08, Iz=3234.72, span=33.38, wing_area=184.0, V=240.0, rho=0.00205,
    Cy_r=5.24, Cy_p=4.7, Cl_r=0.11, Cl_p=-0.49, Cl_da=0.154,
    Cn_r=-0.09, Cn_p=-0.04, Cn_da=-0.004, Cl_beta=-0.029, Cn_beta=-0.229,
    tail="seed", wing_chord=5.7, tail_chord=3.1, tail_area=12.5, lv=17.13, Zv=2.0,
    Cy_beta_v=-2.08, dsigma_dbeta=-0.1177,
)  # fmt: skip
"""The seed's Navion-like light aircraft (Table 1 and text; reading fixed in docs/model.md);
no rudder data: its rudder derivatives are 0."""

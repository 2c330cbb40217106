"""The aircraft of a request: a preset, optionally with some fields overridden.

After validation every numeric field holds a value (the preset's, converted to the request's
units, unless given), so a validated ``AircraftSpec`` is also the fully resolved aircraft that
responses echo back.
"""

import math
from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    Strict,
    field_validator,
    model_validator,
)  # fmt: skip

from app.physics.aircraft import RUDDER_DERIVATIVES, SEED_NAMES, TAIL_FIELDS, Aircraft
from app.physics.fin import RAYMER_ENDPLATE_FACTOR, FinShare, helmbold_lift_slope
from app.schemas.errors import invalid
from app.schemas.presets import (
    DESCRIPTIONS,
    PRESETS,
    STATED_MASS_PROPERTIES,
    inputs_with_data,
    preset_values,
)

Real = Annotated[float, Strict()]
"""A number: an integer or a float, not a boolean (``true`` is no frequency)."""
Integer = Annotated[int, Strict()]
"""A whole number given as one (``3``, not ``3.0``, ``"3"`` or ``true``)."""
Positive = Annotated[Real, Field(gt=0, allow_inf_nan=False)]
"""A strictly positive finite number."""
Finite = Annotated[Real, Field(allow_inf_nan=False)]
"""A finite number."""
MAX_TRIM_ANGLE = 1.0471975511965976  # rad: 60 deg


Angle = Annotated[Real, Field(ge=-MAX_TRIM_ANGLE, le=MAX_TRIM_ANGLE, allow_inf_nan=False)]
"""A trim angle, rad, within +-60 deg (where small perturbations about a trim still make sense
and ``tan(theta0)`` stays moderate)."""
Length = Annotated[Real, Field(ge=-1e4, le=1e4, allow_inf_nan=False)]
"""A signed offset from the CG, ft (m)."""

SEED_ONLY_FIELDS = ("Cl_beta_wf", "Cn_beta_wf")
"""Fields of the seed form only."""
SEED_FORM_FIELDS = (*TAIL_FIELDS, *SEED_ONLY_FIELDS)
"""Fields the seed form requires (the tail's are optional in the whole-airframe form)."""
WHOLE_AIRFRAME_FIELDS = ("Cy_beta", "Cl_beta", "Cn_beta", "Cy_da")
"""Fields of the whole-airframe form only."""
FIN_GEOMETRY_FIELDS = ("tail_span", "tail_sweep")
"""Whole-airframe form: the fin's geometry from which ``Cy_beta_v`` is estimated when not given."""
ZERO_BY_DEFAULT = (
    "Ixz", "alpha0", "theta0", "sensor_x", "sensor_z", "moment_reference_x",
    "moment_reference_z", *RUDDER_DERIVATIVES,
)  # fmt: skip
"""Fields that are 0 when neither the request nor a preset gives them (the seed's values)."""
UNKNOWN_WHEN_UNSTATED = ("Ixz",)
"""Mass properties that are unknown, not known to be 0, when neither the request nor its preset
states them (:data:`~app.schemas.presets.STATED_MASS_PROPERTIES`): the diagnosis tries their
corrections (docs/diagnosis.md D5)."""


class AircraftSpec(BaseModel):
    """Mass properties, geometry, trim and aerodynamic derivatives of an aircraft, in one of two
    forms (docs/model.md): the whole airframe's derivatives (``tail: "none"``), or the seed's
    split into wing-fuselage and vertical tail (``tail: "seed"``, seed Table 1). Derivatives are
    about the CG in body axes at the trim, per rad, rates non-dimensional by ``b / 2V``. Units:
    imperial (slug, ft, s; the seed's) or SI (kg, m, s), as ``units`` says; angles in rad.
    Fields left out take the preset's value, converted to ``units``."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"preset": "navion"},
                {"preset": "navion", "V": 200.0, "Cn_r": -0.12, "Ixz": -40.0},
                {"preset": "navion", "units": "si", "tail_moment_reference": "span"},
                {
                    "preset": None,
                    "tail": "none",
                    "mass": 80.0,
                    "Ix": 1050.0,
                    "Iz": 2300.0,
                    "Ixz": 60.0,
                    "span": 35.0,
                    "wing_area": 170.0,
                    "V": 190.0,
                    "rho": 0.0021,
                    "alpha0": 0.06,
                    "theta0": 0.06,
                    "Cy_beta": -0.39,
                    "Cy_p": -0.04,
                    "Cy_r": 0.24,
                    "Cl_beta": -0.09,
                    "Cl_p": -0.47,
                    "Cl_r": 0.1,
                    "Cn_beta": 0.07,
                    "Cn_p": -0.03,
                    "Cn_r": -0.1,
                    "Cy_da": 0.0,
                    "Cl_da": 0.18,
                    "Cn_da": -0.01,
                    "Cy_dr": 0.19,
                    "Cl_dr": 0.01,
                    "Cn_dr": -0.07,
                },
            ]
        },
    )

    preset: str | None = Field(
        "navion",
        description="Preset that fills the fields left out (GET /v1/presets lists them); null: "
        "every field of the form must be given (those that default to 0 excepted).",
    )
    tail: Literal["seed", "none"] | None = Field(
        None,
        description="The form of the aerodynamic data: 'none', whole-airframe derivatives "
        "(Cy_beta, Cl_beta, Cn_beta, ...); 'seed', the seed's wing-fuselage derivatives plus a "
        "separately modelled vertical tail (tail_area, lv, Zv, Cy_beta_v, dsigma_dbeta), which "
        "the seed's unsteady tail effects need. Default: the preset's form ('none' without a "
        "preset).",
    )
    units: Literal["imperial", "si"] = Field(
        "imperial", description="Unit system of every dimensional field: slug-ft-s or kg-m-s."
    )
    tail_moment_reference: Literal["mean_chord", "span"] = Field(
        "mean_chord",
        description="Seed form: reference length of the tail's yaw and roll moments (seed "
        "eqs. 5-6): the printed wing mean chord cw (default) or the span b (see README). A "
        "whole airframe's fin always uses the span, the reference of its derivatives.",
    )
    mass: Positive | None = Field(None, description="Mass m, slug (kg).")
    Ix: Positive | None = Field(None, description="Roll moment of inertia Ix, slug ft^2 (kg m^2).")
    Iz: Positive | None = Field(None, description="Yaw moment of inertia Iz, slug ft^2 (kg m^2).")
    Ixz: Finite | None = Field(
        None,
        description="Product of inertia Ixz = +integral of x z dm in body axes, slug ft^2 "
        "(kg m^2), so that Ix p' - Ixz r' = L and Iz r' - Ixz p' = N (JSBSim's "
        "inertia/ixz is the opposite sign); |Ixz| < sqrt(Ix Iz). Default 0.",
    )
    span: Positive | None = Field(None, description="Wing span b, ft (m).")
    wing_area: Positive | None = Field(None, description="Wing area S, ft^2 (m^2).")
    V: Positive | None = Field(None, description="True airspeed V, ft/s (m/s).")
    rho: Positive | None = Field(None, description="Air density rho, slug/ft^3 (kg/m^3).")
    alpha0: Angle | None = Field(
        None, description="Trim angle of attack, rad (body x axis to the velocity). Default 0."
    )
    theta0: Angle | None = Field(None, description="Trim pitch attitude, rad. Default 0.")
    Cy_beta: Finite | None = Field(
        None, description="Whole airframe: side force due to sideslip, per rad."
    )
    Cy_r: Finite | None = Field(None, description="Side force due to yaw rate r b/2V, per rad.")
    Cy_p: Finite | None = Field(None, description="Side force due to roll rate p b/2V, per rad.")
    Cl_beta: Finite | None = Field(
        None, description="Whole airframe: rolling moment due to sideslip (dihedral), per rad."
    )
    Cl_r: Finite | None = Field(None, description="Rolling moment due to yaw rate, per rad.")
    Cl_p: Finite | None = Field(None, description="Roll damping, per rad.")
    Cn_beta: Finite | None = Field(
        None, description="Whole airframe: yawing moment due to sideslip, per rad."
    )
    Cn_r: Finite | None = Field(None, description="Yaw damping, per rad.")
    Cn_p: Finite | None = Field(None, description="Yawing moment due to roll rate, per rad.")
    Cy_da: Finite | None = Field(
        None, description="Whole airframe: side force due to aileron, per rad."
    )
    Cl_da: Finite | None = Field(None, description="Rolling moment due to aileron, per rad.")
    Cn_da: Finite | None = Field(None, description="Yawing moment due to aileron, per rad.")
    Cy_dr: Finite | None = Field(
        None, description="Side force due to rudder, per rad. Default 0 (no rudder data)."
    )
    Cl_dr: Finite | None = Field(
        None, description="Rolling moment due to rudder, per rad. Default 0 (no rudder data)."
    )
    Cn_dr: Finite | None = Field(
        None, description="Yawing moment due to rudder, per rad. Default 0 (no rudder data)."
    )
    sensor_x: Length | None = Field(
        None, description="Lateral accelerometer ahead of the CG, ft (m), body x. Default 0."
    )
    sensor_z: Length | None = Field(
        None, description="Lateral accelerometer below the CG, ft (m), body z. Default 0."
    )
    moment_reference_x: Length | None = Field(
        None,
        description="Moment reference point of the derivatives ahead of the CG, ft (m); the "
        "service moves the moments to the CG. Default 0 (derivatives about the CG).",
    )
    moment_reference_z: Length | None = Field(
        None, description="Moment reference point below the CG, ft (m). Default 0."
    )
    wing_chord: Positive | None = Field(
        None,
        description="Wing mean chord cw, ft (m): seed form; whole airframe, optional (the "
        "unsteady sidewash needs it).",
    )
    tail_chord: Positive | None = Field(
        None,
        description="Vertical-tail (fin) mean chord cv, ft (m): seed form; whole airframe, "
        "optional (the unsteady tail side force needs it).",
    )
    tail_area: Positive | None = Field(
        None,
        description="Vertical-tail (fin) area Sv, ft^2 (m^2): seed form; whole airframe, part "
        "of the optional fin (tail_area, lv, Zv, Cy_beta_v) on which the unsteady tail acts.",
    )
    lv: Positive | None = Field(
        None,
        description="Tail arm: the fin's aerodynamic centre (quarter-chord point) behind the "
        "centre of gravity, ft (m); the unsteady sidewash needs lv > wing_chord.",
    )
    Zv: Positive | None = Field(
        None,
        description="Height of the fin's aerodynamic centre (centre of pressure) above the "
        "centre of gravity, ft (m).",
    )
    Cl_beta_wf: Finite | None = Field(
        None,
        description="Seed form: wing-fuselage rolling moment due to sideslip (Cl_beta)_wF, "
        "per rad.",
    )
    Cn_beta_wf: Finite | None = Field(
        None,
        description="Seed form: wing-fuselage yawing moment due to sideslip (Cn_beta)_wF, per rad.",
    )
    Cy_beta_v: Finite | None = Field(
        None,
        description="The fin's steady side-force slope (Cy_beta)_ss,v, per rad of its angle of "
        "attack, on the fin area Sv (seed eq. 2; negative). Whole airframe: when not given but "
        "tail_span is, estimated by Helmbold's formula (docs/model.md (F3)) and said so.",
    )
    dsigma_dbeta: Finite | None = Field(
        None,
        description="Steady sidewash gradient at the fin (dsigma/dbeta)_ss, rad/rad (seed "
        "eq. 1). Whole airframe with a fin: default 0 (no sidewash: the fin sees the "
        "sideslip; the steady derivatives hold whatever sidewash there is, and only the "
        "unsteady sidewash needs a non-zero gradient), stated in the answer.",
    )
    tail_span: Positive | None = Field(
        None,
        description="Whole airframe: the fin's height b_v from its root, ft (m); with tail_area "
        "it gives Cy_beta_v's estimate when Cy_beta_v is not given.",
    )
    tail_sweep: Angle | None = Field(
        None,
        description="Whole airframe: sweep of the fin's half-chord line, rad, for the "
        "Cy_beta_v estimate. Default 0.",
    )
    _assumed: dict[str, str] = PrivateAttr(default_factory=dict)
    _unstated: tuple[str, ...] = PrivateAttr(default=())

    @field_validator("preset")
    @classmethod
    def _known_preset(cls, preset: str | None) -> str | None:
        if preset is not None and preset not in PRESETS:
            raise ValueError(f"unknown preset {preset!r}; expected one of {sorted(PRESETS)}")
        return preset

    @model_validator(mode="after")
    def _resolve(self) -> "AircraftSpec":
        """Fill the fields left out from the preset, then check what involves two fields."""
        preset_form = None if self.preset is None else PRESETS[self.preset].tail
        if self.tail is None:
            self.tail = preset_form or "none"
        if preset_form is not None and preset_form != self.tail:
            raise invalid("AircraftSpec", [(("tail",), self._other_form(), self.tail)])
        own, other = (
            (SEED_FORM_FIELDS, (*WHOLE_AIRFRAME_FIELDS, *FIN_GEOMETRY_FIELDS))
            if self.tail == "seed"
            else (WHOLE_AIRFRAME_FIELDS, SEED_ONLY_FIELDS)
        )
        foreign = [name for name in other if getattr(self, name) is not None]
        if foreign:
            message = f"not a field of the tail={self.tail!r} form (docs/model.md)"
            raise invalid("AircraftSpec", [((n,), message, getattr(self, n)) for n in foreign])
        stated = {} if self.preset is None else STATED_MASS_PROPERTIES[self.preset]
        self._unstated = tuple(
            n for n in UNKNOWN_WHEN_UNSTATED if getattr(self, n) is None and n not in stated
        )
        if self.preset is not None:
            for name, value in preset_values(self.preset, self.units).items():
                if getattr(self, name) is None:
                    setattr(self, name, value)
        for name in ZERO_BY_DEFAULT:
            if getattr(self, name) is None:
                setattr(self, name, 0.0)
        missing = [n for n in (*COMMON_FIELDS, *own) if getattr(self, n) is None]
        if missing:
            message = "required when preset is null (no preset fills it)"
            raise invalid("AircraftSpec", [((name,), message, None) for name in missing])
        if self.tail == "none":
            self._resolve_fin()
        self._check_pairs()
        self._check_scales()
        return self

    def _check_scales(self) -> None:
        """Raise when a scale of the equations of motion leaves double precision: the dynamic
        pressure's moment ``rho V^2 S b / 2`` over ``Ix`` and ``Iz`` (1/s^2), ``rho V S / 2m``
        (1/s), ``b / 2V`` (s), ``g / V`` (1/s) and ``Ixz^2 / (Ix Iz)`` (docs/model.md
        (E2)-(E3)). A speed of 1e155 ft/s squares past 1.8e308, which was a 500 wherever the
        model was evaluated."""
        a = self.to_aircraft()
        scales: tuple[float, ...]
        try:
            moment = 0.5 * a.rho * a.V**2 * a.wing_area * a.span
            scales = (moment / a.Ix, moment / a.Iz, a.rho * a.V * a.wing_area / (2.0 * a.mass),
                      a.span / (2.0 * a.V), a.gravity / a.V, a.Ixz**2 / (a.Ix * a.Iz))  # fmt: skip
        except (OverflowError, ZeroDivisionError):
            scales = (math.inf,)
        if not all(math.isfinite(x) for x in scales):
            raise ValueError(
                "the aircraft's values overflow double precision in the equations of motion "
                "(rho V^2 S b / 2I, rho V S / 2m, b / 2V, g / V, Ixz^2 / Ix Iz): check the "
                "magnitudes of V, rho, wing_area, span, mass, Ix, Iz and Ixz"
            )

    def _resolve_fin(self) -> None:
        """A whole airframe's fin: estimate ``Cy_beta_v`` from the geometry when not given,
        default ``dsigma_dbeta`` to 0, each stated in :attr:`assumed`; refuse a fin whose
        steady share of the derivatives cannot be (:meth:`FinShare.problems`)."""
        if self.Cy_beta_v is None and self.tail_span is not None and self.tail_area is not None:
            sweep = self.tail_sweep or 0.0
            self.Cy_beta_v = -helmbold_lift_slope(self.tail_span, self.tail_area, sweep)
            self._assumed["Cy_beta_v"] = (
                f"estimated {self.Cy_beta_v:.4g} per rad from tail_span and tail_area (half-chord "
                f"sweep {sweep:g} rad) by Helmbold's formula with DATCOM's sweep correction, "
                f"incompressible, on an effective aspect ratio {RAYMER_ENDPLATE_FACTOR} times "
                "the geometric (end plates; docs/model.md (F3)): an estimate, give Cy_beta_v "
                "where it is known"
            )
        given = [n for n in TAIL_FIELDS if getattr(self, n) is not None]
        if given and self.dsigma_dbeta is None:
            self.dsigma_dbeta = 0.0
            self._assumed["dsigma_dbeta"] = (
                "0 (not given): the fin sees the sideslip with no sidewash; the steady "
                "derivatives already hold any steady sidewash, and only the unsteady sidewash "
                "needs a non-zero gradient"
            )
        aircraft = self.to_aircraft()
        share = FinShare.of(aircraft)
        problems = [] if share is None else share.problems(float(aircraft.Cy_beta))
        if problems:
            raise invalid(
                "AircraftSpec",
                [((name,), why, getattr(self, name)) for names, why in problems for name in names],
            )

    @property
    def unstated(self) -> tuple[str, ...]:
        """The mass properties of :data:`UNKNOWN_WHEN_UNSTATED` that neither the request nor
        the preset states: 0 assumed, and unknown to the diagnosis."""
        return self._unstated

    @property
    def assumed(self) -> dict[str, str]:
        """Values the request did not give and the service assumed, by field, with the reason."""
        return dict(self._assumed)

    def _check_pairs(self) -> None:
        """The checks that involve two fields."""
        assert self.Ix is not None and self.Iz is not None and self.Ixz is not None
        limit = math.sqrt(self.Ix) * math.sqrt(self.Iz)  # each root first: no overflow
        if abs(self.Ixz) >= limit:
            message = (
                f"|Ixz|={abs(self.Ixz)} must be below sqrt(Ix Iz)={limit:.6g}: otherwise the "
                "inertia tensor is not positive definite"
            )
            raise invalid("AircraftSpec", [(("Ixz",), message, self.Ixz)])
        if self.tail == "seed":
            assert self.lv is not None and self.wing_chord is not None  # filled above
            if self.lv <= self.wing_chord:
                raise invalid("AircraftSpec", [(("lv",), self._short_tail_arm(), self.lv)])

    def _other_form(self) -> str:
        return (
            f"preset {self.preset!r} is in the tail={PRESETS[str(self.preset)].tail!r} form; "
            f"for a tail={self.tail!r} aircraft set preset to null (or a preset of that form) "
            "and give its fields"
        )

    def _short_tail_arm(self) -> str:
        return (
            f"lv={self.lv} must exceed wing_chord={self.wing_chord}: otherwise the singular "
            "point T0 = 2 (lv - cw) / V of the seed's indicial sidewash (eq. 1) lies at or "
            "before t = 0, where the model is undefined"
        )

    def to_aircraft(self) -> Aircraft:
        """The compute core's :class:`Aircraft`."""
        values = {
            SEED_NAMES.get(name, name): getattr(self, name)
            for name in SPEC_NUMERIC_FIELDS
            if getattr(self, name) is not None and name not in FIN_GEOMETRY_FIELDS
        }
        return Aircraft(
            **values, tail=self.tail or "none", units=self.units,
            tail_moment_reference=self.tail_moment_reference,
        )  # fmt: skip


SPEC_NUMERIC_FIELDS = tuple(
    name
    for name in AircraftSpec.model_fields
    if name not in ("preset", "tail", "units", "tail_moment_reference")
)
"""The spec's numeric fields, of both forms."""
COMMON_FIELDS = tuple(
    n
    for n in SPEC_NUMERIC_FIELDS
    if n not in SEED_FORM_FIELDS + WHOLE_AIRFRAME_FIELDS + FIN_GEOMETRY_FIELDS
)
"""Numeric fields of both forms."""


class Preset(BaseModel):
    """A named aircraft (GET /v1/presets), every field resolved in the requested units."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "name": "navion",
                    "description": DESCRIPTIONS["navion"],
                    "inputs": ["delta_a"],
                    "aircraft": {"preset": "navion", "units": "imperial", "mass": 91.55},
                }
            ]
        }
    )

    name: str = Field(description="The preset's name, for AircraftSpec.preset.")
    description: str = Field(
        description="What aircraft and flight condition it is, and its source."
    )
    inputs: list[str] = Field(
        description="The inputs the preset has control derivatives for: a preset without "
        "'delta_r' has no rudder data (its rudder derivatives are 0)."
    )
    aircraft: AircraftSpec = Field(description="Every field of the aircraft.")

    @classmethod
    def named(cls, name: str, units: Literal["imperial", "si"] = "imperial") -> "Preset":
        """The preset ``name`` in ``units``; raises ``KeyError`` for an unknown name."""
        return cls(
            name=name, description=DESCRIPTIONS[name], inputs=inputs_with_data(PRESETS[name]),
            aircraft=AircraftSpec(preset=name, units=units),
        )  # fmt: skip

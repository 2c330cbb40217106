"""The aircraft of a request: a preset, optionally with some fields overridden.

After validation every numeric field holds a value (the preset's, converted to the request's
units, unless given), so a validated ``AircraftSpec`` is also the fully resolved aircraft that
responses echo back.
"""

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from app.physics.aircraft import NUMERIC_FIELDS, Aircraft
from app.schemas.errors import invalid
from app.schemas.presets import DESCRIPTIONS, PRESETS, preset_values

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
"""A strictly positive finite number."""
Finite = Annotated[float, Field(allow_inf_nan=False)]
"""A finite number."""


class AircraftSpec(BaseModel):
    """Mass, geometry, flight condition and aerodynamic derivatives of the seed's lateral model
    (seed Table 1). Units: imperial (slug, ft, s; the seed's) or SI (kg, m, s), as ``units``
    says. Fields left out take the preset's value, converted to ``units``."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"preset": "navion"},
                {"preset": "navion", "V": 200.0, "Cn_r": -0.12},
                {"preset": "navion", "units": "si", "tail_moment_reference": "span"},
            ]
        },
    )

    preset: str | None = Field(
        "navion",
        description="Preset that fills the fields left out (GET /v1/presets lists them); null: "
        "every numeric field must be given.",
    )
    units: Literal["imperial", "si"] = Field(
        "imperial", description="Unit system of every dimensional field: slug-ft-s or kg-m-s."
    )
    tail_moment_reference: Literal["mean_chord", "span"] = Field(
        "mean_chord",
        description="Reference length of the tail's yaw and roll moments (seed eqs. 5-6): the "
        "printed wing mean chord cw (default) or the span bw (see README).",
    )
    mass: Positive | None = Field(None, description="Mass m, slug (kg).")
    Ix: Positive | None = Field(None, description="Roll moment of inertia Ix, slug ft^2 (kg m^2).")
    Iz: Positive | None = Field(None, description="Yaw moment of inertia Iz, slug ft^2 (kg m^2).")
    span: Positive | None = Field(None, description="Wing span bw, ft (m).")
    wing_chord: Positive | None = Field(None, description="Wing mean chord cw, ft (m).")
    tail_chord: Positive | None = Field(None, description="Vertical-tail mean chord cv, ft (m).")
    wing_area: Positive | None = Field(None, description="Wing area Sw, ft^2 (m^2).")
    tail_area: Positive | None = Field(None, description="Vertical-tail area Sv, ft^2 (m^2).")
    lv: Positive | None = Field(
        None,
        description="Tail arm: tail quarter-chord point behind the centre of gravity, ft (m); "
        "must exceed wing_chord.",
    )
    Zv: Positive | None = Field(
        None,
        description="Height of the tail's centre of pressure above the centre of gravity, ft (m).",
    )
    V: Positive | None = Field(None, description="True airspeed V, ft/s (m/s).")
    rho: Positive | None = Field(None, description="Air density rho, slug/ft^3 (kg/m^3).")
    Cy_r: Finite | None = Field(None, description="Side force due to yaw rate r bw/2V, per rad.")
    Cy_p: Finite | None = Field(None, description="Side force due to roll rate p bw/2V, per rad.")
    Cl_r: Finite | None = Field(None, description="Rolling moment due to yaw rate, per rad.")
    Cl_p: Finite | None = Field(None, description="Roll damping, per rad.")
    Cl_da: Finite | None = Field(None, description="Rolling moment due to aileron, per rad.")
    Cn_r: Finite | None = Field(None, description="Yaw damping, per rad.")
    Cn_p: Finite | None = Field(None, description="Yawing moment due to roll rate, per rad.")
    Cn_da: Finite | None = Field(None, description="Yawing moment due to aileron, per rad.")
    Cl_beta_wf: Finite | None = Field(
        None, description="Wing-fuselage rolling moment due to sideslip (Cl_beta)_wF, per rad."
    )
    Cn_beta_wf: Finite | None = Field(
        None, description="Wing-fuselage yawing moment due to sideslip (Cn_beta)_wF, per rad."
    )
    Cy_beta_v: Finite | None = Field(
        None, description="Steady tail side-force slope (Cy_beta)_ss,v, per rad (seed eq. 2)."
    )
    dsigma_dbeta: Finite | None = Field(
        None, description="Steady sidewash gradient (dsigma/dbeta)_ss, rad/rad (seed eq. 1)."
    )

    @field_validator("preset")
    @classmethod
    def _known_preset(cls, preset: str | None) -> str | None:
        if preset is not None and preset not in PRESETS:
            raise ValueError(f"unknown preset {preset!r}; expected one of {sorted(PRESETS)}")
        return preset

    @model_validator(mode="after")
    def _resolve(self) -> "AircraftSpec":
        """Fill the fields left out from the preset, then check what involves two fields."""
        if self.preset is not None:
            for name, value in preset_values(self.preset, self.units).items():
                if getattr(self, name) is None:
                    setattr(self, name, value)
        missing = [name for name in NUMERIC_FIELDS if getattr(self, name) is None]
        if missing:
            message = "required when preset is null (no preset fills it)"
            raise invalid("AircraftSpec", [((name,), message, None) for name in missing])
        assert self.lv is not None and self.wing_chord is not None  # filled above
        if self.lv <= self.wing_chord:
            raise invalid("AircraftSpec", [(("lv",), self._short_tail_arm(), self.lv)])
        return self

    def _short_tail_arm(self) -> str:
        return (
            f"lv={self.lv} must exceed wing_chord={self.wing_chord}: otherwise the singular "
            "point T0 = 2 (lv - cw) / V of the seed's indicial sidewash (eq. 1) lies at or "
            "before t = 0, where the model is undefined"
        )

    def to_aircraft(self) -> Aircraft:
        """The compute core's :class:`Aircraft`."""
        values = {name: getattr(self, name) for name in NUMERIC_FIELDS}
        return Aircraft(
            **values, units=self.units, tail_moment_reference=self.tail_moment_reference
        )


class Preset(BaseModel):
    """A named aircraft (GET /v1/presets), every field resolved in the requested units."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "name": "navion",
                    "description": DESCRIPTIONS["navion"],
                    "aircraft": {"preset": "navion", "units": "imperial", "mass": 91.55},
                }
            ]
        }
    )

    name: str = Field(description="The preset's name, for AircraftSpec.preset.")
    description: str = Field(description="What aircraft and flight condition it is.")
    aircraft: AircraftSpec = Field(description="Every field of the aircraft.")

    @classmethod
    def named(cls, name: str, units: Literal["imperial", "si"] = "imperial") -> "Preset":
        """The preset ``name`` in ``units``; raises ``KeyError`` for an unknown name."""
        description = DESCRIPTIONS[name]
        return cls(
            name=name, description=description, aircraft=AircraftSpec(preset=name, units=units)
        )

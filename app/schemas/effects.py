"""The catalog of physical effects (``GET /v1/effects``), and which of them can act on an
aircraft (``POST /v1/effects/applicability``)."""

import inspect
from dataclasses import asdict

from pydantic import BaseModel, ConfigDict, Field

from app.physics.aircraft import Aircraft
from app.physics.effects import CATALOG, Effect, Parameter, inapplicable
from app.schemas.aircraft import AircraftSpec


class ParameterOut(BaseModel):
    """One parameter of an effect."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "name": "F",
                    "unit": "1",
                    "default": 0.318,
                    "lower": -5.0,
                    "upper": 5.0,
                    "description": "Strength of the singular (wake-passage) term",
                    "attainable": [False, False],
                }
            ]
        }
    )

    name: str = Field(description="Name inside the effect (a fit calls it <effect>.<name>).")
    unit: str = Field(description="Physical unit ('1': dimensionless).")
    default: float = Field(description="Value used when a request gives none, in unit.")
    lower: float = Field(description="Lower bound (inclusive), in unit.")
    upper: float = Field(description="Upper bound (inclusive), in unit.")
    description: str = Field(description="What the parameter is.")
    attainable: tuple[bool, bool] = Field(
        description="[lower, upper]: whether each bound is a physical limit a value may take "
        "(y = 1 of unsteady_tail_sideforce: the whole fin force lags; a time constant of 0); "
        "a diagnosis calls an estimate pinned at a bound that is not attainable implausible."
    )

    @classmethod
    def from_parameter(cls, parameter: Parameter) -> "ParameterOut":
        """The parameter as served."""
        return cls(**asdict(parameter))


class EffectOut(BaseModel):
    """One physical effect a model may add to the quasi-steady aircraft."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "name": "unsteady_tail_sideforce",
                    "description": "Lagging build-up of the tail side force, seed eq. 2 (y, z).",
                    "documentation": "Side force on the tail that builds up after ...",
                    "rational": True,
                    "replaces": "tail_sideforce",
                    "changes_dynamics": True,
                    "required_settings": [],
                    "optional_settings": [],
                    "parameters": [
                        {
                            "name": "y",
                            "unit": "1",
                            "default": 0.151,
                            "lower": 0.0,
                            "upper": 1.0,
                            "description": "Fraction of the side force that lags",
                            "attainable": [True, True],
                        }
                    ],
                }
            ]
        }
    )

    name: str = Field(description="Name used in EffectSpec.name.")
    description: str = Field(description="One line on the physics and its source.")
    documentation: str = Field(
        description="The effect's full docstring: equations, settings, references."
    )
    rational: bool = Field(
        description="Whether the model stays a ratio of polynomials in s (some effects decide "
        "it from their settings)."
    )
    replaces: str | None = Field(
        description="Term of the model the effect replaces (two effects of one model may not "
        "replace the same term); null when it only adds."
    )
    changes_dynamics: bool = Field(
        description="False for effects acting only on the input or the sensors (no mode moves)."
    )
    required_settings: list[str] = Field(
        description="Settings (data never fitted, given in EffectSpec.settings) the effect "
        "cannot be built without; an effect with any is never tried by POST /v1/diagnose."
    )
    optional_settings: list[str] = Field(description="Settings it also accepts.")
    parameters: list[ParameterOut] = Field(description="Its numeric parameters.")

    @classmethod
    def from_effect(cls, effect: type[Effect]) -> "EffectOut":
        """The effect class as served."""
        return cls(
            name=effect.name,
            description=effect.description,
            documentation=inspect.cleandoc(effect.__doc__ or ""),
            rational=effect.rational,
            replaces=effect.replaces,
            changes_dynamics=effect.changes_dynamics,
            required_settings=list(effect.required_settings),
            optional_settings=list(effect.optional_settings),
            parameters=[ParameterOut.from_parameter(p) for p in effect.parameters],
        )


class ApplicabilityRequest(BaseModel):
    """An aircraft, to ask which effects of the catalog can act on it."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"aircraft": {"preset": "t37"}}]},
    )

    aircraft: AircraftSpec = Field(description="The aircraft, as a model takes it.")


class Applicability(BaseModel):
    """Whether one effect can act on the aircraft, and if not why."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "name": "unsteady_tail_sideforce",
                    "applies": False,
                    "reason": "it acts on the vertical tail, and the aircraft does not give "
                    "the tail's Zv, Cy_beta_v, tail_chord (a whole airframe's fin: "
                    "docs/model.md (F1))",
                }
            ]
        }
    )

    name: str = Field(description="The effect's name.")
    applies: bool = Field(description="Whether a model of this aircraft may add it.")
    reason: str | None = Field(description="Why it cannot act (what the aircraft lacks); null.")


def applicability(aircraft: Aircraft) -> list[Applicability]:
    """Each effect without required settings (those with settings depend on them), whether
    it can act on ``aircraft`` and, if not, why."""
    reasons = inapplicable(aircraft)
    return [
        Applicability(name=name, applies=name not in reasons, reason=reasons.get(name))
        for name, effect in CATALOG.items()
        if not effect.required_settings
    ]


def catalog() -> list[EffectOut]:
    """Every effect of the catalog."""
    return [EffectOut.from_effect(effect) for effect in CATALOG.values()]

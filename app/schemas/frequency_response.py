"""The body and the answer of ``POST /v1/frequency-response``: Bode data and modes of one
aircraft under several models (sets of effects)."""

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, StringConstraints, model_validator

from app.physics.aircraft import Aircraft
from app.physics.channels import DEFAULT_INPUT, INPUTS, OUTPUTS
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel
from app.physics.modes import Mode
from app.schemas.aircraft import AircraftSpec
from app.schemas.frequency import FrequencySpec
from app.schemas.model import EffectSpec, EffectsSpec, build_model

ModelName = Annotated[str, StringConstraints(min_length=1, max_length=64)]

PAIRS = tuple(
    output if input_ == DEFAULT_INPUT else f"{output}/{input_}"
    for input_ in INPUTS
    for output in OUTPUTS
)
"""Every input/output pair as the answer names it: a bare output for the aileron's response,
``"<output>/delta_r"`` for the rudder's."""

PairName = Literal[PAIRS]  # type: ignore[valid-type]

DEFAULT_MODELS = {
    "steady": EffectsSpec(effects=[]),
    "unsteady": EffectsSpec(effects=[EffectSpec(name=name) for name in SEED_UNSTEADY]),
}
"""The seed's two models: quasi-steady, and with both unsteady tail effects (seed eqs. 1-2)."""


def default_models(aircraft: Aircraft) -> dict[str, EffectsSpec]:
    """The seed's models, with only the unsteady effects that can act on ``aircraft``."""
    acting = [
        spec for spec in DEFAULT_MODELS["unsteady"].effects
        if CATALOG[spec.name]().why_inapplicable(aircraft) is None
    ]  # fmt: skip
    if not acting:
        return {"steady": DEFAULT_MODELS["steady"]}
    return {**DEFAULT_MODELS, "unsteady": EffectsSpec(effects=acting)}


EXAMPLE_REQUESTS: dict[str, Any] = {
    "seed": {
        "summary": "The seed's steady and unsteady models of the Navion",
        "value": {
            "aircraft": {"preset": "navion"},
            "frequency": {"start": 0.1, "stop": 100.0, "points": 500, "spacing": "log"},
        },
    },
    "custom": {
        "summary": "A faster Navion, sidewash lag only, at four frequencies",
        "value": {
            "aircraft": {"preset": "navion", "V": 260.0},
            "models": {"sidewash_only": {"effects": [{"name": "unsteady_sidewash"}]}},
            "frequency": {"omega": [1.0, 4.0, 5.0, 10.0]},
        },
    },
}
"""Example bodies of ``POST /v1/frequency-response``."""

MAX_MODELS = 16
"""Most models one request may compare."""


class FrequencyResponseRequest(BaseModel):
    """One aircraft, the models to evaluate on it, and the frequencies."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [e["value"] for e in EXAMPLE_REQUESTS.values()]},
    )

    aircraft: AircraftSpec = Field(
        default_factory=AircraftSpec, description="The aircraft; default: the navion preset."
    )
    models: dict[ModelName, EffectsSpec] | None = Field(
        None,
        min_length=1,
        max_length=MAX_MODELS,
        description="Models by name, each {'effects': [...]}; null: the seed's 'steady' (no "
        "effects) and 'unsteady' (unsteady_sidewash and unsteady_tail_sideforce with the "
        "seed's parameters, those of the two that can act on the aircraft: the seed form, or "
        "a whole airframe with its fin given; 'fin.unsteady' says which and why).",
    )
    frequency: FrequencySpec = Field(
        default_factory=lambda: FrequencySpec(start=0.1, stop=100.0, points=500),
        description="The frequencies; default: 500 log-spaced from 0.1 to 100 rad/s.",
    )
    pairs: list[PairName] | None = Field(
        None,
        min_length=1,
        max_length=len(PAIRS),
        description="The input/output pairs to answer, as the answer names them ('r' for "
        "r/delta_a, 'r/delta_r'); null (default): every pair of an input the aircraft has "
        "control power for. A dashboard plotting two curves asks for those two.",
    )
    _models: dict[str, LateralModel] = PrivateAttr()

    @model_validator(mode="after")
    def _build(self) -> "FrequencyResponseRequest":
        aircraft = self.aircraft.to_aircraft()
        specs = default_models(aircraft) if self.models is None else self.models
        self._models = {
            name: build_model(aircraft, spec.effects, at=("models", name))
            for name, spec in specs.items()
        }
        return self

    def to_models(self) -> dict[str, LateralModel]:
        """The compute core's models, by name."""
        return self._models


class ChannelResponse(BaseModel):
    """One channel's response ``x / delta_a`` at every frequency, in the order of omega."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "magnitude_db": [-3.162],
                    "phase_deg": [-73.8],
                    "real": [0.1939],
                    "imag": [-0.6672],
                }
            ]
        }
    )

    magnitude_db: list[float] = Field(description="20 log10 |x / delta_a|, dB.")
    phase_deg: list[float] = Field(
        description="Phase, degrees, unwrapped along frequency (continuous; it starts in "
        "(-180, 180] at the first frequency)."
    )
    real: list[float] = Field(description="Real part of x / delta_a (unit of x per rad).")
    imag: list[float] = Field(description="Imaginary part of x / delta_a (unit of x per rad).")


class Eigenvalue(BaseModel):
    """A root of det(s I - A(s)) = 0, 1/s."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"real": -0.5951, "imag": 4.8559}]})

    real: float = Field(description="Real part, 1/s (negative: the mode decays).")
    imag: float = Field(description="Imaginary part, rad/s (zero for a real root).")


class ModeOut(BaseModel):
    """One lateral mode; fields that do not apply to it are null."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "name": "roll",
                    "eigenvalue": {"real": -9.2381, "imag": 0.0},
                    "natural_frequency_rad_s": None,
                    "damping_ratio": None,
                    "time_constant_s": 0.10825,
                    "converged": True,
                }
            ]
        }
    )

    name: Literal["roll", "spiral", "dutch_roll", "roll_spiral", "directional"] = Field(
        description="The mode; roll_spiral when roll and spiral merge into an oscillation."
    )
    eigenvalue: Eigenvalue = Field(description="Its root (upper member of a complex pair).")
    natural_frequency_rad_s: float | None = Field(
        description="Natural frequency |s| of an oscillatory mode, rad/s."
    )
    damping_ratio: float | None = Field(description="-Re(s) / |s| of an oscillatory mode.")
    time_constant_s: float | None = Field(
        description="-1 / s of a real root, s (negative: the mode diverges)."
    )
    converged: bool = Field(
        description="False when the root search of a non-rational model did not converge."
    )


class ResolvedInput(BaseModel):
    """What was computed: every aircraft value, every effect with all its parameters."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "aircraft": {"preset": "navion", "units": "imperial", "mass": 91.55},
                    "models": {
                        "sidewash_only": {
                            "effects": [
                                {
                                    "name": "unsteady_sidewash",
                                    "params": {"F": 0.318, "G": 3.04, "H": 1.33},
                                    "settings": {},
                                }
                            ]
                        }
                    },
                    "frequency": {"omega": [5.0], "unit": "rad/s"},
                }
            ]
        }
    )

    aircraft: AircraftSpec = Field(description="The aircraft with every field filled.")
    models: dict[str, EffectsSpec] = Field(description="Every model, with all parameters.")
    frequency: FrequencySpec = Field(description="The frequencies as requested.")


class FrequencyResponse(BaseModel):
    """Bode data and modes per model, on one frequency grid."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "omega_rad_s": [5.0],
                    "responses": {
                        "steady": {
                            "beta": {
                                "magnitude_db": [-3.162],
                                "phase_deg": [-73.8],
                                "real": [0.1939],
                                "imag": [-0.6672],
                            }
                        }
                    },
                    "modes": {
                        "steady": [
                            {
                                "name": "dutch_roll",
                                "eigenvalue": {"real": -0.5951, "imag": 4.8559},
                                "natural_frequency_rad_s": 4.8922,
                                "damping_ratio": 0.1216,
                                "time_constant_s": None,
                                "converged": True,
                            }
                        ]
                    },
                    "resolved": {
                        "aircraft": {"preset": "navion", "mass": 91.55},
                        "models": {"steady": {"effects": []}},
                        "frequency": {"omega": [5.0]},
                    },
                }
            ]
        }
    )

    omega_rad_s: list[float] = Field(description="The frequencies, rad/s, increasing.")
    responses: dict[str, dict[str, ChannelResponse]] = Field(
        description="Per model, per input/output pair, the response at every frequency: a bare "
        "output name (beta rad, p rad/s, r rad/s, phi rad, ay ft/s^2 or m/s^2) is the response "
        "per rad of aileron, as before issue 9; '<output>/delta_r' per rad of rudder. An input "
        "without control derivatives (the navion's rudder) is left out. Additive: clients of "
        "the aileron-only answer keep working."
    )
    modes: dict[str, list[ModeOut]] = Field(description="Per model, its lateral modes.")
    fin: "FinOut" = Field(description="The vertical tail the unsteady effects act on.")
    resolved: ResolvedInput = Field(description="The fully resolved input.")


class FinShareOut(BaseModel):
    """The fin's steady share of the whole airframe's sideslip derivatives (docs/model.md (F2))."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"Cy_beta": -0.395, "Cl_beta": -0.0299, "Cn_beta": 0.188}]}
    )

    Cy_beta: float = Field(description="(Sv/S) Cy_beta_v (1 - dsigma_dbeta), per rad.")
    Cl_beta: float = Field(description="(Zv/b) times the side-force share, per rad.")
    Cn_beta: float = Field(description="-(lv/b) times the side-force share, per rad.")


class FinOut(BaseModel):
    """What the aircraft says of its vertical tail, and what the service assumed of it."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "share": {"Cy_beta": -0.39, "Cl_beta": -0.029, "Cn_beta": 0.18},
                    "assumed": {"dsigma_dbeta": "0 (not given): ..."},
                    "missing": ["wing_chord"],
                    "unsteady": "unsteady_tail_sideforce acts; unsteady_sidewash cannot: ...",
                }
            ]
        }
    )

    share: FinShareOut | None = Field(
        description="Whole airframe with a fin: the fin's steady share of the derivatives (the "
        "rest is the wing and fuselage); null in the seed form or without a fin."
    )
    assumed: dict[str, str] = Field(
        description="Tail values the request did not give and the service assumed, with why."
    )
    missing: list[str] = Field(
        description="Tail fields not given (wing_chord, tail_chord, tail_area, lv, Zv, "
        "Cy_beta_v): the unsteady effects that need them cannot act."
    )
    unsteady: str = Field(
        description="Which of the seed's unsteady effects can act on this aircraft, and why "
        "the others cannot."
    )


def mode_data(name: str, mode: Mode, *, field: str | None = None) -> dict[str, Any]:
    """One mode of model ``name`` as plain data; raises ``PhysicsError`` at ``field``
    (default ``models.<name>``) if not finite."""
    numbers = (mode.natural_frequency_rad_s, mode.damping_ratio, mode.time_constant_s)
    if not np.isfinite([mode.eigenvalue, *(x for x in numbers if x is not None)]).all():
        raise PhysicsError(
            f"model {name!r}: the {mode.name} root search ended at {mode.eigenvalue}, which "
            "is not finite (inputs that overflow double precision)",
            field=field or f"models.{name}",
        )
    return {
        "name": mode.name,
        "eigenvalue": {"real": mode.eigenvalue.real, "imag": mode.eigenvalue.imag},
        "natural_frequency_rad_s": mode.natural_frequency_rad_s,
        "damping_ratio": mode.damping_ratio,
        "time_constant_s": mode.time_constant_s,
        "converged": mode.converged,
    }

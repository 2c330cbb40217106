"""A model of a request: an aircraft plus a list of physical effects.

Validation builds the compute core's objects, so that a parameter that is unknown or out of its
bounds, or two effects that conflict, are 422s located at the offending entry.
"""

from collections.abc import Sequence
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, field_validator, model_validator

from app.physics.aircraft import Aircraft
from app.physics.effects import CATALOG, Effect
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel
from app.schemas.aircraft import AircraftSpec, Finite
from app.schemas.errors import Location, invalid


class EffectSpec(BaseModel):
    """One physical effect added to the quasi-steady aircraft (GET /v1/effects lists them)."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"name": "unsteady_sidewash"},
                {"name": "unsteady_sidewash", "params": {"F": 0.3, "G": 3.0, "H": 1.33}},
            ]
        },
    )

    name: str = Field(description="The effect's name, as listed by GET /v1/effects.")
    params: dict[str, Finite] = Field(
        default_factory=dict,
        description="Parameter values by name, in the units GET /v1/effects gives; parameters "
        "left out take their default.",
    )
    settings: dict[str, Any] = Field(
        default_factory=dict, description="Non-numeric options of the effect, if it has any."
    )
    _effect: Effect = PrivateAttr()

    @field_validator("name")
    @classmethod
    def _known_effect(cls, name: str) -> str:
        if name not in CATALOG:
            raise ValueError(f"unknown effect {name!r}; expected one of {sorted(CATALOG)}")
        return name

    @field_validator("settings")
    @classmethod
    def _no_boolean_in_lists(cls, settings: dict[str, Any]) -> dict[str, Any]:
        """A list of a setting holds numbers (coefficients, a table): ``true`` is none."""
        for key, value in settings.items():
            if isinstance(value, list) and any(isinstance(v, bool) for v in value):
                i = next(i for i, v in enumerate(value) if isinstance(v, bool))
                message = "must be a number, not a boolean"
                raise invalid("EffectSpec", [((key, i), message, value[i])])
        return settings

    @model_validator(mode="after")
    def _build(self) -> "EffectSpec":
        try:
            self._effect = CATALOG[self.name](self.params, **self.settings)
        except PhysicsError as err:
            key = (err.field or "").removeprefix(f"{self.name}.")
            parameters = {p.name for p in CATALOG[self.name].parameters}
            section = "params" if key in self.params or key in parameters else "settings"
            value = getattr(self, section).get(key)
            raise invalid("EffectSpec", [((section, key), str(err), value)]) from err
        return self

    @classmethod
    def from_effect(cls, effect: Effect) -> "EffectSpec":
        """The spec of a built effect, with every parameter's value."""
        return cls(name=effect.name, params=effect.values, settings=effect.settings)

    def to_effect(self) -> Effect:
        """The compute core's effect, with validated parameter values."""
        return self._effect


EffectList = Annotated[
    list[EffectSpec],
    Field(
        default_factory=list,
        description="Effects added to the quasi-steady aircraft, each at most once; none: the "
        "seed's steady model.",
    ),
]


def build_model(
    aircraft: Aircraft, effects: Sequence[EffectSpec], *, at: Location = ()
) -> LateralModel:
    """The model of ``aircraft`` plus ``effects``; a conflict is an error at ``at + effects[i]``.

    Raises
    ------
    pydantic.ValidationError
        When an effect is listed twice or two effects replace the same term.
    """
    try:
        return LateralModel(aircraft, tuple(e.to_effect() for e in effects))
    except PhysicsError as err:
        culprits = [i for i, e in enumerate(effects) if e.name == err.field]
        loc = (*at, "effects", culprits[-1], "name") if culprits else (*at, "effects")
        raise invalid("ModelSpec", [(loc, str(err), err.field)]) from err


class EffectsSpec(BaseModel):
    """A model on the request's aircraft: an object ``{"effects": [...]}`` whose ``effects``
    are added to it (``{"effects": []}``: the aircraft alone); a bare list is not a model."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"effects": []},
                {"effects": [{"name": "unsteady_sidewash"}, {"name": "unsteady_tail_sideforce"}]},
            ]
        },
    )

    effects: EffectList

    @model_validator(mode="before")
    @classmethod
    def _an_object(cls, value: Any) -> Any:
        """A bare list of effects gets a 422 that says how to write the model."""
        if isinstance(value, list):
            raise ValueError(
                'a model is an object {"effects": [...]}, not a bare list: write '
                '{"effects": [{"name": "unsteady_sidewash"}]} (or {"effects": []})'
            )
        return value

    @classmethod
    def from_model(cls, model: LateralModel) -> "EffectsSpec":
        """The fully resolved effects of ``model``."""
        return cls(effects=[EffectSpec.from_effect(e) for e in model.effects])


class ModelSpec(BaseModel):
    """An aircraft plus the physical effects added to it."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "aircraft": {"preset": "navion"},
                    "effects": [{"name": "unsteady_sidewash"}, {"name": "unsteady_tail_sideforce"}],
                }
            ]
        },
    )

    aircraft: AircraftSpec = Field(
        default_factory=AircraftSpec, description="The aircraft; default: the navion preset."
    )
    effects: EffectList
    _model: LateralModel = PrivateAttr()

    @model_validator(mode="after")
    def _build(self) -> "ModelSpec":
        self._model = build_model(self.aircraft.to_aircraft(), self.effects)
        return self

    def to_model(self) -> LateralModel:
        """The compute core's :class:`LateralModel`."""
        return self._model

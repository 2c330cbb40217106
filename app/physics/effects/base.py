"""What every physical effect is: named parameters with units and bounds, and one method that
adds the effect's terms to the model at given frequencies."""

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from app.physics.aircraft import FIN_FIELDS, Aircraft, Value
from app.physics.effects.settings import check_names
from app.physics.errors import ParameterError
from app.physics.terms import LateralTerms


@dataclass(frozen=True)
class ChannelFilter:
    """A term that multiplies one measured channel: ``N(s) / D(s) exp(-s delay_s)``.

    Attributes
    ----------
    channel : ``"input:<delta_a|delta_r>"`` (an actuator: every response to that input) or
        ``"output:<beta|p|r|phi|ay>"`` (a sensor: every response of that output)
    numerator, denominator : coefficients, highest power first, ``s`` in rad/s; proper
    delay_s : transport delay, s (0: rational)
    """

    channel: str
    numerator: tuple[float, ...]
    denominator: tuple[float, ...]
    delay_s: float = 0.0


@dataclass(frozen=True)
class Parameter:
    """One parameter of an effect.

    Attributes
    ----------
    name : the parameter's name inside its effect (the model calls it ``<effect>.<name>``)
    unit : its physical unit, as text
    default : the value used when a request gives none, in ``unit``
    lower, upper : bounds (inclusive), in ``unit``
    description : one line on what it is
    attainable : which bounds are physical limits a value may take (``y = 1``: the whole fin
        force lags; a time constant of 0), ``(lower, upper)``; the others end the search range,
        and an estimate pinned there is not plausible (docs/diagnosis.md)
    """

    name: str
    unit: str
    default: float
    lower: float
    upper: float
    description: str
    attainable: tuple[bool, bool] = (False, False)

    def check(self, value: float, *, field: str) -> None:
        """Raise ``ParameterError`` unless ``value`` is finite and inside the bounds."""
        if not math.isfinite(value):
            raise ParameterError(f"{field} must be finite, got {value}", field=field)
        if not self.lower <= value <= self.upper:
            raise ParameterError(
                f"{field}={value} is outside its physical bounds "
                f"[{self.lower}, {self.upper}] {self.unit}",
                field=field,
            )


class Effect:
    """A physical effect added to the quasi-steady lateral model.

    Subclasses set the class attributes and implement :meth:`apply`. An instance holds one
    value per parameter (floats, validated against the bounds); :meth:`apply` also accepts
    other values (complex or arrays broadcasting against ``s``) for batched evaluation.

    Class attributes
    ----------------
    name : identifier used in requests, e.g. ``"unsteady_sidewash"``
    description : one line served by ``GET /v1/effects``
    parameters : the effect's parameters
    required_settings, optional_settings : names of the settings (data never fitted, such as a
        transfer function's coefficients) the effect takes; :meth:`configure` validates them
    replaces : the term of :class:`LateralTerms` it replaces (``"sidewash"``,
        ``"tail_sideforce"``) or None when it only adds; two effects may not replace one term
    tail_fields : None for an effect that does not act on the vertical tail; else the tail
        data it needs besides :data:`~app.physics.aircraft.FIN_FIELDS` (the seed form has them
        all; a whole airframe has them when its fin is described)
    whole_airframe_derivative : the derivative the effect adds, when a whole-airframe aircraft
        has it already (the effect then only stands in for it in the seed form)
    corrects_known : the aircraft's known property the effect corrects (``"Ixz"``), or None; the
        diagnosis tries such an effect only when the user marks that property unknown
    rational : whether the effect keeps ``A(s)`` a ratio of polynomials in ``s``
    changes_dynamics : False for effects acting only on the input or the sensors (they move
        no mode)
    """

    name: ClassVar[str]
    description: ClassVar[str]
    parameters: ClassVar[tuple[Parameter, ...]] = ()
    required_settings: ClassVar[tuple[str, ...]] = ()
    optional_settings: ClassVar[tuple[str, ...]] = ()
    # Class defaults that an effect's settings may override per instance.
    replaces: str | None = None
    tail_fields: ClassVar[tuple[str, ...] | None] = None
    whole_airframe_derivative: ClassVar[str | None] = None
    corrects_known: ClassVar[str | None] = None
    rational: bool = True
    changes_dynamics: bool = True

    def __init__(self, params: Mapping[str, float] | None = None, **settings: Any) -> None:
        check_names(
            self.name, settings, required=self.required_settings, optional=self.optional_settings
        )
        self.configure(settings)
        params = dict(params or {})
        known = {p.name: p for p in self.parameters}
        for key in params:
            if key not in known:
                raise ParameterError(
                    f"unknown parameter {key!r} for effect {self.name!r}; "
                    f"expected one of {sorted(known)}",
                    field=f"{self.name}.{key}",
                )
        self.values: dict[str, float] = {}
        for p in self.parameters:
            value = float(params.get(p.name, p.default))
            p.check(value, field=f"{self.name}.{p.name}")
            self.values[p.name] = value
        self.settings = settings

    def configure(self, settings: Mapping[str, Any]) -> None:
        """Validate and store the settings (names already checked); none by default."""

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        """Add the effect's contribution to ``terms`` (in place), with parameter ``values``."""
        raise NotImplementedError

    def channel_filters(self) -> tuple[ChannelFilter, ...]:
        """The terms, with the effect's own values, by which it multiplies measured channels,
        when that is all it does (its :meth:`apply` then only multiplies
        ``terms.input_filter`` or ``terms.output_filter`` by them); ``()`` for an effect on
        the airframe's terms. A state-space realisation puts these in series with the
        airframe (:mod:`app.physics.state_space`)."""
        return ()

    def why_inapplicable(self, aircraft: Aircraft) -> str | None:
        """Why the effect cannot act on ``aircraft`` (a model refuses it and the diagnosis
        leaves it out, giving this reason), or None when it can."""
        if self.tail_fields is not None:
            missing = aircraft.fin_missing((*FIN_FIELDS, *self.tail_fields))
            if missing:
                return (
                    f"it acts on the vertical tail, and the aircraft does not give the tail's "
                    f"{', '.join(missing)} (a whole airframe's fin: docs/model.md (F1))"
                )
        if self.whole_airframe_derivative and not aircraft.has_seed_tail:
            return (
                f"a whole-airframe aircraft has {self.whole_airframe_derivative} among its "
                "own derivatives: free it in the fit instead"
            )
        return None

    def size_words(
        self, values: Mapping[str, float], std: Mapping[str, float | None], aircraft: Aircraft
    ) -> str:
        """The fitted effect in physical words: each parameter with its standard error and
        unit (``tau = 81 +- 6 ms``); effects with a physical reading add it."""
        return ", ".join(
            f"{p.name} = {_with_sigma(values[p.name], std.get(p.name))}"
            + ("" if p.unit == "1" else f" {p.unit}")
            for p in self.parameters
            if p.name in values
        )

    def with_values(self, values: Mapping[str, float]) -> "Effect":
        """A validated copy with some parameter values replaced."""
        return type(self)({**self.values, **values}, **self.settings)

    def describe(self) -> dict[str, Any]:
        """The effect as data: name, parameter values and settings."""
        return {"name": self.name, "params": dict(self.values), **self.settings}

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.values!r})"


def _with_sigma(value: float, std: float | None) -> str:
    """``0.87 +- 0.07`` (or ``0.87`` when the standard error is unknown)."""
    return f"{value:.3g}" if std is None else f"{value:.3g} +- {std:.2g}"

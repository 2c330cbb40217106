"""The document of ``GET /v1/studies/{id}/export`` and ``POST /v1/studies/import``: a whole
study as one JSON document, checked on import against its own measurement (every iteration's
costs, failing bands and estimates are recomputed from its model)."""

import math
from datetime import datetime
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.identification.compare import compare_model
from app.identification.measurement import FrequencyMeasurement
from app.physics.errors import PhysicsError
from app.schemas.compare import comparison_data
from app.schemas.errors import Location, invalid
from app.schemas.fit import fitted_model
from app.schemas.measurement import (
    EXAMPLE_FREQUENCY_RESPONSE,
    Measurement,
    Provenance,
    provenance_data,
)
from app.schemas.model import ModelSpec
from app.schemas.study import (
    EXAMPLE_ITERATION,
    EXAMPLE_STUDY,
    MAX_VERIFICATION_RECORDS,
    SCHEMA_VERSION,
    STARTING_MODEL,
    IterationOut,
    Name,
    Truth,
)
from app.schemas.verification import VerificationRecord, checked_verification


class StudyDocument(BaseModel):
    """A whole study as one JSON document: what ``GET /v1/studies/{id}/export`` writes and
    ``POST /v1/studies/import`` reads. A challenge's truth is included only once revealed."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "schema_version": SCHEMA_VERSION,
                    "name": EXAMPLE_STUDY["name"],
                    "created_at": EXAMPLE_STUDY["created_at"],
                    "measurement": EXAMPLE_FREQUENCY_RESPONSE,
                    "provenance": None,
                    "starting_model": STARTING_MODEL,
                    "iterations": [EXAMPLE_ITERATION],
                    "truth": None,
                }
            ]
        },
    )

    schema_version: Literal[1] = Field(description="Version of this document's layout: 1.")
    name: Name
    created_at: datetime | None = Field(
        None,
        description="When the exported study was created (UTC); for information: an import "
        "is a new study, created when imported.",
    )
    measurement: Measurement
    provenance: Provenance | None = Field(
        None,
        description="How the study's frequency response was estimated from the time histories "
        "of measurement (as GET /v1/studies/{id} answers it); null for a frequency response, "
        "or not known. An import re-derives it from the measurement: when given, it must be "
        "what the measurement gives.",
    )
    starting_model: ModelSpec = Field(description="The model the study started from.")
    verification: list[VerificationRecord] = Field(
        default_factory=list,
        max_length=MAX_VERIFICATION_RECORDS,
        description="The study's verification records (as POST /v1/studies takes them); an "
        "import recomputes every iteration's verification from its model and these.",
    )
    iterations: list[IterationOut] = Field(min_length=1, description="Every iteration, in order.")
    truth: Truth | None = Field(None, description="A revealed challenge's truth; else null.")

    @model_validator(mode="after")
    def _consistent(self) -> "StudyDocument":
        checked_verification(self.verification, "StudyDocument")
        errors = []
        measured = self.measurement.to_measurement()
        errors.extend(_provenance_problems(self.provenance, measured))
        for i, item in enumerate(self.iterations):
            errors.extend(_iteration_problems(i, item))
            errors.extend(_cost_problems(i, item, measured))
        if _resolved(self.iterations[0].model) != _resolved(self.starting_model):
            message = "iteration 0 must hold the starting model unchanged"
            errors.append((("iterations", 0, "model"), message, None))
        if errors:
            raise invalid("StudyDocument", errors)
        return self


def _provenance_problems(
    given: Provenance | None, measured: FrequencyMeasurement
) -> list[tuple[Location, str, Any]]:
    """Where a document's provenance is not that of its measurement (null is always accepted:
    a study stored before provenance was kept exports none)."""
    if given is None:
        return []
    derived = provenance_data(measured)
    if derived is None:
        message = "must be null: the measurement is a frequency response, not time histories"
        return [(("provenance",), message, None)]
    where = _first_difference(given.model_dump(mode="json"), derived)
    if where is None:
        return []
    message = "is not how the measurement's time histories are estimated"
    return [(("provenance", *where), message, None)]


def _first_difference(stated: Any, actual: Any, at: Location = ()) -> Location | None:
    """The location of the first difference between two JSON values (numbers within
    :data:`COST_TOLERANCE`); None when they agree."""
    if isinstance(stated, dict) and isinstance(actual, dict):
        for key in sorted(set(stated) | set(actual)):
            if key not in stated or key not in actual:
                return (*at, key)
            if (found := _first_difference(stated[key], actual[key], (*at, key))) is not None:
                return found
        return None
    if isinstance(stated, list) and isinstance(actual, list):
        if len(stated) != len(actual):
            return at
        for i, (a, b) in enumerate(zip(stated, actual, strict=True)):
            if (found := _first_difference(a, b, (*at, i))) is not None:
                return found
        return None
    if _is_number(stated) and _is_number(actual):
        return None if _close(stated, actual) else at
    return None if stated == actual else at


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _iteration_problems(i: int, item: IterationOut) -> list[tuple[Location, str, Any]]:
    """What is inconsistent in the ``i``-th iteration of a document."""
    at = ("iterations", i)
    problems: list[tuple[Location, str, Any]] = []
    if item.number != i:
        problems.append(
            ((*at, "number"), f"must be {i}: iterations are numbered 0..n-1", item.number)
        )
    if (i == 0) != (item.parent is None) or (item.parent is not None and not 0 <= item.parent < i):
        problems.append(((*at, "parent"), f"must be null for 0, else in 0..{i - 1}", item.parent))
    if (i == 0) != (item.fit is None):
        problems.append(((*at, "fit"), "must be null for iteration 0 only", None))
    if item.fit is not None and _resolved(item.fit.model) != _resolved(item.model):
        problems.append(((*at, "model"), "must be the fit's model", None))
    if item.parameters != item.model.to_model().parameter_values():
        problems.append(((*at, "parameters"), "must be the values of the model's parameters", None))
    return problems


COST_TOLERANCE = 1e-6
"""Relative difference allowed between a document's costs and those recomputed on import."""


def _cost_problems(
    i: int, item: IterationOut, measured: FrequencyMeasurement
) -> list[tuple[Location, str, Any]]:
    """Where the ``i``-th iteration's costs, failing bands or estimates are not those of its
    model against the document's measurement (recomputed: a study is evidence, not hearsay)."""
    at = ("iterations", i)
    try:
        comparison = comparison_data(compare_model(item.model.to_model(), measured))
    except PhysicsError as err:
        return [((*at, "model"), f"cannot be compared with the measurement: {err}", None)]
    problems: list[tuple[Location, str, Any]] = []
    channels = comparison["channels"]
    if set(item.costs.channels) != set(channels):
        message = f"must hold the measured channels {sorted(channels)}"
        problems.append(((*at, "costs", "channels"), message, sorted(item.costs.channels)))
    pairs = [(("J",), item.costs.J, comparison["overall"]["J"])] + [
        (("channels", name, "J"), cost.J, channels[name]["J"])
        for name, cost in item.costs.channels.items()
        if name in channels
    ]
    for where, stated, actual in pairs:
        if not _close(stated, actual):
            message = f"is {stated}, but the model against the measurement gives {actual}"
            problems.append(((*at, "costs", *where), message, stated))
    bands = len(comparison["failing_bands"])
    if len(item.failing_bands) != bands:
        message = f"must hold the {bands} bands the model's comparison finds"
        problems.append(((*at, "failing_bands"), message, len(item.failing_bands)))
    estimates = item.fit.estimates.items() if item.fit is not None else ()
    problems += [
        ((*at, "fit", "estimates", name), "must be the model's value of it", estimate.value)
        for name, estimate in estimates
        if not _close(estimate.value, item.parameters.get(name, math.nan))
    ]
    return problems


def _close(stated: float, actual: float) -> bool:
    """Equal within :data:`COST_TOLERANCE`, relative to ``max(1, |actual|)``."""
    return abs(stated - actual) <= COST_TOLERANCE * max(1.0, abs(actual))


def _resolved(spec: ModelSpec) -> dict[str, Any]:
    """``spec`` with every value filled in (defaults included), to compare two specs."""
    return fitted_model(spec, spec.to_model())

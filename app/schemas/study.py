"""The bodies and answers of ``/v1/studies``: a measurement, a starting model, and the iterations
that improve it. :mod:`app.services.studies` turns these requests into what the store keeps and
the store's rows into these answers.

Iteration 0 is the starting model compared with the measurement, unchanged. Every later one
applies a change (effects added or removed, a free set, priors) to the model of the latest
iteration and fits it (as ``POST /v1/fit``); it records the fitted model, the fit, the costs
(J of ``POST /v1/compare``, the fit's chi-square) and the failing bands.
"""

from datetime import datetime
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from app.identification.diagnose import KNOWN_PROPERTIES
from app.schemas.aircraft import Real
from app.schemas.channels import AnswerChannel
from app.schemas.compare import EXAMPLE_BAND, FailingBandOut
from app.schemas.diagnose import MAX_REPLICATES, DiagnoseResponse, ToleranceSpec
from app.schemas.errors import Location, invalid
from app.schemas.fit import (
    EXAMPLE_COST,
    Cost,
    FitResponse,
    PriorSpec,
)
from app.schemas.measurement import (
    EXAMPLE_FREQUENCY_RESPONSE,
    Measurement,
    Provenance,
    check_inputs_recorded,
    check_open_loop,
)
from app.schemas.model import EffectSpec, ModelSpec
from app.schemas.synthesize import SynthesizeRequest
from app.schemas.trim import TrimOut
from app.schemas.verification import EXAMPLE_RECORD, VerificationRecord, checked_verification

SCHEMA_VERSION = 1
"""Version of the export document; an import of any other version is refused."""

MAX_VERIFICATION_RECORDS = 4
"""Verification records a study may hold (each simulated for every iteration)."""

Name = Annotated[
    str | None,
    Field(None, max_length=200, pattern=r"^[^\x00]*$", description="A name for people; optional."),
]


STARTING_MODEL: dict[str, Any] = {"aircraft": {"preset": "navion"}, "effects": []}
EXAMPLE_BASELINE: dict[str, Any] = {
    "label": "baseline", "add_effects": [], "remove_effects": [], "free": [], "priors": {}
}  # fmt: skip
EXAMPLE_CHANGE: dict[str, Any] = {
    "label": "+unsteady_sidewash",
    "add_effects": ["unsteady_sidewash"],
    "remove_effects": [],
    "free": ["Cn_r", "Cl_p", "unsteady_sidewash.F", "unsteady_sidewash.G", "unsteady_sidewash.H"],
    "priors": {"Cn_r": {"mean": -0.09, "std": 0.02}},
}
EXAMPLE_RECORD_MATCH: dict[str, Any] = {
    "record": 0, "jrms": 0.8, "tic": {"p": 0.12, "r": 0.2}, "worst_tic": 0.2, "worst_output": "r"
}  # fmt: skip
EXAMPLE_ITERATION: dict[str, Any] = {
    "number": 0,
    "parent": None,
    "created_at": "2026-12-13T05:30:07Z",
    "change": EXAMPLE_BASELINE,
    "model": STARTING_MODEL,
    "parameters": ModelSpec.model_validate(STARTING_MODEL).to_model().parameter_values(),
    "fit": None,
    "costs": EXAMPLE_COST,
    "failing_bands": [EXAMPLE_BAND],
    "diagnosis": None,
    "verification": [EXAMPLE_RECORD_MATCH],
}
EXAMPLE_POINT: dict[str, Any] = {
    "number": 2,
    "parent": 1,
    "label": "+unsteady_sidewash",
    "J": 6.3,
    "channels": {"beta": 7.6, "p": 5.6, "r": 6.4, "phi": 5.8},
    "chi_square": 802.0,
    "reduced_chi_square": 1.01,
    "verification": [EXAMPLE_RECORD_MATCH],
}
EXAMPLE_LIST_ITEM: dict[str, Any] = {
    "id": "7eb7dd1a316a457bbe40a81c8a23907a",
    "name": "Navion, flight 12",
    "created_at": "2026-12-13T05:30:07Z",
    "challenge": False,
    "iterations": 3,
    "latest": EXAMPLE_POINT,
}
EXAMPLE_TRUTH: dict[str, Any] = {
    "model": {
        "aircraft": {"preset": "navion"},
        "effects": [{"name": "time_delay", "params": {"tau": 0.08}}],
    },
    "recipe": {"frequency_response": {"coherence": 0.9, "averages": 20, "seed": 5}},
}
EXAMPLE_STUDY: dict[str, Any] = {
    "id": "7eb7dd1a316a457bbe40a81c8a23907a",
    "name": "Navion, flight 12",
    "created_at": "2026-12-13T05:30:07Z",
    "challenge": False,
    "revealed": False,
    "measurement": EXAMPLE_FREQUENCY_RESPONSE,
    "frequency_response": EXAMPLE_FREQUENCY_RESPONSE,
    "provenance": None,
    "starting_model": STARTING_MODEL,
    "verification": [EXAMPLE_RECORD],
    "iterations": [EXAMPLE_ITERATION],
}


# -- requests ------------------------------------------------------------------------------------
VERIFICATION_DESCRIPTION = (
    "Verification records: manoeuvres the fits never see (the record POST /v1/verify takes, "
    f"at most {MAX_VERIFICATION_RECORDS}, each at most MAX_SYNTHESIS_SAMPLES samples with an "
    "input and a measured output). Every iteration's model is simulated with each record's "
    "inputs, as POST /v1/verify does with its defaults (zero-order hold, a bias per output, no "
    "drift, each input's trim as the record states it, else the mean of its quiet stretch "
    "before the excitation, else the record's mean, CIFER's weights), and reports its Jrms "
    "and worst Theil coefficient on it."
)


class StudyCreate(BaseModel):
    """A measurement and the model to start from."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "name": "Navion, flight 12",
                    "measurement": EXAMPLE_FREQUENCY_RESPONSE,
                    "model": {"aircraft": {"preset": "navion"}},
                }
            ]
        },
    )

    name: Name
    measurement: Measurement
    model: ModelSpec = Field(description="The starting model (iteration 0).")
    verification: list[VerificationRecord] = Field(
        default_factory=list,
        max_length=MAX_VERIFICATION_RECORDS,
        description=VERIFICATION_DESCRIPTION,
    )

    @model_validator(mode="after")
    def _check_verification(self) -> "StudyCreate":
        controlled = self.model.to_model().aircraft.controlled_inputs
        check_inputs_recorded("StudyCreate", self.measurement, controlled)
        check_open_loop("StudyCreate", self.measurement)
        checked_verification(self.verification, "StudyCreate")
        return self


class SyntheticStudyCreate(SynthesizeRequest):
    """A challenge: data made as ``POST /v1/synthesize`` makes it, from a truth that the study
    keeps hidden until ``POST /v1/studies/{id}/reveal``, and the user's starting model."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "name": "Find the missing effect",
                    "truth": {"effects": [{"name": "unsteady_sidewash"}]},
                    "frequency_response": {"coherence": 0.9, "averages": 20, "seed": 7},
                    "model": {"aircraft": {"preset": "navion"}},
                }
            ]
        },
    )

    name: Name
    model: ModelSpec = Field(description="The user's starting model (iteration 0).")


class IterationRequest(BaseModel):
    """A change to the latest iteration's model, which is then fitted."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"add_effects": ["unsteady_sidewash"]},
                {"remove_effects": ["time_delay"], "free": ["Cn_r", "Cl_p"]},
                {"priors": {"Cn_r": {"mean": -0.09, "std": 0.02}}},
            ]
        },
    )

    add_effects: list[EffectSpec] = Field(
        default_factory=list,
        description="Effects to add, each not yet in the model: an effect spec, or just its "
        "name (default parameter values, the fit's start).",
    )
    remove_effects: list[str] = Field(
        default_factory=list, description="Names of effects of the model to remove."
    )
    free: list[str] | None = Field(
        None,
        description="Parameters to estimate, as in POST /v1/fit. Null: those of the latest "
        "iteration's fit, without the removed effects' parameters and with every parameter "
        "of the added effects; when the latest is iteration 0 (no fit yet), POST /v1/fit's "
        "default for the changed model.",
    )
    priors: dict[str, PriorSpec] | None = Field(
        None,
        description="Priors by parameter name, as in POST /v1/fit. Null: the latest "
        "iteration's, on the parameters still free.",
    )
    label: str | None = Field(
        None, max_length=200, description="What the change is, for the history; null: derived."
    )

    @field_validator("add_effects", mode="before")
    @classmethod
    def _names_as_specs(cls, value: Any) -> Any:
        if isinstance(value, list):
            return [{"name": v} if isinstance(v, str) else v for v in value]
        return value

    def apply_to(self, base: ModelSpec) -> ModelSpec:
        """``base`` with the effects removed and added; errors name ``add_effects[i]`` or
        ``remove_effects[i]`` (an effect already present, absent, listed twice, or in conflict
        with another)."""
        present = [e.name for e in base.effects]
        errors: list[tuple[Location, str, Any]] = [
            (("add_effects", i, "name"), f"effect {e.name!r} is already in the model", e.name)
            for i, e in enumerate(self.add_effects)
            if e.name in present
        ]
        for i, name in enumerate(self.remove_effects):
            if name not in present or name in self.remove_effects[:i]:
                why = "listed twice" if name in present else f"not in the model (it has {present})"
                errors.append((("remove_effects", i), f"effect {name!r} is {why}", name))
        if errors:
            raise invalid("IterationRequest", errors)
        kept = [e for e in base.effects if e.name not in self.remove_effects]
        effects = [e.model_dump() for e in (*kept, *self.add_effects)]
        try:
            return ModelSpec.model_validate(
                {"aircraft": base.aircraft.model_dump(), "effects": effects}
            )
        except ValidationError as err:
            raise _as_added(err, len(kept)) from err

    def describe(self) -> str:
        """The label of the change."""
        parts = [f"+{e.name}" for e in self.add_effects] + [f"-{n}" for n in self.remove_effects]
        return self.label or " ".join(parts) or "refit"


def _as_added(err: ValidationError, kept: int) -> ValidationError:
    """A model error at ``effects[j]`` as one at ``add_effects[j - kept]`` (the kept effects
    were valid together)."""
    errors: list[tuple[Location, str, Any]] = []
    for e in err.errors():
        loc = e["loc"]
        if loc[:1] == ("effects",) and len(loc) > 1 and isinstance(loc[1], int) and loc[1] >= kept:
            loc = ("add_effects", loc[1] - kept, *loc[2:])
        errors.append((loc, e["msg"], e.get("input")))
    return invalid("IterationRequest", errors)


class StudyDiagnoseRequest(BaseModel):
    """Options of the diagnosis of a study's latest model (its free set and priors are those of
    the latest iteration's fit)."""

    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"time_limit_s": 30.0}]}
    )

    effects: list[str] | None = Field(
        None, description="Candidate effects to try, as in POST /v1/diagnose; null: all."
    )
    replicates: list[Measurement] = Field(
        default_factory=list,
        max_length=MAX_REPLICATES,
        description="Other measurements of the study's test point, as in POST /v1/diagnose.",
    )
    replicate_records: bool = Field(
        True, description="Replicate across a time history's records, as in POST /v1/diagnose."
    )
    tolerance: ToleranceSpec = Field(
        default_factory=ToleranceSpec, description="The modelling tolerance, as in diagnose."
    )
    unknown: list[Literal[KNOWN_PROPERTIES]] = Field(  # type: ignore[valid-type]
        default_factory=list, description="Known properties to treat as unknown ('Ixz')."
    )
    time_limit_s: Real = Field(
        30.0, gt=0, le=120, description="Wall-clock budget of the whole diagnosis, s."
    )


# -- answers -------------------------------------------------------------------------------------
class Change(BaseModel):
    """What an iteration changed from its parent."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_CHANGE]})

    label: str = Field(description="For people: '+effect', '-effect', 'refit' or 'baseline'.")
    add_effects: list[str] = Field(description="Names of the effects added.")
    remove_effects: list[str] = Field(description="Names of the effects removed.")
    free: list[str] = Field(description="The parameters the fit estimated (empty: no fit).")
    priors: dict[str, PriorSpec] = Field(description="The priors of the fit.")


class RecordMatch(BaseModel):
    """An iteration's model against one of the study's verification records (POST /v1/verify
    with its defaults)."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_RECORD_MATCH]})

    record: int = Field(ge=0, description="Index of the record in the study's verification.")
    jrms: float = Field(
        description="CIFER's Jrms of the model on the record (as POST /v1/verify); <= 1 to 2 "
        "is a good match."
    )
    tic: dict[str, float] = Field(description="Theil's inequality coefficient per output.")
    worst_tic: float = Field(description="The largest Theil coefficient (<= 0.25-0.3: good).")
    worst_output: str = Field(description="The output with the largest Theil coefficient.")
    trim: dict[str, TrimOut] = Field(
        default_factory=dict,
        description="Per recorded input, the trim removed before the simulation and how it "
        "was found (stated by the record, the quiet stretch's mean, or the record's mean).",
    )


class IterationOut(BaseModel):
    """One step of a study."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_ITERATION]})

    number: int = Field(ge=0, description="0 (the starting model), 1, 2, ... in storage order.")
    parent: int | None = Field(
        description="The iteration whose model the change was applied to: the one before, "
        "unless two were requested at once; null for iteration 0."
    )
    created_at: datetime | None = Field(None, description="When it was stored (UTC).")
    change: Change = Field(description="What changed from the parent.")
    model: ModelSpec = Field(description="The model, every parameter's value; ready to POST.")
    parameters: dict[str, float] = Field(
        description="Every parameter of the model, flat ('Cn_r', 'unsteady_sidewash.F'), in "
        "its unit (per rad for derivatives; GET /v1/effects for effects)."
    )
    fit: FitResponse | None = Field(description="The fit, as POST /v1/fit; null for 0.")
    costs: Cost = Field(
        description="The model against the measurement: J (as POST /v1/compare) and the "
        "weighted chi-square; for iteration 0 the reduced chi-square divides by the number of "
        "residuals (no free parameter)."
    )
    failing_bands: list[FailingBandOut] = Field(description="Where the model fails, ranked.")
    diagnosis: DiagnoseResponse | None = Field(
        None,
        description="The diagnosis of this iteration's model (as POST /v1/diagnose), once "
        "asked for by POST /v1/studies/{id}/diagnose.",
    )
    verification: list[RecordMatch] = Field(
        default_factory=list,
        description="The model on each of the study's verification records, in their order "
        "(empty when the study has none): the time-domain error beside costs' frequency-domain "
        "one. Computed when the iteration is stored.",
    )


class StudyBase(BaseModel):
    """What every answer about a study says of it."""

    id: str = Field(description="The study's id.")
    name: str | None = Field(description="Its name.")
    created_at: datetime = Field(description="When it was created (UTC).")
    challenge: bool = Field(description="True when the data come from a hidden truth.")


class StudyOut(StudyBase):
    """A study, whole."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_STUDY]})

    revealed: bool = Field(description="True once a challenge's truth has been revealed.")
    measurement: dict[str, Any] = Field(description="The measurement as it was sent.")
    frequency_response: dict[str, Any] = Field(
        description="The measurement as the fits use it: a frequency_response measurement "
        "(estimated from the time histories, when those were sent)."
    )
    provenance: Provenance | None = Field(
        description="How frequency_response was estimated from the time histories sent: per "
        "channel, the indices of the records it was estimated from, and the estimation "
        "(records per input, windows, period, conditioning, inseparable frequencies). Null "
        "when a frequency response was sent (or for a study stored before provenance was kept)."
    )
    starting_model: ModelSpec = Field(description="The model the study started from.")
    verification: list[dict[str, Any]] = Field(
        default_factory=list,
        description="The verification records, as sent (each as POST /v1/verify's record).",
    )
    iterations: list[IterationOut] = Field(description="Every iteration, in order.")


class HistoryPoint(BaseModel):
    """The error of one iteration: a point of the "error falls" chart."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_POINT]})

    number: int = Field(description="The iteration.")
    parent: int | None = Field(description="The iteration it changed.")
    label: str = Field(description="What it changed.")
    J: float = Field(description="Overall J (mean of the channels'), dimensionless.")
    channels: dict[AnswerChannel, float] = Field(description="J per measured channel.")
    chi_square: float = Field(
        description="The weighted chi-square: the error the fit minimises, the diagnosis tests "
        "and the history charts. Adding an effect and refitting never raises it (nested "
        "models); J, coherence-weighted, may move the other way by a little."
    )
    reduced_chi_square: float = Field(
        description="chi_square per degree of freedom (about 1 within the noise); it can rise "
        "when an added parameter lowers chi_square by less than the reduced chi-square "
        "itself: then the F test says the parameter is not worth having."
    )
    verification: list[RecordMatch] = Field(
        default_factory=list,
        description="Jrms and worst Theil coefficient on each of the study's verification "
        "records (empty when it has none).",
    )


class History(BaseModel):
    """The error at each iteration, in order."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"study_id": EXAMPLE_STUDY["id"], "points": [EXAMPLE_POINT]}]
        }
    )

    study_id: str = Field(description="The study.")
    points: list[HistoryPoint] = Field(description="One per iteration.")


class StudyListItem(StudyBase):
    """One study of the list, with its latest error."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_LIST_ITEM]})

    iterations: int = Field(description="Number of iterations.")
    latest: HistoryPoint = Field(description="The latest iteration's error.")


class StudyList(BaseModel):
    """Studies, newest first."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"studies": [EXAMPLE_LIST_ITEM]}]})

    studies: list[StudyListItem] = Field(description="A page of studies.")


class Truth(BaseModel):
    """A challenge's hidden truth: the model that made the data, and how."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_TRUTH]})

    model: ModelSpec = Field(description="The truth model, every parameter's value.")
    recipe: dict[str, Any] = Field(
        description="The synthesis recipe: frequency_response or time_history, as in POST "
        "/v1/synthesize."
    )


class Reveal(BaseModel):
    """A challenge's truth, against the study's latest model."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "truth": EXAMPLE_TRUTH,
                    "latest_iteration": 2,
                    "missing_effects": [],
                    "extra_effects": [],
                    "parameters": {"time_delay.tau": {"truth": 0.08, "model": 0.0797}},
                }
            ]
        }
    )

    truth: Truth = Field(description="The model that made the data, and the recipe.")
    latest_iteration: int = Field(description="The iteration compared with the truth.")
    missing_effects: list[str] = Field(description="Effects of the truth the model lacks.")
    extra_effects: list[str] = Field(description="Effects of the model the truth lacks.")
    parameters: dict[str, dict[str, float]] = Field(
        description="Parameters of both, by name: {'truth': ..., 'model': ...}, in their unit."
    )

"""``/v1/studies``: requests turned into what the store keeps (a study's content, iteration 0,
the next iteration's fit and diagnosis) and the store's rows turned into answers.

Iteration 0 is the starting model compared with the measurement, unchanged. Every later one
applies a change (effects added or removed, a free set, priors) to the model of the latest
iteration and fits it (as ``POST /v1/fit``); it records the fitted model, the fit, the costs
(J of ``POST /v1/compare``, the fit's chi-square) and the failing bands. These functions never
open the store: the routes pass its rows in and store what they return.
"""

from datetime import UTC, datetime
from typing import Any

from pydantic import TypeAdapter

from app.identification.compare import compare_model
from app.identification.errors import MeasurementError
from app.identification.measurement import FrequencyMeasurement
from app.identification.study import chi_square
from app.identification.verification import verify
from app.physics.model import LateralModel
from app.schemas.compare import comparison_data
from app.schemas.diagnose import DiagnoseRequest
from app.schemas.fit import FitRequest, FitResponse, cost_data, fitted_model
from app.schemas.measurement import (
    FrequencyResponseMeasurement,
    Measurement,
    Provenance,
    measurement_data,
    provenance_data,
)
from app.schemas.model import ModelSpec
from app.schemas.study import (
    SCHEMA_VERSION,
    Change,
    HistoryPoint,
    IterationOut,
    IterationRequest,
    RecordMatch,
    Reveal,
    StudyCreate,
    StudyDiagnoseRequest,
    StudyListItem,
    StudyOut,
    SyntheticStudyCreate,
    Truth,
)
from app.schemas.study_document import StudyDocument
from app.schemas.trim import trim_data
from app.schemas.verification import VerificationRecord
from app.services import synthesize
from app.store import Iteration, IterationContent, Study, StudyContent, StudySummary

# -- what the store keeps ------------------------------------------------------------------------
_MEASUREMENT: TypeAdapter[Any] = TypeAdapter(Measurement)


def _measured(measurement_data: dict[str, Any]) -> FrequencyMeasurement:
    """A stored frequency response (:attr:`Study.measurement_data`) as the fits use it."""
    return FrequencyResponseMeasurement.model_validate(measurement_data).to_measurement()


def verification_matches(model: LateralModel, records: list[Any] | None) -> list[dict[str, Any]]:
    """``model`` on each stored verification record (:attr:`Study.verification`), as
    ``POST /v1/verify`` with its defaults: per record its Jrms, the Theil coefficient of each
    output, and the worst of them (:class:`RecordMatch` as plain data). A record the match
    cannot be computed on is a ``MeasurementError`` at ``verification.<i>.<field>``."""
    matches = []
    for i, data in enumerate(records or []):
        try:
            record = VerificationRecord.model_validate(data)
            found = verify(model, record.to_record(), trim=record.trim)
        except MeasurementError as err:  # located in the record: "record.p"
            _, _, within = (err.field or "").partition(".")
            raise MeasurementError(str(err), field=f"verification.{i}.{within}".rstrip("."),
                                   value=err.value) from err  # fmt: skip
        tic = {name: f.tic for name, f in found.outputs.items()}
        worst = max(tic, key=tic.__getitem__)
        trims = {name: trim_data(t) for name, t in found.trims.items()}
        matches.append({"record": i, "jrms": found.jrms, "tic": tic, "worst_tic": tic[worst],
                        "worst_output": worst, "trim": trims})  # fmt: skip
    return matches


def _with_verification(costs: dict[str, Any], model: LateralModel, study: Any) -> dict[str, Any]:
    """``costs`` with the model's :func:`verification_matches` on ``study``'s records (a
    :class:`Study` or :class:`StudyContent`), when it has any."""
    records = study.verification
    return {**costs, "verification": verification_matches(model, records)} if records else costs


def study_content(
    name: str | None,
    measurement: Any,
    model: ModelSpec,
    truth: Truth | None = None,
    revealed_at: datetime | None = None,
    verification: list[Any] | None = None,
) -> StudyContent:
    """What the store keeps of a study: the measurement as sent and as the fits use it (a
    frequency response) with its provenance (which records made which channel, and how; None
    for a frequency response sent), the starting model, and a challenge's truth (hidden until
    revealed)."""
    measured = measurement.to_measurement()
    unstated = model.aircraft.unstated  # left out, so that it stays unstated when read back
    return StudyContent(
        measurement=measurement.model_dump(mode="json", exclude_unset=True),
        measurement_data=measurement_data(measured),
        provenance=provenance_data(measured),
        starting_model=model.model_dump(mode="json", exclude={"aircraft": set(unstated)}),
        name=name,
        truth=None if truth is None else truth.model_dump(mode="json"),
        revealed_at=revealed_at,
        verification=verification or None,
    )


def baseline(content: StudyContent) -> IterationContent:
    """Iteration 0: the starting model, unchanged, against the measurement."""
    spec = ModelSpec.model_validate(content.starting_model)
    model = spec.to_model()
    measured = _measured(content.measurement_data)
    comparison = comparison_data(compare_model(model, measured))
    chi2, residuals = chi_square(model, measured)
    change = Change(label="baseline", add_effects=[], remove_effects=[], free=[], priors={})
    return IterationContent(
        change=change.model_dump(mode="json"),
        model=fitted_model(spec, model),
        parameters=model.parameter_values(),
        costs=_with_verification(cost_data(comparison, chi2, chi2 / residuals), model, content),
        failing_bands=comparison["failing_bands"],
    )


def new_study(request: StudyCreate) -> StudyContent:
    """What the store keeps of a new study (its iterations apart)."""
    records = [r.model_dump(mode="json", exclude_none=True) for r in request.verification]
    return study_content(request.name, request.measurement, request.model, verification=records)


def new_challenge(request: SyntheticStudyCreate) -> StudyContent:
    """What the store keeps of a challenge: the synthesised data, and the truth, hidden."""
    recipe = request.model_dump(mode="json", include={"frequency_response", "time_history"})
    made = synthesize.compute(request)
    truth = Truth(model=ModelSpec.model_validate(made["truth"]), recipe=_given(recipe))
    measurement = _MEASUREMENT.validate_python(made["measurement"])
    return study_content(request.name, measurement, request.model, truth)


def _given(recipe: dict[str, Any]) -> dict[str, Any]:
    return {kind: value for kind, value in recipe.items() if value is not None}


def fit_request(study: Study, request: IterationRequest) -> FitRequest:
    """The fit (``POST /v1/fit``'s body) of the latest iteration's model changed by ``request``.

    Raises
    ------
    pydantic.ValidationError
        At ``add_effects``, ``remove_effects``, ``free`` or ``priors`` (locations relative to
        the request), before anything is fitted.
    """
    base = study.iterations[-1]
    model = request.apply_to(ModelSpec.model_validate(base.model))
    free = _resolved_free(request, base)
    priors = _resolved_priors(request, base, free or [])
    body = {"model": model.model_dump(), "measurement": study.measurement_data, "free": free}
    return FitRequest.model_validate({**body, "priors": priors})


def _resolved_free(request: IterationRequest, base: Iteration) -> list[str] | None:
    """The free set (see ``IterationRequest.free``); None: the fit's default for the new model."""
    if request.free is not None:
        return request.free
    if not base.change["free"]:
        return None
    removed = set(request.remove_effects)
    kept = [n for n in base.change["free"] if n.rpartition(".")[0] not in removed]
    added = [f"{e.name}.{p}" for e in request.add_effects for p in e.to_effect().values]
    return kept + added


def _resolved_priors(request: IterationRequest, base: Iteration, free: list[str]) -> dict[str, Any]:
    """The priors (see ``IterationRequest.priors``), as JSON."""
    if request.priors is not None:
        return {name: p.model_dump() for name, p in request.priors.items()}
    return {name: p for name, p in base.change["priors"].items() if name in free}


def next_iteration(
    study: Study, request: IterationRequest, fitted: FitRequest, result: dict[str, Any]
) -> IterationContent:
    """The iteration that ``request`` makes: the ``result`` (``POST /v1/fit``'s answer) of the
    ``fitted`` request that :func:`fit_request` built."""
    change = Change(
        label=request.describe(),
        add_effects=[e.name for e in request.add_effects],
        remove_effects=request.remove_effects,
        free=list(result["estimates"]),
        priors=fitted.priors,
    )
    model = ModelSpec.model_validate(result["model"]).to_model()
    return IterationContent(
        change=change.model_dump(mode="json"),
        model=result["model"],
        parameters=model.parameter_values(),
        costs=_with_verification(result["after"], model, study),
        failing_bands=result["failing_bands_after"],
        fit=FitResponse.model_validate(result).model_dump(mode="json"),
        parent=study.iterations[-1].number,
    )


def diagnose_request(study: Study, request: StudyDiagnoseRequest) -> DiagnoseRequest:
    """``POST /v1/diagnose``'s body for the study's latest model, with that iteration's free
    set and priors (iteration 0: the default free set).

    Raises
    ------
    pydantic.ValidationError
        At ``effects`` (an unknown effect, or one that cannot be tried on the model).
    """
    latest = study.iterations[-1]
    unstated = ModelSpec.model_validate(study.starting_model).aircraft.unstated
    aircraft = {k: v for k, v in latest.model["aircraft"].items() if k not in unstated}
    body = {
        "model": {**latest.model, "aircraft": aircraft},
        "measurement": study.measurement_data,
        "free": latest.change["free"] or None,
        "priors": latest.change["priors"],
        **request.model_dump(),
    }
    return DiagnoseRequest.model_validate(body)


# -- answers from the store's rows ----------------------------------------------------------------
def _matches(costs: dict[str, Any]) -> list[RecordMatch]:
    return [RecordMatch.model_validate(m) for m in costs.get("verification", [])]


def iteration_out(row: Iteration) -> IterationOut:
    """The answer for a stored iteration."""
    out = IterationOut.model_validate(row, from_attributes=True)
    out.verification = _matches(row.costs)
    return out


def study_out(study: Study) -> StudyOut:
    """The answer for a stored study."""
    return StudyOut(
        id=study.id,
        name=study.name,
        created_at=study.created_at,
        challenge=study.truth is not None,
        revealed=study.revealed_at is not None,
        measurement=study.measurement,
        frequency_response=study.measurement_data,
        provenance=None
        if study.provenance is None
        else Provenance.model_validate(study.provenance),
        starting_model=ModelSpec.model_validate(study.starting_model),
        verification=study.verification or [],
        iterations=[iteration_out(i) for i in study.iterations],
    )


def history_point(row: Iteration) -> HistoryPoint:
    """The point of a stored iteration on the "error falls" chart."""
    costs = row.costs
    return HistoryPoint(
        number=row.number,
        parent=row.parent,
        label=row.change["label"],
        J=costs["J"],
        channels={name: c["J"] for name, c in costs["channels"].items()},
        chi_square=costs["chi_square"],
        reduced_chi_square=costs["reduced_chi_square"],
        verification=_matches(costs),
    )


def list_item(summary: StudySummary) -> StudyListItem:
    """The item of a stored study in the list."""
    study = summary.study
    return StudyListItem(
        id=study.id,
        name=study.name,
        created_at=study.created_at,
        challenge=summary.challenge,
        iterations=summary.iteration_count,
        latest=history_point(summary.latest),
    )


def reveal(study: Study) -> Reveal:
    """The truth of ``study`` (which must be a challenge) against its latest model."""
    assert study.truth is not None
    truth = Truth.model_validate(study.truth)
    latest = study.iterations[-1]
    truth_values = truth.model.to_model().parameter_values()
    in_truth = {e.name for e in truth.model.effects}
    in_model = {e["name"] for e in latest.model["effects"]}
    return Reveal(
        truth=truth,
        latest_iteration=latest.number,
        missing_effects=sorted(in_truth - in_model),
        extra_effects=sorted(in_model - in_truth),
        parameters={
            name: {"truth": truth_values[name], "model": value}
            for name, value in latest.parameters.items()
            if name in truth_values
        },
    )


# -- the export document -------------------------------------------------------------------------
def document(study: Study) -> dict[str, Any]:
    """The export document (:class:`StudyDocument`) of a stored study, as plain data."""
    iterations = [iteration_out(i).model_dump(mode="json") for i in study.iterations]
    return {
        "schema_version": SCHEMA_VERSION,
        "name": study.name,
        "created_at": study.created_at.isoformat(),
        "measurement": study.measurement,
        "provenance": study.provenance,
        "starting_model": study.starting_model,
        "verification": study.verification or [],
        "iterations": iterations,
        "truth": study.truth if study.revealed_at is not None else None,
    }


def imported(document: StudyDocument) -> tuple[StudyContent, list[IterationContent]]:
    """What the store keeps of an imported document (the frequency response and its provenance
    re-derived from the measurement)."""
    revealed = None if document.truth is None else datetime.now(UTC)  # its holder knows it
    records = [r.model_dump(mode="json", exclude_none=True) for r in document.verification]
    study = study_content(
        document.name, document.measurement, document.starting_model, document.truth, revealed,
        records,
    )  # fmt: skip
    return study, [_content(item, study) for item in document.iterations]


def _content(item: IterationOut, study: StudyContent) -> IterationContent:
    data = item.model_dump(mode="json")
    model = item.model.to_model()
    return IterationContent(
        change=data["change"],
        model=data["model"],
        parameters=data["parameters"],
        costs=_with_verification(data["costs"], model, study),
        failing_bands=data["failing_bands"],
        fit=data["fit"],
        diagnosis=data["diagnosis"],
        parent=data["parent"],
    )

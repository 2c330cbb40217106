"""Studies: a measurement, a starting model and the iterations that improve it, persisted."""

import contextlib
import logging
from collections.abc import Callable
from typing import Annotated, Any

from fastapi import (
    APIRouter,
    Body,
    Depends,
    HTTPException,
    Query,
    Request,
    Response,
    UploadFile,
    status,
)  # fmt: skip
from fastapi.concurrency import run_in_threadpool
from pydantic import Field

from app.api import auth, limits, offload, progress
from app.api.deps import StoreDep
from app.api.documented import RETRY_AFTER
from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.api.uploads import MULTIPART, MeasurementUpload, body_errors, records_of
from app.api.workers import in_worker
from app.config import get_settings
from app.schemas.study import (
    History,
    IterationOut,
    IterationRequest,
    Name,
    Reveal,
    StudyCreate,
    StudyDiagnoseRequest,
    StudyList,
    StudyOut,
    SyntheticStudyCreate,
)
from app.schemas.study_document import StudyDocument
from app.services import budgets
from app.services import studies as service
from app.services.diagnose import compute as diagnose
from app.services.fit import compute as fit
from app.store import Store, StudyContent

STORE_UNAVAILABLE: dict[int | str, dict[str, Any]] = {
    503: {
        "description": "The study store is down or hung; or no slot of MAX_CONCURRENT_HEAVY "
        "freed in time (an iteration, a diagnosis, a large body), or the worker handling a "
        "large body ran past WORKER_TIME_LIMIT_S: retry after Retry-After.",
        "headers": RETRY_AFTER,
    }
}


router = APIRouter(
    route_class=StrictJSONRoute,
    prefix="/v1/studies",
    tags=["studies"],
    dependencies=[Depends(auth.caller)],
    responses={**auth.UNAUTHORIZED, **STORE_UNAVAILABLE},
)
logger = logging.getLogger(__name__)
NOT_FOUND: dict[int | str, dict[str, Any]] = {404: {"description": "No study has this id."}}


def _created(store: Store, content: StudyContent) -> StudyOut:
    study = store.create_study(content, [service.baseline(content)])
    return service.study_out(study)


@router.post("", status_code=status.HTTP_201_CREATED, summary="Create a study")
def create_study(request: StudyCreate, store: StoreDep) -> StudyOut:
    """Store the measurement and the starting model, with iteration 0: the starting model
    compared with the measurement."""
    return _created(store, service.new_study(request))


class StudyUpload(MeasurementUpload):
    """A multipart form: the study's name, the starting model as JSON text, the measurement
    as CSV file(s) with its options, and optional verification records."""

    name: Name
    verification: list[UploadFile] = Field(
        default_factory=list,
        description="Time-history records held out of the fit (CSV, one record per file, as "
        "the measurement's): every iteration is simulated on each and compared with it, as "
        "the JSON body's verification.",
    )


@router.post(
    "/upload",
    status_code=status.HTTP_201_CREATED,
    summary="Create a study from an uploaded CSV measurement",
)
def create_study_from_upload(form: Annotated[StudyUpload, MULTIPART], store: StoreDep) -> StudyOut:
    """As POST /v1/studies, with the measurement uploaded as CSV (multipart form) and stored
    as ingested: time histories stay time histories."""
    parsed = form.parsed()
    with body_errors():
        verification = records_of(form.verification, "verification")
        request = StudyCreate(name=form.name, measurement=parsed.measurement, model=parsed.model,
                              verification=verification)  # fmt: skip
    return _created(store, service.new_study(request))


@router.post("/synthetic", status_code=status.HTTP_201_CREATED, summary="Create a challenge")
def create_challenge(request: SyntheticStudyCreate, store: StoreDep) -> StudyOut:
    """A study of data synthesised from a truth model (as POST /v1/synthesize); the truth is
    stored but not returned until POST /v1/studies/{id}/reveal."""
    return _created(store, service.new_challenge(request))


@router.post("/import", status_code=status.HTTP_201_CREATED, summary="Import a study")
def import_study(document: StudyDocument, store: StoreDep) -> StudyOut:
    """Store a study exported by GET /v1/studies/{id}/export, as a new study."""
    study, iterations = service.imported(document)
    return service.study_out(store.create_study(study, iterations))


@router.get("", summary="List studies")
def list_studies(
    store: StoreDep,
    limit: Annotated[int, Query(ge=1, le=1000, description="Studies per page.")] = 100,
    offset: Annotated[int, Query(ge=0, le=2**63 - 1, description="Studies to skip.")] = 0,
) -> StudyList:
    """Studies, newest first, each with its latest iteration's error."""
    summaries = store.list_studies(limit=limit, offset=offset)
    return StudyList(studies=[service.list_item(s) for s in summaries])


@router.get("/{study_id}", response_model=StudyOut, responses=NOT_FOUND, summary="Get a study")
async def get_study(study_id: str, store: StoreDep, http: Request) -> Response:
    """The study, whole: measurement, starting model and every iteration."""

    def rendered() -> FastJSONResponse:
        return FastJSONResponse(
            service.study_out(store.get_study(study_id)).model_dump(mode="json")
        )

    return await _rendered_where_it_costs_least(study_id, store, http, rendered)


@router.delete(
    "/{study_id}", status_code=status.HTTP_204_NO_CONTENT, responses=NOT_FOUND, summary="Delete"
)
def delete_study(study_id: str, store: StoreDep) -> Response:
    """Delete the study and its iterations."""
    store.delete_study(study_id)
    return Response(status_code=status.HTTP_204_NO_CONTENT)


@router.post(
    "/{study_id}/iterations",
    status_code=status.HTTP_201_CREATED,
    responses=NOT_FOUND,
    summary="Change the model and refit",
)
def add_iteration(study_id: str, request: IterationRequest, store: StoreDep) -> IterationOut:
    """Apply the change to the latest iteration's model, fit it (as POST /v1/fit), and store
    the result as the next iteration."""
    study = store.get_study(study_id)
    with body_errors():
        fitting = service.fit_request(study, request)
    budgets.check_fit_budget(fitting)
    with limits.heavy("fit", fitting.time_limit_s) as time_limit_s:
        result = fit(fitting.model_copy(update={"time_limit_s": time_limit_s}))
    content = service.next_iteration(study, request, fitting, result)
    return service.iteration_out(store.add_iteration(study_id, content))


@router.post(
    "/{study_id}/diagnose",
    response_model=IterationOut,
    responses={**NOT_FOUND, **progress.STREAMED},
    summary="Diagnose the latest model",
)
def diagnose_latest(
    study_id: str,
    store: StoreDep,
    http: Request,
    request: Annotated[StudyDiagnoseRequest | None, Body()] = None,
) -> Any:
    """Diagnose the latest iteration's model (as POST /v1/diagnose, with that iteration's
    free set and priors) and store the diagnosis on that iteration. With ``Accept:
    application/x-ndjson`` the answer is a stream of progress events, then the iteration;
    closing the connection cancels the diagnosis and stores nothing."""
    study = store.get_study(study_id)
    with body_errors():
        diagnosing = service.diagnose_request(study, request or StudyDiagnoseRequest())
    budgets.check_diagnosis_budget(diagnosing)
    number = study.iterations[-1].number
    slot = contextlib.ExitStack()
    time_limit_s = slot.enter_context(limits.heavy("diagnosis", diagnosing.time_limit_s))

    def diagnosed(told: progress.Progress | None = None) -> IterationOut:
        found = diagnose(diagnosing.model_copy(update={"time_limit_s": time_limit_s}), told)
        return service.iteration_out(store.set_diagnosis(study_id, number, found))

    if progress.wants_progress(http):
        return progress.stream(
            http, lambda told: diagnosed(told).model_dump(mode="json"), slot.close
        )
    with slot:
        return diagnosed()


@router.get("/{study_id}/history", responses=NOT_FOUND, summary="The error at each iteration")
def history(study_id: str, store: StoreDep) -> History:
    """J overall and per channel and the reduced chi-square of every iteration, in order: the
    data of the "error falls" chart."""
    points = [service.history_point(row) for row in store.history(study_id)]
    return History(study_id=study_id, points=points)


@router.get(
    "/{study_id}/export", response_model=StudyDocument, responses=NOT_FOUND, summary="Export"
)
async def export_study(study_id: str, store: StoreDep, http: Request) -> Response:
    """The whole study as one JSON document (schema_version 1) that POST /v1/studies/import
    takes back; a challenge's truth only once revealed."""

    def rendered() -> FastJSONResponse:
        return FastJSONResponse(service.document(store.get_study(study_id)))

    return await _rendered_where_it_costs_least(study_id, store, http, rendered)


async def _rendered_where_it_costs_least(
    study_id: str, store: Store, http: Request, rendered: Callable[[], Response]
) -> Response:
    """``rendered()`` on a request thread, or the whole request answered by a worker process
    when the study's stored measurements reach ``OFFLOAD_BODY_BYTES``: decoding and rendering
    megabytes of JSON would hold this process's interpreter (8 GETs of a 29 MB study at once
    held ``/livez`` for 2.2 s), as a large body's decoding would."""
    if not in_worker():
        size = await run_in_threadpool(store.stored_size, study_id)  # a 404 when not found
        if size >= get_settings().offload_body_bytes:
            return await offload.by_a_worker(http)
    return await run_in_threadpool(rendered)


@router.post(
    "/{study_id}/reveal",
    responses={**NOT_FOUND, 409: {"description": "The study is not a challenge."}},
    summary="Reveal a challenge's truth",
)
def reveal(study_id: str, store: StoreDep) -> Reveal:
    """The truth model and recipe of a challenge, against the study's latest model."""
    study = store.reveal(study_id)
    if study.truth is None:
        raise HTTPException(status.HTTP_409_CONFLICT, f"study {study_id!r} is not a challenge")
    return service.reveal(study)

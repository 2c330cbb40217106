"""Which physical effect does the model miss?"""

import contextlib
from typing import Annotated, Any

from fastapi import APIRouter, Body, Request

from app.api import limits, progress
from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.schemas.diagnose import EXAMPLE_REQUESTS, DiagnoseRequest, DiagnoseResponse
from app.services import budgets
from app.services.diagnose import compute

router = APIRouter(route_class=StrictJSONRoute, tags=["identification"])


@router.post(
    "/v1/diagnose",
    response_model=DiagnoseResponse,
    response_class=FastJSONResponse,
    responses=progress.STREAMED,
    summary="Find the physical effect the model misses",
)
def diagnose(
    request: Annotated[DiagnoseRequest, Body(openapi_examples=EXAMPLE_REQUESTS)],
    http: Request,
) -> Any:
    """Fit the model, then refit it with each candidate effect of the catalog added: the drop
    in chi-square with a likelihood-ratio or F test (Bonferroni-corrected), Delta BIC,
    identifiability against the free parameters, plausibility, a ranking and a verdict in
    words; missing_effect is null when nothing is significant. With ``Accept:
    application/x-ndjson`` the answer is a stream of progress events, then the diagnosis;
    closing the connection cancels it."""
    budgets.check_diagnosis_budget(request)
    slot = contextlib.ExitStack()
    time_limit_s = slot.enter_context(limits.heavy("diagnosis", request.time_limit_s))
    limited = request.model_copy(update={"time_limit_s": time_limit_s})
    if progress.wants_progress(http):
        return progress.stream(http, lambda told: compute(limited, told), slot.close)
    with slot:
        return FastJSONResponse(compute(limited))

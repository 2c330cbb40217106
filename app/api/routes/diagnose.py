"""Which physical effect does the model miss?"""

from typing import Annotated

from fastapi import APIRouter, Body

from app.api import limits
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
    summary="Find the physical effect the model misses",
)
def diagnose(
    request: Annotated[DiagnoseRequest, Body(openapi_examples=EXAMPLE_REQUESTS)],
) -> FastJSONResponse:
    """Fit the model, then refit it with each candidate effect of the catalog added: the drop
    in chi-square with a likelihood-ratio or F test (Bonferroni-corrected), Delta BIC,
    identifiability against the free parameters, plausibility, a ranking and a verdict in
    words; missing_effect is null when nothing is significant."""
    budgets.check_diagnosis_budget(request)
    with limits.heavy("diagnosis", request.time_limit_s) as time_limit_s:
        return FastJSONResponse(compute(request.model_copy(update={"time_limit_s": time_limit_s})))

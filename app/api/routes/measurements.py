"""Measurements: frequency responses estimated from flight-test time histories."""

from typing import Annotated

from fastapi import APIRouter, Body

from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.schemas.measurement import (
    EXAMPLE_ESTIMATE_REQUESTS,
    EstimateRequest,
    EstimateResponse,
)
from app.services.measurements import compute

router = APIRouter(route_class=StrictJSONRoute, prefix="/v1/measurements", tags=["measurements"])


@router.post(
    "/estimate",
    response_model=EstimateResponse,
    response_class=FastJSONResponse,
    summary="Estimate frequency responses from time histories",
)
def estimate(
    request: Annotated[EstimateRequest, Body(openapi_examples=EXAMPLE_ESTIMATE_REQUESTS)],
) -> FastJSONResponse:
    """Conditioned estimates of every pair and their partial coherences (composite Hann
    windows, or the exact transform of whole periods, pooled over the records) on a log-spaced
    grid, with per-point standard deviations, the points dropped for low coherence and how the
    estimate was made; the answer's measurement can be POSTed to /v1/compare as it is. The body
    is ``{"measurement": {"kind": "time_history", ...}}``, as /v1/compare and /v1/fit take it,
    or the time history itself (``{"kind": "time_history", ...}``)."""
    return FastJSONResponse(compute(request))

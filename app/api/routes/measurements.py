"""Measurements: frequency responses estimated from flight-test time histories."""

from fastapi import APIRouter

from app.api.responses import FastJSONResponse
from app.schemas.measurement import EstimateResponse, TimeHistoryMeasurement
from app.services.measurements import compute

router = APIRouter(prefix="/v1/measurements", tags=["measurements"])


@router.post(
    "/estimate",
    response_model=EstimateResponse,
    response_class=FastJSONResponse,
    summary="Estimate frequency responses from time histories",
)
def estimate(request: TimeHistoryMeasurement) -> FastJSONResponse:
    """H1 estimates and coherences (Hann window, 50 % overlap, averaged over the records) on a
    log-spaced grid, with per-point standard deviations and the points dropped for low
    coherence; the answer's measurement can be POSTed to /v1/compare as it is."""
    return FastJSONResponse(compute(request))

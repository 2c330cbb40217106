"""How far a model is from a measurement, and where it fails."""

from typing import Annotated

from fastapi import APIRouter, Body

from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.api.uploads import MULTIPART, MeasurementUpload
from app.schemas.compare import EXAMPLE_REQUESTS, CompareRequest, CompareResponse
from app.services.compare import compute

router = APIRouter(route_class=StrictJSONRoute, prefix="/v1/compare", tags=["measurements"])


@router.post(
    "",
    response_model=CompareResponse,
    response_class=FastJSONResponse,
    summary="Compare a model with a measurement",
)
def compare(
    request: Annotated[CompareRequest, Body(openapi_examples=EXAMPLE_REQUESTS)],
) -> FastJSONResponse:
    """Cost J per channel and overall, RMS and largest errors, residuals at every frequency,
    the bands where the model fails beyond the measurement's noise (with the nearby mode), and
    a verdict. J <= 100 is usually acceptable, J <= 50 nearly indistinguishable."""
    return FastJSONResponse(compute(request))


@router.post(
    "/upload",
    response_model=CompareResponse,
    response_class=FastJSONResponse,
    summary="Compare a model with an uploaded CSV measurement",
)
def compare_upload(form: Annotated[MeasurementUpload, MULTIPART]) -> FastJSONResponse:
    """As POST /v1/compare, with the measurement uploaded as CSV (multipart form)."""
    return FastJSONResponse(compute(form.parsed()))

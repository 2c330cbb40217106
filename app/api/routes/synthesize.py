"""Synthetic measurements from a truth model."""

from fastapi import APIRouter

from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.schemas.synthesize import SynthesizeRequest, SynthesizeResponse
from app.services.synthesize import compute

router = APIRouter(route_class=StrictJSONRoute, tags=["measurements"])


@router.post(
    "/v1/synthesize",
    response_model=SynthesizeResponse,
    response_class=FastJSONResponse,
    summary="Make a measurement from a truth model",
)
def synthesize(request: SynthesizeRequest) -> FastJSONResponse:
    """A noisy frequency response or time histories from the truth model; same seed, same data."""
    return FastJSONResponse(compute(request))

"""A model's time-domain match to a measured manoeuvre."""

from fastapi import APIRouter

from app.api import limits
from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.schemas.verification import VerifyRequest, VerifyResponse
from app.services.verification import compute

router = APIRouter(route_class=StrictJSONRoute, tags=["time domain"])


@router.post(
    "/v1/verify",
    response_model=VerifyResponse,
    response_class=FastJSONResponse,
    summary="Verify a model against a measured manoeuvre",
)
def verify(request: VerifyRequest) -> FastJSONResponse:
    """Simulates the model with the record's inputs; per-output bias (and drift), CIFER's Jrms,
    Theil's coefficient per output, the residuals and a verdict (Jrms <= 1-2, TIC <= 0.25-0.3
    good)."""
    with limits.heavy("simulation"):
        return FastJSONResponse(compute(request))

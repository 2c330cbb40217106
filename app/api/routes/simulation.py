"""A model's time response to measured inputs."""

from fastapi import APIRouter

from app.api import limits
from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.schemas.simulation import SimulateRequest, SimulateResponse
from app.services.simulation import compute

router = APIRouter(route_class=StrictJSONRoute, tags=["time domain"])


@router.post(
    "/v1/simulate",
    response_model=SimulateResponse,
    response_class=FastJSONResponse,
    summary="Simulate a model's response to measured inputs",
)
def simulate(request: SimulateRequest) -> FastJSONResponse:
    """The outputs beta, p, r, phi, ay from trim for the given aileron and rudder inputs, with
    the method used and its accuracy."""
    with limits.heavy("simulation"):
        return FastJSONResponse(compute(request))

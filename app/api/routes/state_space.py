"""A model as a state-space system, for simulators and control design."""

from fastapi import APIRouter

from app.api import limits
from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.schemas.state_space import StateSpaceRequest, StateSpaceResponse
from app.services.state_space import compute

router = APIRouter(route_class=StrictJSONRoute, tags=["time domain"])


@router.post(
    "/v1/models/state-space",
    response_model=StateSpaceResponse,
    response_class=FastJSONResponse,
    summary="Export a model as A, B, C, D",
)
def state_space(request: StateSpaceRequest) -> FastJSONResponse:
    """python-control's A, B, C, D with named states, inputs and outputs: exact for a constant
    airframe with rational channel filters; otherwise fitted over the given band, with its
    worst error in dB and deg."""
    with limits.heavy("simulation"):
        return FastJSONResponse(compute(request))

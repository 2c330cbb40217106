"""Bode data and modes of an aircraft under several models."""

from typing import Annotated

from fastapi import APIRouter, Body, Request, Response
from fastapi.concurrency import run_in_threadpool

from app.api import offload
from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.api.workers import in_worker
from app.config import get_settings
from app.schemas.frequency_response import (
    EXAMPLE_REQUESTS,
    PAIRS,
    FrequencyResponse,
    FrequencyResponseRequest,
)
from app.services import budgets
from app.services.frequency_response import compute

router = APIRouter(route_class=StrictJSONRoute, tags=["frequency response"])


@router.post(
    "/v1/frequency-response",
    response_model=FrequencyResponse,
    response_class=FastJSONResponse,
    summary="Bode data and modes per model",
)
async def frequency_response(
    request: Annotated[FrequencyResponseRequest, Body(openapi_examples=EXAMPLE_REQUESTS)],
    http: Request,
) -> Response:
    """Frequency response of every output (beta, p, r, phi, ay) to every input (aileron,
    rudder), and the lateral modes, of the aircraft under each model (default: the seed's
    steady and unsteady models)."""
    points, models = request.frequency.omega_rad_s().size, len(request.to_models())
    pairs = len(PAIRS) if request.pairs is None else len(set(request.pairs))
    budgets.check_frequency_response_budget(points, models, pairs)
    if points * models * pairs >= get_settings().offload_answer_points and not in_worker():
        return await offload.by_a_worker(http)
    return await run_in_threadpool(lambda: FastJSONResponse(compute(request)))

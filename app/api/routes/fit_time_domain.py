"""Estimate a model's parameters from time histories by output error."""

from typing import Annotated

from fastapi import APIRouter, Body

from app.api import limits
from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.schemas.fit_time_domain import (
    EXAMPLE_REQUESTS,
    TimeDomainFitRequest,
    TimeDomainFitResponse,
)
from app.services import budgets
from app.services.fit_time_domain import compute

router = APIRouter(route_class=StrictJSONRoute, tags=["identification"])


@router.post(
    "/v1/fit/time-domain",
    response_model=TimeDomainFitResponse,
    response_class=FastJSONResponse,
    summary="Fit a model's parameters to time histories (output error)",
)
def fit_time_domain(
    request: Annotated[TimeDomainFitRequest, Body(openapi_examples=EXAMPLE_REQUESTS)],
) -> FastJSONResponse:
    """Output error: the measured surfaces drive the model's exact simulation, a bias per
    output and record is eliminated, each output is weighted by its noise variance estimated
    from the residuals; estimates with Cramer-Rao standard errors corrected for coloured
    residuals, the trims and biases used, and a convergence status. Inputs correlated by
    feedback need no separation."""
    budgets.check_time_domain_fit_budget(request)
    with limits.heavy("fit", request.time_limit_s) as time_limit_s:
        return FastJSONResponse(compute(request.model_copy(update={"time_limit_s": time_limit_s})))

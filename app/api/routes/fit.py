"""Estimate a model's parameters from a measurement."""

from typing import Annotated

from fastapi import APIRouter, Body

from app.api import limits
from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.schemas.fit import EXAMPLE_REQUESTS, FitRequest, FitResponse
from app.services import budgets
from app.services.fit import compute

router = APIRouter(route_class=StrictJSONRoute, tags=["identification"])


@router.post(
    "/v1/fit",
    response_model=FitResponse,
    response_class=FastJSONResponse,
    summary="Fit a model's parameters to a measurement",
)
def fit(
    request: Annotated[FitRequest, Body(openapi_examples=EXAMPLE_REQUESTS)],
) -> FastJSONResponse:
    """Weighted least squares on log-magnitude and phase residuals: estimates with Cramer-Rao
    standard errors, insensitivities, correlation, prior tensions, the cost (J and chi-square)
    and failing bands before and after, the fitted model, and a convergence status; a fit that
    does not converge returns its best point."""
    budgets.check_fit_budget(request)
    with limits.heavy("fit", request.time_limit_s) as time_limit_s:
        return FastJSONResponse(compute(request.model_copy(update={"time_limit_s": time_limit_s})))

"""Design the next manoeuvre: orthogonal optimised multisines."""

from typing import Annotated, Literal

from fastapi import APIRouter, Body, Header, Query
from fastapi.responses import Response

from app.api import limits
from app.api.responses import FastJSONResponse
from app.api.strict_json import StrictJSONRoute
from app.schemas.input_design import EXAMPLE_REQUESTS, InputDesignRequest, InputDesignResponse
from app.services import budgets
from app.services.input_design import compute, csv_text

router = APIRouter(route_class=StrictJSONRoute, tags=["identification"])

CSV = {"content": {"text/csv": {"example": "t,delta_a,delta_r\n0.0,0.0,0.0\n"}}}


@router.post(
    "/v1/input-design",
    response_model=InputDesignResponse,
    response_class=FastJSONResponse,
    responses={200: CSV},
    summary="Design orthogonal optimised multisines for the next manoeuvre",
)
def input_design(
    request: Annotated[InputDesignRequest, Body(openapi_examples=EXAMPLE_REQUESTS)],
    format: Annotated[
        Literal["json", "csv"] | None,
        Query(
            description="csv: the inputs only, as t,<surface>... (s, rad); default json, or "
            "csv when the Accept header asks for text/csv."
        ),
    ] = None,
    accept: Annotated[str | None, Header(include_in_schema=False)] = None,
) -> Response:
    """Orthogonal multisines per surface, their power placed to minimise the predicted
    Cramer-Rao bounds of the parameters to resolve and their phases for a low peak factor,
    scaled into the response limits; the simulated excursions and the predicted bounds
    beside those of a linear chirp of the same length and peak."""
    budgets.check_input_design_budget(request)
    with limits.heavy("simulation"):
        answer = compute(request)
    wants_csv = format == "csv" or (format is None and "text/csv" in (accept or ""))
    if wants_csv:
        return Response(csv_text(answer), media_type="text/csv")
    return FastJSONResponse(answer)

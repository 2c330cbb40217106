"""Each service's answer, built as plain data by the builders beside its response model
(``app/schemas``), is an instance of that model: validated here directly, on every request
example of the OpenAPI, not only through the route's ``response_model``."""

import pytest
from pydantic import BaseModel

from app.schemas import compare, diagnose, fit, fit_time_domain, frequency_response, input_design
from app.services import compare as compare_service
from app.services import diagnose as diagnose_service
from app.services import fit as fit_service
from app.services import fit_time_domain as fit_time_domain_service
from app.services import frequency_response as frequency_response_service
from app.services import input_design as input_design_service

CASES = [
    (
        frequency_response,
        "FrequencyResponseRequest",
        frequency_response_service,
        "FrequencyResponse",
    ),
    (compare, "CompareRequest", compare_service, "CompareResponse"),
    (fit, "FitRequest", fit_service, "FitResponse"),
    (diagnose, "DiagnoseRequest", diagnose_service, "DiagnoseResponse"),
    (fit_time_domain, "TimeDomainFitRequest", fit_time_domain_service, "TimeDomainFitResponse"),
    (input_design, "InputDesignRequest", input_design_service, "InputDesignResponse"),
]
"""(schema module, request model, service module, response model)."""

EXAMPLES = [
    pytest.param(schemas, request, service, response, example["value"], id=f"{response}-{name}")
    for schemas, request, service, response in CASES
    for name, example in schemas.EXAMPLE_REQUESTS.items()
]


@pytest.mark.parametrize(
    ("schemas", "request_model", "service", "response_model", "body"), EXAMPLES
)
def test_every_answer_validates_as_its_response_model(
    schemas, request_model, service, response_model, body
):
    request = getattr(schemas, request_model).model_validate(body)
    answer = service.compute(request)
    model: type[BaseModel] = getattr(schemas, response_model)
    validated = model.model_validate(answer)
    assert set(validated.model_dump()) >= {k for k, v in answer.items() if v is not None}

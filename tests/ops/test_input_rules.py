"""No input gives a 5xx or a body that is not JSON (issue 13, part 2), in process: lone
surrogates, overflowing numbers, extreme sample spacings, deep nesting, duplicate keys,
booleans as numbers, and library messages, each a 422 in the user's terms."""

import copy
import importlib
import json
from collections.abc import Iterator
from pkgutil import iter_modules
from typing import Any

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.routing import APIRoute
from fastapi.testclient import TestClient
from pydantic import BaseModel, model_validator

from app.api import errors, routes
from app.api.strict_json import StrictJSONRoute
from app.main import app
from app.schemas import json_text
from app.schemas.compare import EXAMPLE_REQUESTS as COMPARE_EXAMPLES
from app.schemas.fit import EXAMPLE_REQUESTS as FIT_EXAMPLES

client = TestClient(app, raise_server_exceptions=False)
COMPARE = COMPARE_EXAMPLES["frequency_response"]["value"]
FIT = FIT_EXAMPLES["fit"]["value"]
OPENAPI = json.loads(json.dumps(app.openapi()))


def post_raw(path: str, body: bytes) -> Any:
    response = client.post(path, content=body, headers={"content-type": "application/json"})
    assert response.status_code == 422, response.text
    return response.json()["detail"]


def sweep_time_history(spacing_s: float, samples: int = 400) -> dict[str, Any]:
    t = np.arange(samples) * spacing_s
    u = np.sin(np.linspace(0.0, 60.0, samples) * np.linspace(0.1, 1.0, samples))
    record = {"t": t.tolist(), "delta_a": (0.02 * u).tolist(), "p": (0.1 * np.roll(u, 3)).tolist()}
    return {"kind": "time_history", "records": [record]}


# -- the JSON text --------------------------------------------------------------------------------
@pytest.mark.parametrize("path", ["/v1/frequency-response", "/v1/studies", "/v1/compare"])
def test_a_lone_surrogate_in_a_string_is_a_422_json_invalid(path):
    [error] = post_raw(path, b'{"name": "\\ud800", "aircraft": {"preset": "\\udfff x"}}')

    assert error["type"] == "json_invalid"
    assert "lone UTF-16 surrogate" in error["msg"]


def test_a_surrogate_pair_is_a_character_not_an_error():
    assert json_text.loads(b'{"name": "\\ud83d\\ude00"}') == {"name": "\U0001f600"}
    assert json_text.loads('"\\\\ud800"') == "\\ud800"  # an escaped backslash, then text


def test_a_422_whose_message_holds_a_surrogate_is_still_json():
    detail = [{"loc": ["body"], "msg": "unknown preset '\ud800'", "input": "\udfff"}]

    response = errors.unprocessable(detail)

    body = json.loads(bytes(response.body))
    assert body["detail"][0]["msg"] == "unknown preset '\\ud800'"
    assert body["detail"][0]["input"] == "\\udfff"


def test_a_duplicate_key_is_a_422_naming_it():
    body = b'{"aircraft": {"preset": "navion", "mass": -1, "mass": 91.55}}'

    [error] = post_raw("/v1/frequency-response", body)

    assert error["type"] == "json_invalid"
    assert 'duplicate key "mass"' in error["msg"]


@pytest.mark.parametrize("depth", [json_text.MAX_DEPTH + 1, 10_000, 1_000_000])
def test_a_body_nested_too_deep_is_a_422(depth):
    body = b'{"aircraft": ' + b"[" * depth + b"]" * depth + b"}"

    [error] = post_raw("/v1/frequency-response", body)

    assert error["type"] == "json_invalid"
    assert f"nested deeper than {json_text.MAX_DEPTH} levels" in error["msg"]


def test_nesting_up_to_the_limit_is_decoded_and_brackets_in_strings_do_not_count():
    deep = "[" * json_text.MAX_DEPTH + "]" * json_text.MAX_DEPTH
    assert json_text.loads(deep) is not None
    assert json_text.loads(json.dumps({"name": "[" * 10_000})) == {"name": "[" * 10_000}


def test_a_multipart_model_nested_10000_deep_is_a_422_at_the_model():
    model = '{"aircraft": ' + "[" * 10_000 + "]" * 10_000 + "}"
    files = [("measurement", ("fr.csv", "omega_rad_s,channel,mag_db,phase_deg\n", "text/csv"))]

    response = client.post("/v1/compare/upload", data={"model": model}, files=files)

    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "model"]
    assert "nested deeper than" in error["msg"]


def test_every_api_route_decodes_its_body_strictly():
    modules = [
        importlib.import_module(f"app.api.routes.{m.name}") for m in iter_modules(routes.__path__)
    ]
    api_routes = [r for m in modules for r in m.router.routes if isinstance(r, APIRoute)]
    assert len(api_routes) > 20
    assert [r.path for r in api_routes if not isinstance(r, StrictJSONRoute)] == []


# -- numbers --------------------------------------------------------------------------------------
@pytest.mark.parametrize("path", ["/v1/compare", "/v1/studies"])
def test_a_measurement_of_1e308_is_a_422_not_infinity_or_a_500(path):
    body = copy.deepcopy(COMPARE)
    body["measurement"] = {
        "kind": "frequency_response",
        "omega_rad_s": [1.0, 2.0, 3.0],
        "channels": {"r": {"real": [1e308] * 3, "imag": [1e308] * 3}},
    }

    response = client.post(path, json=body)

    assert response.status_code == 422, response.text
    assert "Infinity" not in response.text
    [error] = response.json()["detail"]
    assert error["loc"][-3:] == ["r", "real", 0]
    assert "2000 dB" in error["msg"]


def test_a_magnitude_beyond_2000_db_is_a_422():
    body = copy.deepcopy(COMPARE)
    body["measurement"]["channels"]["r"]["magnitude_db"][1] = 7000.0  # 10**350: overflows

    response = client.post("/v1/compare", json=body)

    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"][-2:] == ["magnitude_db", 1]


@pytest.mark.parametrize("spacing_s", [1e-200, 1e-9, 1e200])
def test_an_extreme_sample_spacing_is_a_422_at_t(spacing_s):
    body = {**COMPARE, "measurement": sweep_time_history(spacing_s)}

    response = client.post("/v1/compare", json=body)

    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"][-3:] == ["records", 0, "t"]
    assert "spacing must lie between" in error["msg"]


def number_leaves(value: Any, path: tuple = ()) -> Iterator[tuple]:
    """Paths to the numbers in ``value`` (only the first number of each list)."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        yield path
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from number_leaves(item, (*path, key))
    elif isinstance(value, list):
        numbers = [i for i, x in enumerate(value) if isinstance(x, int | float)]
        for i, item in enumerate(value):
            if not isinstance(item, int | float) or i == numbers[0]:
                yield from number_leaves(item, (*path, i))


def documented_examples() -> Iterator[tuple[str, str, Any]]:
    for path, operations in OPENAPI["paths"].items():
        for operation in operations.values():
            content = operation.get("requestBody", {}).get("content", {})
            examples = content.get("application/json", {}).get("examples", {})
            for name, example in examples.items():
                yield path, name, example["value"]


@pytest.mark.parametrize(("path", "name", "body"), list(documented_examples()))
def test_no_number_of_a_documented_request_accepts_a_boolean(path, name, body):
    accepted = []
    for leaf in number_leaves(body):
        changed = copy.deepcopy(body)
        parent = changed
        for key in leaf[:-1]:
            parent = parent[key]
        parent[leaf[-1]] = True
        if client.post(path, json=changed).status_code != 422:
            accepted.append(leaf)

    assert accepted == []


def test_true_is_not_a_frequency():
    response = client.post("/v1/frequency-response", json={"frequency": {"omega": [True, 2.0]}})

    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "frequency", "omega", 0]


# -- messages -------------------------------------------------------------------------------------
class Singular(BaseModel):
    values: list[float]

    @model_validator(mode="after")
    def _solve(self) -> "Singular":
        if self.values:  # numpy raises LinAlgError("Singular matrix"), a ValueError
            np.linalg.solve(np.zeros((2, 2)), np.ones(2))
        np.max(np.asarray(self.values))  # ValueError("zero-size array to reduction ...")
        return self


def library_errors_app() -> TestClient:
    probe = FastAPI()
    errors.install(probe)

    @probe.post("/solve")
    def solve(body: Singular) -> dict:
        return {}

    return TestClient(probe)


@pytest.mark.parametrize(("values", "leaked"), [([1.0], "Singular matrix"), ([], "zero-size")])
def test_a_library_message_is_translated_into_the_users_terms(values, leaked):
    response = library_errors_app().post("/solve", json={"values": values})

    assert response.status_code == 422
    assert leaked not in response.text
    [error] = response.json()["detail"]
    assert error["msg"] == errors.INTERNAL_MESSAGE
    assert error["loc"] == ["body"]


def test_a_value_error_of_the_app_itself_keeps_its_message():
    frequency = {"omega": [1.0], "start": 1.0}  # FrequencySpec raises a ValueError

    response = client.post("/v1/frequency-response", json={"frequency": frequency})

    assert response.status_code == 422
    assert "give either omega or a range" in response.json()["detail"][0]["msg"]


def test_true_is_not_a_coefficient_of_an_effects_setting():
    settings = {"target": "Cn_r", "numerator": [1.0], "denominator": [True, 2.0]}
    effect = {"name": "custom_transfer", "settings": settings}
    good = {**effect, "settings": {**settings, "denominator": [1.0, 2.0]}}

    refused = client.post("/v1/compare", json={**COMPARE, "model": {"effects": [effect]}})
    served = client.post("/v1/compare", json={**COMPARE, "model": {"effects": [good]}})

    assert refused.status_code == 422, refused.text
    assert refused.json()["detail"][0]["loc"][-3:] == ["settings", "denominator", 0]
    assert served.status_code == 200, served.text


@pytest.mark.parametrize(
    ("path", "field", "value"),
    [("/v1/fit", "max_iterations", True), ("/v1/fit", "max_iterations", 5.5)],
)
def test_a_count_is_a_whole_number_not_a_boolean(path, field, value):
    body = {**FIT, field: value}

    response = client.post(path, json=body)

    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"] == ["body", field]


def test_true_is_not_a_number_of_points():
    frequency = {"start": 1.0, "stop": 10.0, "points": True}

    response = client.post("/v1/frequency-response", json={"frequency": frequency})

    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "frequency", "points"]

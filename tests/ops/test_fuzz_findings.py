"""What ``make fuzz`` found, kept as regression tests: each was a 500 or an undocumented
status, and is now a 422 that names the field."""

import copy

from fastapi.testclient import TestClient

from app.main import app
from app.schemas.fit import EXAMPLE_REQUESTS as FIT_EXAMPLES

client = TestClient(app)


def test_a_json_body_that_is_not_utf8_is_a_422_not_a_400():
    response = client.post(
        "/v1/frequency-response",
        content=b'{"aircraft": "\xe9\xff"}',
        headers={"content-type": "application/json"},
    )

    assert response.status_code == 422
    [error] = response.json()["detail"]
    assert error["type"] == "json_invalid"
    assert error["loc"] == ["body", 14]
    assert "not UTF-8" in error["msg"]


def test_a_fit_whose_start_overflows_is_a_422_at_the_aircraft():
    body = copy.deepcopy(FIT_EXAMPLES["fit"]["value"])
    body["model"]["aircraft"]["span"] = 5e-324  # positive and finite, but the response is NaN

    response = client.post("/v1/fit", json=body)

    assert response.status_code == 422
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "model", "aircraft"]
    assert "not finite" in error["msg"]


def test_a_time_history_recipe_with_an_overflowing_sample_count_is_a_422():
    recipe = {
        "input": {"kind": "chirp", "amplitude_rad": 0.05, "band_rad_s": [1.0, 10.0],
                  "duration_s": 2.0, "sample_rate_hz": 9e307},
    }  # fmt: skip

    response = client.post("/v1/synthesize", json={"truth": {}, "time_history": recipe})

    assert response.status_code == 422
    [error] = response.json()["detail"]
    assert error["loc"][-1] == "sample_rate_hz"
    assert "too many samples" in error["msg"]


def test_a_study_list_offset_beyond_64_bits_is_a_422():
    response = client.get("/v1/studies", params={"offset": 2**63})

    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["query", "offset"]

"""POST /v1/measurements/estimate: frequency responses estimated from time histories."""

import numpy as np

from app.identification.synthesize import noisy_time_histories
from app.physics.aircraft import NAVION
from app.physics.channels import STATES
from app.physics.model import LateralModel

NOISE = {"beta": 1e-4, "p": 1e-3, "r": 3e-4, "phi": 3e-4}  # rad, rad/s


def flight_records(count: int = 4) -> list[dict]:
    """Manoeuvres of the steady Navion, each a different white-noise aileron input (0.02 rad,
    40 s at 25 Hz) flown periodically (the periodic steady state), as JSON, with sensor noise."""
    rng = np.random.default_rng(6)
    runs = []
    for seed in range(count):
        u = 0.02 * rng.standard_normal(1000)
        runs += noisy_time_histories(LateralModel(NAVION), u - u.mean(), 25.0, NOISE, seed=seed)
    return [
        {
            "t": r.t.tolist(),
            "delta_a": r.delta_a.tolist(),
            **{c: v.tolist() for c, v in r.outputs.items()},
        }
        for r in runs
    ]


def test_estimate_returns_a_measurement_that_compare_accepts(client):
    body = {
        "kind": "time_history",
        "records": flight_records(),
        "band_rad_s": [0.8, 15.0],
        "points": 50,
    }
    response = client.post("/v1/measurements/estimate", json=body)
    assert response.status_code == 200, response.text
    estimate = response.json()
    measurement = estimate["measurement"]
    assert measurement["kind"] == "frequency_response"
    omega = np.array(measurement["omega_rad_s"])
    assert omega[0] >= 0.8 and omega[-1] <= 15.0 and omega.size <= 50
    # the estimate is the simulated system's response within its stated errors
    truth = LateralModel(NAVION).frequency_response(omega)[:, 0]
    r = measurement["channels"]["r"]
    good = np.array(r["coherence"]) >= 0.9
    error_db = np.array(r["magnitude_db"]) - 20 * np.log10(np.abs(truth[2]))
    assert np.all(np.abs(error_db[good]) < 4.5 * np.array(r["std_magnitude_db"])[good])
    assert set(estimate["dropped_points"]) == set(measurement["channels"]) == set(STATES)
    compared = client.post("/v1/compare", json={"model": {}, "measurement": measurement})
    assert compared.status_code == 200
    assert compared.json()["failing_bands"] == []


def test_records_with_different_outputs_are_refused(client):
    two = flight_records(count=2)
    del two[1]["phi"]
    body = {"kind": "time_history", "records": two}
    response = client.post("/v1/measurements/estimate", json=body)
    assert response.status_code == 422
    error = response.json()["detail"][0]
    assert error["loc"][-2:] == ["records", 1] and "same outputs" in error["msg"]


def test_a_record_without_time_is_refused(client):
    response = client.post(
        "/v1/measurements/estimate", json={"kind": "time_history", "records": [{"delta_a": [0]}]}
    )
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"][-1] == "t"


# -- a refused large body is not echoed back -----------------------------------------------------
def big_record(samples: int = 150_000) -> dict:
    """About 3 MB of JSON: time, aileron and roll rate."""
    t = (np.arange(samples) / 50.0).tolist()
    return {"t": t, "delta_a": np.sin(t).tolist(), "p": np.cos(t).tolist()}


def test_a_refused_3_mb_time_history_gives_a_small_422_naming_the_field(client):
    record = big_record()
    body = {"model": {}, "measurement": {"records": [record]}}  # no kind: the union can't tell
    response = client.post("/v1/compare", json=body)
    assert len(response.request.content) > 3_000_000
    assert response.status_code == 422
    assert len(response.content) < 10_000, len(response.content)
    (error,) = response.json()["detail"]
    assert error["loc"] == ["body", "measurement"] and "kind" in error["msg"]
    assert isinstance(error["input"], str) and len(error["input"]) <= 200
    assert error["input"].startswith("{'records': [{'delta_a': [0.0, 0.01999")
    assert error["input"].endswith("...")


def test_a_refused_3_mb_estimate_body_gives_a_small_422_at_each_field(client):
    record = big_record()
    record["p"] = {"values": record["p"]}  # not a list
    response = client.post(
        "/v1/measurements/estimate", json={"kind": "time_history", "records": [record]}
    )
    assert response.status_code == 422
    assert len(response.content) < 10_000, len(response.content)
    locs = [e["loc"][-3:] for e in response.json()["detail"]]
    assert ["records", 0, "p"] in locs


def test_a_short_input_is_still_echoed_as_it_is(client):
    response = client.post(
        "/v1/compare", json={"model": {}, "measurement": {"records": [{"t": [0.0]}]}}
    )
    assert response.status_code == 422
    assert response.json()["detail"][0]["input"] == {"records": [{"t": [0.0]}]}


# -- the body: bare, or wrapped as /v1/compare and /v1/fit take it -------------------------------
def test_the_estimate_takes_the_measurement_wrapper_or_the_bare_time_history(client):
    body = {"kind": "time_history", "records": flight_records(count=2), "points": 30}
    bare = client.post("/v1/measurements/estimate", json=body)
    wrapped = client.post("/v1/measurements/estimate", json={"measurement": body})
    assert bare.status_code == wrapped.status_code == 200, wrapped.text
    assert wrapped.json() == bare.json()


def test_a_wrapped_estimate_is_refused_at_the_wrapped_field(client):
    two = flight_records(count=2)
    del two[1]["phi"]
    body = {"measurement": {"kind": "time_history", "records": two}}
    response = client.post("/v1/measurements/estimate", json=body)
    assert response.status_code == 422
    (error,) = response.json()["detail"]
    assert error["loc"] == ["body", "measurement", "records", 1]
    bare = client.post("/v1/measurements/estimate", json=body["measurement"])
    assert bare.json()["detail"][0]["loc"] == ["body", "records", 1]


def test_a_wrapper_with_anything_else_is_refused(client):
    body = {"measurement": {"kind": "time_history", "records": [{"t": [0.0]}]}, "points": 3}
    response = client.post("/v1/measurements/estimate", json=body)
    assert response.status_code == 422
    assert ["body", "points"] in [e["loc"] for e in response.json()["detail"]]


def test_the_openapi_body_documents_both_forms(client):
    schema = client.get("/openapi.json").json()["components"]["schemas"]["EstimateRequest"]
    wrapped, bare = schema["anyOf"]
    assert wrapped["required"] == ["measurement"]
    assert bare["$ref"].endswith("/TimeHistoryMeasurement")


def test_a_grid_of_a_billion_bins_is_refused_before_any_work(client):
    """points = 1e9 once allocated 8 GB of bin edges (issue 13): bounded at 10,000."""
    body = {
        "kind": "time_history",
        "records": [{"t": [0.0, 0.1, 0.2], "delta_a": [0.0, 1.0, 0.0], "p": [0.0, 1.0, 0.0]}],
        "points": 1_000_000_000,
    }
    response = client.post("/v1/measurements/estimate", json=body)
    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"][-1] == "points" and "10000" in error["msg"]

"""Every size and count a request gives has an upper bound, refused cheaply (a 422 in well
under a second) before any work is sized by it: points, grids, records, samples, windows."""

import json
import time

import pytest
from fastapi.testclient import TestClient

from app.api import workers
from app.config import get_settings
from app.main import app

client = TestClient(app)
BIG = 10**9
SETTINGS = get_settings()


def record(samples: int = 20) -> dict:
    steps = range(samples)
    return {"t": [0.02 * i for i in steps], "delta_a": [0.01 * (i % 3) for i in steps],
            "p": [0.01 * (i % 5) for i in steps]}  # fmt: skip


def time_history(**fields: object) -> dict:
    return {"kind": "time_history", "records": [record()], **fields}


CASES = {
    "range points": ("/v1/frequency-response",
                     {"frequency": {"start": 1, "stop": 9, "points": BIG}},
                     ["body", "frequency", "points"]),
    "explicit grid": ("/v1/frequency-response",
                      {"frequency": {"omega": list(range(1, SETTINGS.max_frequency_points + 2))}},
                      ["body", "frequency", "omega"]),
    "bins of an estimate": ("/v1/measurements/estimate", {"measurement": time_history(points=BIG)},
                            ["body", "measurement", "points"]),
    "windows": ("/v1/measurements/estimate", {"measurement": time_history(windows_s=[1.0] * 11)},
                ["body", "measurement", "windows_s"]),
    "records": ("/v1/measurements/estimate",
                {"measurement": {"kind": "time_history",
                                 "records": [record()] * (SETTINGS.max_records + 1)}},
                ["body", "measurement", "records"]),
    "synthesised records": ("/v1/synthesize",
                            {"truth": {}, "time_history": {"records": BIG, "input": {
                                "kind": "chirp", "amplitude_rad": 0.05, "band_rad_s": [1.0, 10.0],
                                "duration_s": 20.0, "sample_rate_hz": 50.0}}},
                            ["body", "time_history", "records"]),
    "fit iterations": ("/v1/fit", {"max_iterations": BIG}, ["body", "max_iterations"]),
}  # fmt: skip


@pytest.mark.parametrize(("path", "body", "loc"), CASES.values(), ids=CASES.keys())
def test_a_count_over_its_bound_is_a_cheap_422_at_the_field(path, body, loc):
    workers.pool().wait_ready()  # a large body goes to a worker: not the time to start them
    start = time.perf_counter()
    response = client.post(path, json=body)

    assert time.perf_counter() - start < 1.0
    assert response.status_code == 422, response.text
    located = [e["loc"] for e in response.json()["detail"]]
    assert any(found[: len(loc)] == loc or found[-1] == loc[-1] for found in located), located


def test_the_samples_of_a_time_history_are_bounded(monkeypatch):
    monkeypatch.setenv("MAX_TIME_SAMPLES", "100")
    get_settings.cache_clear()
    try:
        body = {"measurement": {"kind": "time_history", "records": [record(60), record(60)]}}
        response = client.post("/v1/measurements/estimate", json=body)
    finally:
        get_settings.cache_clear()

    assert response.status_code == 422
    assert "MAX_TIME_SAMPLES" in json.dumps(response.json())


def test_the_bins_of_an_uploaded_time_history_are_bounded():
    csv = "t,delta_a,p\n" + "".join(
        f"{0.02 * i},{0.01 * (i % 3)},{0.01 * (i % 5)}\n" for i in range(40)
    )
    files = [("measurement", ("run.csv", csv, "text/csv"))]

    response = client.post(
        "/v1/compare/upload", data={"model": "{}", "points": str(BIG)}, files=files
    )

    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"][-1] == "points"

"""POST /v1/input-design through the ASGI app: the answer's shape and statements, the CSV that
reads back as a time history, and located 422s."""

import csv
import io
from typing import Any

import numpy as np

from app.schemas.input_design import EXAMPLE_REQUEST

BODY: dict[str, Any] = {**EXAMPLE_REQUEST, "duration_s": 25.0, "sample_rate_hz": 20.0}


def test_design_answers_signals_harmonics_bounds_and_assumptions(client) -> None:
    response = client.post("/v1/input-design", json=BODY)
    assert response.status_code == 200
    body = response.json()
    n = 500
    assert len(body["t_s"]) == n and body["t_s"][1] == 0.05
    a, r = (np.array(body["signals_rad"][s]) for s in ("delta_a", "delta_r"))
    assert abs(a @ r) < 1e-12 * np.sqrt((a @ a) * (r @ r))
    assert body["band_rad_s"] == [0.3, 12.0]
    assert body["noise"] == BODY["noise"]
    assert body["assumptions"]
    omegas = [set(h["omega_rad_s"]) for h in body["harmonics"]]
    assert not omegas[0] & omegas[1]
    for h in body["harmonics"]:
        assert abs(sum(h["power_share"]) - 1) < 1e-12
        assert h["relative_peak_factor"] < h["schroeder_relative_peak_factor"]
    names = [b["parameter"] for b in body["bounds"]]
    assert names == BODY["free"]
    for b in body["bounds"]:
        assert b["chirp_over_design"] == b["chirp_std"] / b["design_std"]
    scale = body["design"]["amplitude_scale"]
    assert 0 < scale <= 1
    assert np.max(np.abs(a)) == np.float64(BODY["amplitude_rad"]["delta_a"] * scale)
    for channel, limit in BODY["limits"].items():
        assert body["design"]["peak"][channel] <= limit * (1 + 1e-9)


def test_default_band_is_stated_and_fits_the_record(client) -> None:
    body = {k: v for k, v in BODY.items() if k != "band_rad_s"} | {"duration_s": 15.0}
    response = client.post("/v1/input-design", json=body)
    assert response.status_code == 200
    low, high = response.json()["band_rad_s"]
    assert low == 2 * np.pi / 15.0 and high == 12.0


def test_csv_by_query_or_accept_header_reads_back_as_a_time_history(client) -> None:
    json_body = client.post("/v1/input-design", json=BODY).json()
    by_query = client.post("/v1/input-design?format=csv", json=BODY)
    by_header = client.post("/v1/input-design", json=BODY, headers={"Accept": "text/csv"})
    for response in (by_query, by_header):
        assert response.status_code == 200
        assert response.headers["content-type"].startswith("text/csv")
    assert by_query.text == by_header.text
    rows = list(csv.reader(io.StringIO(by_query.text)))
    assert rows[0] == ["t", "delta_a", "delta_r"]
    assert [float(x) for x in rows[5]] == [
        json_body["t_s"][4], json_body["signals_rad"]["delta_a"][4],
        json_body["signals_rad"]["delta_r"][4],
    ]  # fmt: skip


def test_unknown_parameter_is_a_422_at_free(client) -> None:
    response = client.post("/v1/input-design", json=BODY | {"free": ["Cl_p", "Cx_q"]})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "free", 1]


def test_parameter_the_inputs_cannot_reach_is_a_422_at_free(client) -> None:
    response = client.post("/v1/input-design", json=BODY | {"inputs": ["delta_a"]})
    assert response.status_code == 422
    detail = response.json()["detail"][0]
    assert detail["loc"] == ["body", "free"]
    assert "Cn_dr" in detail["msg"]


def test_band_below_one_cycle_per_record_is_a_422_at_band(client) -> None:
    response = client.post("/v1/input-design", json=BODY | {"band_rad_s": [0.1, 5.0]})
    assert response.status_code == 422
    detail = response.json()["detail"][0]
    assert detail["loc"] == ["body", "band_rad_s"]
    assert "one cycle per record" in detail["msg"]


def test_no_measured_output_is_a_422_at_noise(client) -> None:
    silent = {"beta": None, "p": None, "r": None, "phi": None}
    response = client.post("/v1/input-design", json=BODY | {"noise": silent})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "noise"]

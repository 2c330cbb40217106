"""Issue 22, item 3: a record lacking an input the aircraft has control derivatives of is a 422
at the record, unless the request states that the surface was held at trim (``held``); the
answer then says so, and a diagnosis repeats it in its explanation."""

import json

import control
import numpy as np
import pytest

from tests.reference import written_out_state_space

T37 = {"preset": "t37"}
RATE_HZ, DURATION_S = 50.0, 60.0
BAND = [0.8, 12.0]  # rad/s
OUTPUTS = ("beta", "p", "r", "phi", "ay")


@pytest.fixture(scope="module")
def rudder_records(client) -> list[dict[str, list[float]]]:
    """Two white-noise rudder records of the t37 (python-control), the aileron at trim and
    its column left out, 2 % output noise."""
    aircraft = client.get("/v1/presets/t37").json()["aircraft"]
    system = control.ss(*written_out_state_space(aircraft))
    t = np.arange(int(DURATION_S * RATE_HZ)) / RATE_HZ
    rng = np.random.default_rng(22)
    records = []
    for _ in range(2):
        rudder = 0.02 * rng.standard_normal(t.size)
        y = control.forced_response(system, t, np.vstack([np.zeros(t.size), rudder])).outputs
        y += 0.02 * y.std(axis=1, keepdims=True) * rng.standard_normal(y.shape)
        records.append({"t": t.tolist(), "delta_r": rudder.tolist(),
                        **{o: y[k].tolist() for k, o in enumerate(OUTPUTS)}})  # fmt: skip
    return records


def _measurement(records: list, **options) -> dict:
    return {"kind": "time_history", "records": records, "band_rad_s": BAND, **options}


@pytest.mark.parametrize("path", ["/v1/compare", "/v1/fit", "/v1/diagnose"])
def test_a_record_without_an_input_the_aircraft_controls_is_refused_at_the_record(
    client, rudder_records, path
):
    body = {"model": {"aircraft": T37}, "measurement": _measurement(rudder_records)}

    response = client.post(path, json=body)

    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "measurement", "records", 0, "delta_a"]
    assert "no delta_a column" in error["msg"] and 'held: ["delta_a"]' in error["msg"]


def test_a_study_of_such_a_record_is_refused_too(client, store, rudder_records):
    body = {"name": "leveller?", "model": {"aircraft": T37},
            "measurement": _measurement(rudder_records)}  # fmt: skip

    response = client.post("/v1/studies", json=body)

    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"][:4] == ["body", "measurement", "records", 0]


def test_a_replicate_without_the_input_is_refused_at_the_replicate(client, rudder_records):
    held = _measurement(rudder_records[:1], held=["delta_a"])
    body = {"model": {"aircraft": T37}, "measurement": held,
            "replicates": [_measurement(rudder_records[1:])]}  # fmt: skip

    response = client.post("/v1/diagnose", json=body)

    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "replicates", 0, "records", 0, "delta_a"]


def test_held_is_stated_in_the_compare_and_fit_answers(client, rudder_records):
    body = {"model": {"aircraft": T37},
            "measurement": _measurement(rudder_records, held=["delta_a"])}  # fmt: skip

    compared = client.post("/v1/compare", json=body)
    fitted = client.post("/v1/fit", json={**body, "free": ["Cn_dr", "Cn_r"]})

    assert compared.status_code == 200, compared.text
    assert fitted.status_code == 200, fitted.text
    for answer in (compared.json(), fitted.json()):
        statement = answer["assumed"]["delta_a"]
        assert "record(s) 0, 1" in statement and "held at trim" in statement
        assert "as the request states" in statement
    assert "delta_r" not in compared.json()["assumed"]  # recorded in every record


def test_the_diagnosis_repeats_the_held_input_in_its_explanation(client, rudder_records):
    body = {"model": {"aircraft": T37}, "free": ["Cn_dr", "Cn_r"], "effects": [],
            "measurement": _measurement(rudder_records, held=["delta_a"])}  # fmt: skip

    response = client.post("/v1/diagnose", json=body)

    assert response.status_code == 200, response.text
    answer = response.json()
    assert "held at trim" in answer["assumed"]["delta_a"]
    assert "delta_a not recorded in record(s) 0, 1" in answer["verdict"]["explanation"]


def test_the_estimate_states_an_unrecorded_input_whether_or_not_held_names_it(
    client, rudder_records
):
    unstated = client.post("/v1/measurements/estimate", json=_measurement(rudder_records))
    stated = client.post(
        "/v1/measurements/estimate", json=_measurement(rudder_records, held=["delta_a"])
    )

    assert unstated.status_code == 200, unstated.text
    assert stated.status_code == 200, stated.text
    assert "not stated (held)" in unstated.json()["estimation"]["assumed"]["delta_a"]
    assert "as the request states" in stated.json()["estimation"]["assumed"]["delta_a"]


def test_held_naming_a_recorded_input_is_refused_at_held(client, rudder_records):
    body = _measurement(rudder_records, held=["delta_r"])

    response = client.post("/v1/measurements/estimate", json=body)

    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "held"]
    assert "every record has its column" in error["msg"]


def test_an_input_the_aircraft_has_no_control_derivatives_of_may_be_missing(client):
    """The default aircraft has no rudder derivatives: an aileron record needs no held."""
    t = np.arange(int(DURATION_S * RATE_HZ)) / RATE_HZ
    aileron = 0.02 * np.random.default_rng(3).standard_normal(t.size)
    simulated = client.post(
        "/v1/simulate", json={"model": {}, "t": t.tolist(), "delta_a": aileron.tolist()}
    )
    assert simulated.status_code == 200, simulated.text
    record = {k: v for k, v in simulated.json()["record"].items() if k != "delta_r"}
    measurement = {"kind": "time_history", "records": [record], "band_rad_s": [1.0, 8.0]}

    response = client.post("/v1/compare", json={"model": {}, "measurement": measurement})

    assert response.status_code == 200, response.text
    assert "delta_a" not in response.json()["assumed"]


def test_an_upload_states_held_as_a_form_field(client, rudder_records):
    columns = ("t", "delta_r", *OUTPUTS)
    files = [
        ("measurement", (f"rudder{i}.csv", "\n".join(
            [",".join(columns)]
            + [",".join(repr(x) for x in row) for row in zip(*(r[c] for c in columns), strict=True)]
        ), "text/csv"))
        for i, r in enumerate(rudder_records)
    ]  # fmt: skip
    form = {"model": json.dumps({"aircraft": T37}), "band_low_rad_s": "0.8",
            "band_high_rad_s": "12.0"}  # fmt: skip

    refused = client.post("/v1/compare/upload", data=form, files=files)
    held = client.post("/v1/compare/upload", data={**form, "held": "delta_a"}, files=files)

    assert refused.status_code == 422, refused.text
    assert held.status_code == 200, held.text
    assert "as the request states" in held.json()["assumed"]["delta_a"]

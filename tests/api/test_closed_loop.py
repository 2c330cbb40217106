"""A rudder sweep flown with a wings-leveller through the API: the closed-loop estimate
(conditioning "closed_loop") with delta_a/delta_r, compared with the model closed by the
identified or a stated feedback; located 422s."""

from typing import Any

import pytest

from app.physics.model import LateralModel
from app.schemas.presets import T37
from tests.identification.leveller import LEVELLER, leveller_record
from tests.identification.test_closed_loop import NOISE

RECORD = leveller_record(LateralModel(T37), LEVELLER, noise=NOISE, surface_noise=2e-5, seed=1)
MODEL = {"aircraft": {"preset": "t37"}}


def _measurement(**options: Any) -> dict[str, Any]:
    record = {"t": RECORD.t.tolist(), "delta_a": RECORD.delta_a.tolist(),
              "delta_r": RECORD.delta_r.tolist()}  # fmt: skip
    record |= {name: values.tolist() for name, values in RECORD.outputs.items()}
    return {"kind": "time_history", "records": [record], "conditioning": "closed_loop", **options}


def test_estimate_answers_the_closed_loop_and_its_identified_feedback(client):
    response = client.post("/v1/measurements/estimate", json=_measurement())
    assert response.status_code == 200
    body = response.json()
    channels = body["measurement"]["channels"]
    assert "delta_a/delta_r" in channels and "p/delta_r" in channels
    loop = body["estimation"]["closed_loop"]
    assert loop["source"] == "identified"
    fit = loop["identified"]
    assert abs(fit["gains"]["k_phi"] - 0.5) < 3 * fit["std"]["k_phi"]
    assert body["estimation"]["conditioning"] == "closed_loop"
    assert body["estimation"]["assumed"]["delta_a"] == loop["statement"]


@pytest.mark.parametrize("feedback", [None, "identified", {"k_p": 0.2, "k_phi": 0.5}])
def test_compare_closes_the_model_by_the_feedback(client, feedback):
    measurement = _measurement(**({} if feedback is None else {"feedback": feedback}))
    response = client.post("/v1/compare", json={"model": MODEL, "measurement": measurement})
    assert response.status_code == 200
    body = response.json()
    assert body["overall"]["J"] < 50 and not body["failing_bands"]
    assert "delta_a/delta_r" in body["channels"]
    assert "loop is closed by the" in body["assumed"]["delta_a"]


def test_a_stated_feedback_without_the_bank_gain_fails(client):
    measurement = _measurement(feedback={"k_p": 0.2})
    response = client.post("/v1/compare", json={"model": MODEL, "measurement": measurement})
    assert response.status_code == 200
    assert response.json()["overall"]["J"] > 100


@pytest.mark.parametrize(
    ("options", "location"),
    [
        ({"feedback": {"k_phi": 1e3}}, ["feedback", "FeedbackGains", "k_phi"]),
        ({"feedback": {"k_q": 1.0}}, ["feedback", "FeedbackGains", "k_q"]),
        ({"feedback": "fitted"}, ["feedback", "literal['identified']"]),
        ({"conditioning": "multi_input", "feedback": {"k_p": 0.2}}, ["feedback"]),
        ({"held": ["delta_a"]}, ["held"]),
    ],
)
def test_bad_feedback_is_a_422_at_the_field(client, options, location):
    response = client.post("/v1/measurements/estimate", json=_measurement(**options))
    assert response.status_code == 422
    locations = [error["loc"] for error in response.json()["detail"]]
    assert any(loc[-len(location) :] == location for loc in locations), locations


def test_a_record_without_the_aileron_is_a_422_at_it(client):
    measurement = _measurement()
    del measurement["records"][0]["delta_a"]
    response = client.post("/v1/measurements/estimate", json=measurement)
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"][-3:] == ["records", 0, "delta_a"]


@pytest.mark.parametrize("path", ["/v1/fit", "/v1/diagnose", "/v1/studies"])
def test_fitting_paths_refuse_a_closed_loop_estimate_at_conditioning(client, path):
    body = {"model": MODEL, "measurement": _measurement()}
    response = client.post(path, json=body | ({} if path == "/v1/studies" else {"free": ["Cn_r"]}))
    assert response.status_code == 422
    assert "fit/time-domain" in response.text
    assert response.json()["detail"][0]["loc"] == ["body", "measurement", "conditioning"]


def test_a_frequency_response_cannot_name_the_aileron_per_rudder(client):
    measurement = {"kind": "frequency_response", "omega_rad_s": [1.0, 2.0, 3.0],
                   "channels": {"delta_a/delta_r": {"magnitude_db": [0, 0, 0],
                                                    "phase_deg": [0, 0, 0]}}}  # fmt: skip
    response = client.post("/v1/compare", json={"model": MODEL, "measurement": measurement})
    assert response.status_code == 422
    assert "closed-loop" in response.text

"""Issue 10, item 3: a study of time histories keeps which records made which estimate, and how
(its provenance), through storage, a reload of the store, export and import; a study of a
measured frequency response has none.

The records are simulated by python-control on the whole-airframe state space written out in
``tests/reference.py``: record 0 an aileron sweep (no rudder column), record 1 a rudder sweep
(no aileron column), roll and yaw rate measured with 2 % noise.
"""

from typing import Any

import control
import numpy as np
import pytest

from app.api.deps import close_stores
from tests.api.test_studies import MEASUREMENT
from tests.reference import WHOLE_AIRFRAME, written_out_state_space

RATE_HZ, DURATION_S = 50.0, 60.0
BAND = (0.8, 12.0)  # rad/s
OUTPUTS = ("p", "r")
MODEL = {"aircraft": {"preset": None, "tail": "none", **WHOLE_AIRFRAME}}


def _records() -> list[dict[str, Any]]:
    system = control.ss(*written_out_state_space(WHOLE_AIRFRAME))
    t = np.arange(int(DURATION_S * RATE_HZ)) / RATE_HZ
    rng = np.random.default_rng(4)
    records = []
    for moving in ("delta_a", "delta_r"):
        u = 0.02 * rng.standard_normal(t.size)
        inputs = np.vstack([u, np.zeros(t.size)] if moving == "delta_a" else [np.zeros(t.size), u])
        y = control.forced_response(system, t, inputs).outputs[1:3]  # p, r
        y += 0.02 * y.std(axis=1, keepdims=True) * rng.standard_normal(y.shape)
        records.append(
            {
                "t": t.tolist(),
                moving: u.tolist(),
                **{o: y[k].tolist() for k, o in enumerate(OUTPUTS)},
            }
        )
    return records


TIME_HISTORY = {
    "kind": "time_history",
    "records": _records(),
    "band_rad_s": list(BAND),
    "held": ["delta_a", "delta_r"],  # each record sweeps one surface, the other held at trim
}
BY_CHANNEL = {"p": [0], "r": [0], "p/delta_r": [1], "r/delta_r": [1]}


@pytest.fixture
def study(client, store) -> dict[str, Any]:
    body = {"name": "two sweeps", "measurement": TIME_HISTORY, "model": MODEL}
    response = client.post("/v1/studies", json=body)
    assert response.status_code == 201, response.text
    return response.json()


def test_a_study_of_two_sweeps_says_which_record_made_each_channel(client, study):
    provenance = study["provenance"]
    assert provenance["records_by_channel"] == BY_CHANNEL
    assert set(study["frequency_response"]["channels"]) == set(BY_CHANNEL)
    estimation = provenance["estimation"]
    assert estimation["records_by_input"] == {"delta_a": [0], "delta_r": [1]}
    assert estimation["conditioning"] == "multi_input"
    assert estimation["omega_rad_s"] == study["frequency_response"]["omega_rad_s"]
    estimated = client.post("/v1/measurements/estimate", json=TIME_HISTORY).json()
    assert estimation == estimated["estimation"]  # as POST /v1/measurements/estimate says it
    assert client.get(f"/v1/studies/{study['id']}").json() == study


def test_the_provenance_survives_a_reload_of_the_store(client, study, database):
    before = client.get(f"/v1/studies/{study['id']}").json()
    close_stores()  # the next request opens a new engine on the same file: a restarted service
    after = client.get(f"/v1/studies/{study['id']}").json()
    step = client.post(f"/v1/studies/{study['id']}/iterations", json={"free": ["Cn_r"]})
    assert after == before
    assert after["provenance"]["records_by_channel"] == BY_CHANNEL
    assert step.status_code == 201, step.text  # the stored frequency response still fits


def test_export_carries_the_provenance_and_import_derives_it_again(client, study):
    document = client.get(f"/v1/studies/{study['id']}/export").json()
    assert document["provenance"] == study["provenance"]
    copy = client.post("/v1/studies/import", json=document)
    assert copy.status_code == 201, copy.text
    assert copy.json()["provenance"] == study["provenance"]
    document.pop("provenance")  # a document of before provenance was kept
    assert (
        client.post("/v1/studies/import", json=document).json()["provenance"]
        == (study["provenance"])
    )


def test_an_import_whose_provenance_is_not_its_measurements_is_a_422(client, study):
    document = client.get(f"/v1/studies/{study['id']}/export").json()
    document["provenance"]["records_by_channel"]["p"] = [1]
    response = client.post("/v1/studies/import", json=document)
    assert response.status_code == 422
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "provenance", "records_by_channel", "p", 0]
    assert len(client.get("/v1/studies").json()["studies"]) == 1


def test_a_study_of_a_frequency_response_has_no_provenance(client, study):
    response = client.post("/v1/studies", json={"measurement": MEASUREMENT, "model": MODEL})
    assert response.status_code == 201, response.text
    measured = response.json()
    assert measured["provenance"] is None
    assert client.get(f"/v1/studies/{measured['id']}").json()["provenance"] is None
    document = client.get(f"/v1/studies/{measured['id']}/export").json()
    assert document["provenance"] is None
    document["provenance"] = study["provenance"]
    refused = client.post("/v1/studies/import", json=document)
    assert refused.status_code == 422
    [error] = refused.json()["detail"]
    assert error["loc"] == ["body", "provenance"] and "must be null" in error["msg"]

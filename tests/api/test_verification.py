"""POST /v1/verify through the ASGI app: records simulated by POST /v1/simulate."""

import pytest

from tests.api.test_simulation import DOUBLET, NAVION_MODEL, UNSTEADY, T, simulate


def measured_record(client, model) -> dict:
    """The model's simulated record of the doublet, with a trim on the input."""
    record = simulate(client, model).json()["record"]
    record["delta_a"] = [x + 0.01 for x in record["delta_a"]]
    return record


def test_verify_the_truth_on_its_own_record(client):
    record = measured_record(client, UNSTEADY)
    response = client.post("/v1/verify", json={"model": UNSTEADY, "record": record})
    assert response.status_code == 200
    body = response.json()
    assert body["jrms"] < 1e-3
    assert all(o["tic"] < 1e-3 for o in body["outputs"].values())
    assert body["input_trim"]["delta_a"] == pytest.approx(0.01)
    assert body["verdict"].startswith("Jrms = ") and "good" in body["verdict"]
    assert len(body["outputs"]["p"]["residual"]) == T.size


def test_verify_the_steady_model_on_an_unsteady_record_and_recover_a_bias(client):
    record = measured_record(client, UNSTEADY)
    record["r"] = [x + 0.002 for x in record["r"]]
    truth = client.post("/v1/verify", json={"model": UNSTEADY, "record": record}).json()
    steady = client.post("/v1/verify", json={"model": NAVION_MODEL, "record": record}).json()
    assert truth["outputs"]["r"]["bias"] == pytest.approx(0.002, abs=1e-6)
    assert steady["jrms"] > 10 * truth["jrms"]


def test_verify_refuses_a_record_without_outputs(client):
    record = {"t": T.tolist(), "delta_a": DOUBLET.tolist()}
    response = client.post("/v1/verify", json={"model": NAVION_MODEL, "record": record})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "record"]


def test_a_weight_given_for_one_output_keeps_the_others_default(client):
    """Fuzzing found a 500 when weights named only some outputs."""
    record = measured_record(client, NAVION_MODEL)
    default = client.post("/v1/verify", json={"model": NAVION_MODEL, "record": record}).json()
    weights = {"beta": 2 * default["outputs"]["beta"]["weight"]}
    body = {"model": NAVION_MODEL, "record": record, "weights": weights}
    response = client.post("/v1/verify", json=body)
    assert response.status_code == 200, response.text
    outputs = response.json()["outputs"]
    assert outputs["beta"]["weight"] == weights["beta"]
    assert outputs["p"]["weight"] == default["outputs"]["p"]["weight"]


def test_a_record_whose_match_overflows_is_a_422_at_its_output(client):
    """Fuzzing found a 200 with a null Jrms and TIC (non-finite, not JSON numbers) for a
    measured roll rate of 9.5e307 rad/s: the squares of its residuals overflow."""
    t = [0.05 * i for i in range(20)]
    record = {"t": t, "delta_a": [0.0] * 4 + [0.02] * 6 + [-0.02] * 6 + [0.0] * 4,
              "p": [0.0] * 5 + [0.01] * 5 + [9.5e307] + [0.01] * 9}  # fmt: skip
    response = client.post("/v1/verify", json={"model": NAVION_MODEL, "record": record})
    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"] == ["body", "record", "p"]
    assert "overflows" in response.json()["detail"][0]["msg"]


def test_verify_states_how_it_found_each_trim(client):
    record = measured_record(client, UNSTEADY)  # the doublet from 1 s, 0.01 rad of trim

    estimated = client.post("/v1/verify", json={"model": UNSTEADY, "record": record}).json()
    stated = client.post(
        "/v1/verify", json={"model": UNSTEADY, "record": record, "trim": {"delta_a": 0.01}}
    ).json()

    found = estimated["trim"]["delta_a"]
    assert found["source"] == "quiet_stretch"
    assert found["value"] == pytest.approx(0.01, abs=1e-12)
    assert found["window_s"] == pytest.approx([T[0], 51.0 - (T[1] - T[0])])
    assert stated["trim"]["delta_a"]["source"] == "stated"
    assert stated["trim"]["delta_a"]["std_error"] is None


@pytest.mark.parametrize(
    ("extra", "location", "words"),
    [
        ({"trim": {"delta_r": 0.0}}, ["body", "trim", "delta_r"], "no delta_r column"),
        ({"trim": {"delta_a": 0.01}, "remove_input_trim": False}, ["body", "trim", "delta_a"],
         "remove_input_trim is false"),
        ({"weights": {"ay": 1.0}}, ["body", "weights", "ay"], "no ay column"),
    ],
)  # fmt: skip
def test_verify_refuses_a_trim_or_weight_it_cannot_apply(client, extra, location, words):
    record = measured_record(client, UNSTEADY)
    record.pop("ay")

    response = client.post("/v1/verify", json={"model": UNSTEADY, "record": record, **extra})

    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == location and words in error["msg"]

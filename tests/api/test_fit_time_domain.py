"""POST /v1/fit/time-domain through the ASGI app: a rudder sweep flown with a leveller, which
POST /v1/fit refuses as too correlated, fitted by output error; the answer's statements (trims,
biases, holds); a fitted model that can be posted again; located 422s."""

from typing import Any

import pytest

from app.identification.trim import input_trims
from tests.identification.test_output_error import TRIM, TRUTH, closed_loop_record

RECORD = closed_loop_record(11)
FREE = ["Cn_r", "Cn_dr", "Cl_p"]
START = {"aircraft": {"preset": "t37", "Cn_r": -0.11, "Cn_dr": -0.03, "Cl_p": -0.5}}


def _record_body(record=RECORD) -> dict[str, Any]:
    body = {"t": record.t.tolist(), "delta_a": record.delta_a.tolist()}
    body["delta_r"] = record.delta_r.tolist()
    return body | {name: values.tolist() for name, values in record.outputs.items()}


def _post(client, **body: Any):
    payload = {"model": START, "records": [_record_body()], "free": FREE, **body}
    return client.post("/v1/fit/time-domain", json=payload)


def test_frequency_domain_fit_refuses_what_the_time_domain_fit_estimates(client) -> None:
    refused = client.post(
        "/v1/fit",
        json={"model": START, "free": FREE,
              "measurement": {"kind": "time_history", "records": [_record_body()]}},
    )  # fmt: skip
    assert refused.status_code == 422
    assert "too correlated" in refused.text
    response = _post(client, time_limit_s=30)
    assert response.status_code == 200
    body = response.json()
    assert body["status"] == "converged"
    truth = TRUTH.parameter_values()
    for name in FREE:
        estimate = body["estimates"][name]
        assert abs(estimate["value"] - truth[name]) < 4.0 * estimate["std"], name
    n = RECORD.t.size
    assert body["degrees_of_freedom"] == 5 * n - len(FREE) - 5
    assert abs(body["chi_square_after"] - 5 * n) < 1e-6 * n  # R is the mean squared residual
    assert body["chi_square_before"] > body["chi_square_after"]
    assert set(body["outputs"]) == {"beta", "p", "r", "phi", "ay"}
    estimated = input_trims(RECORD.t, RECORD.inputs)
    for name in ("delta_a", "delta_r"):
        expected = estimated[name]
        assert body["trim"][0][name]["source"] == expected.source != "stated"
        assert body["trims"][0][name] == pytest.approx(expected.value, rel=1e-12, abs=1e-15)
    assert body["held_inputs"] == [[]]
    assert body["hold"] == "foh"
    assert body["start"] in {"given", "equation_error"}
    assert set(body["model_error_std"]) == set(FREE)  # the halves converged: the term is there
    for name, extra in body["model_error_std"].items():
        assert extra is None or 0.0 <= extra <= body["estimates"][name]["std"], name
    said = " ".join(body["assumptions"])
    assert "airspeed" in said and "surfaces" in said and "process noise" in said
    assert "at rest" in said  # each record simulated from zero perturbation
    assert "No model-error term" not in said  # the halves converged
    assert body["model"]["aircraft"]["Cn_r"] == body["estimates"]["Cn_r"]["value"]
    again = _post(client, model=body["model"], free=["Cn_dr"])
    assert again.status_code == 200


def test_stated_trim_is_reported(client) -> None:
    response = _post(client, free=["Cn_dr"], trim=TRIM)
    assert response.status_code == 200
    body = response.json()
    assert body["trims"] == [TRIM]
    assert [{k: t["source"] for k, t in found.items()} for found in body["trim"]] == [
        {"delta_a": "stated", "delta_r": "stated"}
    ]


def test_bad_input_is_a_422_naming_the_field(client) -> None:
    cases = [
        ({"free": ["Cn_q"]}, ["body", "free", 0]),
        ({"trim": {"delta_e": 0.0}}, ["body", "trim", "delta_e", "[key]"]),
        ({"hold": "cubic"}, ["body", "hold"]),
        ({"records": []}, ["body", "records"]),
    ]
    for body, location in cases:
        response = _post(client, **body)
        assert response.status_code == 422, body
        locations = [e["loc"] for e in response.json()["detail"]]
        assert any(loc[: len(location)] == location for loc in locations), locations
    gap = _record_body()
    gap["p"][100] = None
    response = _post(client, records=[gap])
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "records", 0, "p"]
    no_output = {"t": gap["t"], "delta_r": gap["delta_r"]}
    response = _post(client, records=[no_output])
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"][:3] == ["body", "records", 0]


def test_a_fit_without_the_model_error_term_says_so() -> None:
    from app.services.fit_time_domain import assumptions

    assert any("No model-error term" in said for said in assumptions({}))
    assert not any("No model-error term" in said for said in assumptions({"Cn_r": 1e-3}))


def test_an_aircraft_nothing_depends_on_is_answered_with_no_std(client) -> None:
    """The fuzzer's case: the OpenAPI example's record on a Navion of span 5e-324, whose
    outputs depend on no free parameter. It was a 500 (an empty eigendecomposition); every
    estimate is now undetermined, and says so."""
    from app.schemas.fit_time_domain import EXAMPLE_REQUESTS

    body = {**EXAMPLE_REQUESTS["leveller"]["value"], "model": {"aircraft": {"span": 5e-324}}}
    response = client.post("/v1/fit/time-domain", json=body)
    assert response.status_code == 200, response.text
    assert all(e["std"] is None for e in response.json()["estimates"].values())

"""POST /v1/diagnose through the ASGI app: a hidden effect named in words, the null verdict,
the aliasing report, and located 422s."""

from typing import Any

import numpy as np

from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG
from app.physics.model import LateralModel
from app.schemas.measurement import measurement_data

OMEGA = np.logspace(np.log10(0.3), np.log10(30.0), 80)  # rad/s
DELAYED = LateralModel(NAVION, (CATALOG["time_delay"]({"tau": 0.05}),))
HIDDEN = measurement_data(noisy_frequency_response(DELAYED, OMEGA, 0.95, 30, seed=2))
PLAIN = measurement_data(noisy_frequency_response(LateralModel(NAVION), OMEGA, 0.95, 30, seed=2))
NAVION_MODEL = {"aircraft": {"preset": "navion"}}


def _post(client, measurement: dict, **body: Any):
    payload = {"model": NAVION_MODEL, "measurement": measurement, **body}
    return client.post("/v1/diagnose", json=payload)


def test_diagnose_names_the_hidden_time_delay_in_words(client) -> None:
    response = _post(client, HIDDEN)
    assert response.status_code == 200
    body = response.json()
    assert body["verdict"]["missing_effect"] == "time_delay"
    assert body["verdict"]["explanation"].startswith("Missing:")
    best = body["ranking"][0]
    assert best["effect"] == "time_delay" and best["identifiable"] and best["plausible"]
    assert best["p_value"] < 1e-6 and best["delta_bic"] < 0
    tau = best["parameters"]["time_delay.tau"]
    assert abs(tau["value"] - 0.05) < 4 * tau["std"]
    assert best["after"]["J"] < body["baseline"]["J"]
    assert {c["effect"] for c in body["ranking"]} == set(CATALOG) - {
        "custom_transfer", "tabulated_indicial", "inertia_coupling"
    }  # fmt: skip
    assert body["verdict"]["kind"] == "missing_single_record"
    assert body["verdict"]["findings"][0] == {
        "kind": "missing", "effects": ["time_delay"], "explanation": best["explanation"],
        "proposal": None,
    }  # fmt: skip


def test_diagnose_of_an_adequate_model_names_nothing(client) -> None:
    response = _post(client, PLAIN)
    assert response.status_code == 200
    verdict = response.json()["verdict"]
    assert verdict["missing_effect"] is None
    assert "adequate within the noise" in verdict["explanation"]


def test_diagnose_reports_inertia_coupling_aliased_with_moment_derivatives(client) -> None:
    response = _post(client, PLAIN, effects=["inertia_coupling"])
    assert response.status_code == 200
    (candidate,) = response.json()["ranking"]
    assert candidate["identifiable"] is False and candidate["aliases"]
    assert all(name.startswith(("Cl_", "Cn_")) for name in candidate["aliases"])


def test_diagnose_rejects_an_unknown_candidate_effect(client) -> None:
    response = _post(client, PLAIN, effects=["time_delay", "warp_drive"])
    assert response.status_code == 422
    (error,) = response.json()["detail"]
    assert error["loc"] == ["body", "effects", 1] and "warp_drive" in error["msg"]


def test_diagnose_rejects_a_candidate_already_in_the_model(client) -> None:
    model = {**NAVION_MODEL, "effects": [{"name": "time_delay"}]}
    response = client.post(
        "/v1/diagnose", json={"model": model, "measurement": PLAIN, "effects": ["time_delay"]}
    )
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "effects", 0]


def test_diagnose_rejects_a_free_parameter_not_in_the_model(client) -> None:
    response = _post(client, PLAIN, free=["Cn_r", "time_delay.tau"])
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "free", 1]

"""POST /v1/diagnose through the ASGI app: a hidden effect named in words, the null verdict,
the aliasing report, and located 422s."""

from typing import Any

import numpy as np

from app.identification.signals import multisine
from app.identification.synthesize import noisy_frequency_response, noisy_time_histories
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


def _records(model: LateralModel, seed: int, count: int) -> list[dict]:
    """``count`` noisy manoeuvres of ``model`` flying 2 periods of one multisine (40 s at 50 Hz),
    as the JSON records of a time history."""
    u = multisine(0.02, (0.5, 15.0), 20.0, 50.0)  # rad; band rad/s; period s; Hz
    noise = {"beta": 1e-3, "p": 5e-3, "r": 2e-3, "phi": 1e-3}  # rad, rad/s, rad/s, rad
    out = []
    for record in noisy_time_histories(model, np.tile(u, 2), 50.0, noise, seed, records=count):
        out.append({"t": record.t.tolist(), "delta_a": record.delta_a.tolist(),
                    **{k: v.tolist() for k, v in record.outputs.items()}})  # fmt: skip
    return out


def test_a_hidden_effect_on_two_flights_is_confirmed_on_the_second(client) -> None:
    second = measurement_data(noisy_frequency_response(DELAYED, OMEGA, 0.95, 30, seed=3))
    response = _post(client, HIDDEN, replicates=[second])
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["replicates"] == 1
    assert body["verdict"]["kind"] == "missing_confirmed"
    assert body["verdict"]["missing_effect"] == "time_delay"
    assert "confirmed on record 2" in body["verdict"]["explanation"]
    (replication,) = body["ranking"][0]["replication"]
    assert replication["confirmed"] and replication["improvement"] > replication["threshold"]


def test_the_records_of_a_time_history_replicate_each_other_unless_told_not_to(client) -> None:
    history = {"kind": "time_history", "records": _records(DELAYED, seed=4, count=2),
               "band_rad_s": [0.5, 15.0], "period_s": 20.0}  # fmt: skip
    replicated = _post(client, history).json()
    assert replicated["replicates"] == 1
    assert replicated["verdict"]["kind"] == "missing_confirmed", replicated["verdict"]
    combined = _post(client, history, replicate_records=False).json()
    assert combined["replicates"] == 0
    assert combined["verdict"]["kind"] == "missing_single_record", combined["verdict"]


def test_an_effect_within_the_tolerance_is_minor_and_not_named(client) -> None:
    """A 4 ms delay: significant (p ~ 1e-83), it changes the phase by 6.3 deg at 30 rad/s and
    moves Cn_da by 13 %: named at the default tolerance (3.8 deg, 10 %; with actuator_lag,
    which a lag that short cannot be told from), minor at 10 deg and 20 %."""
    short = LateralModel(NAVION, (CATALOG["time_delay"]({"tau": 0.004}),))
    data = measurement_data(noisy_frequency_response(short, OMEGA, 0.95, 30, seed=2))
    default = _post(client, data).json()
    assert default["verdict"]["kind"] == "inseparable", default["verdict"]
    assert set(default["verdict"]["findings"][0]["effects"]) == {"time_delay", "actuator_lag"}
    tolerance = {"magnitude_db": 0.5, "phase_deg": 10.0, "derivative_percent": 20.0}
    body = _post(client, data, tolerance=tolerance).json()
    assert body["tolerance"] == tolerance
    assert body["verdict"]["missing_effect"] is None
    assert body["verdict"]["kind"] == "minor"
    delay = next(c for c in body["ranking"] if c["effect"] == "time_delay")
    assert delay["finding"] == "minor" and not delay["practical"] and delay["p_value"] < 1e-6
    assert delay["phase_change_deg"] < 10.0 and delay["largest_shift"]["percent"] < 20.0


def test_ixz_marked_unknown_lets_the_diagnosis_try_inertia_coupling(client) -> None:
    tried = {c["effect"] for c in _post(client, PLAIN, unknown=["Ixz"]).json()["ranking"]}
    assert "inertia_coupling" in tried


def test_diagnose_refuses_an_unknown_property_and_too_many_replicates(client) -> None:
    response = _post(client, PLAIN, unknown=["mass"])
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "unknown", 0]
    response = _post(client, PLAIN, replicates=[PLAIN] * 5)
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "replicates"]

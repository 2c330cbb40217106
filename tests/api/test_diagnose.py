"""POST /v1/diagnose through the ASGI app: a hidden effect named in words, the null verdict,
the aliasing report, and located 422s."""

from dataclasses import replace
from typing import Any

import numpy as np

from app.identification.fit import DEFAULT_FREE_DERIVATIVES
from app.identification.signals import multisine
from app.identification.synthesize import noisy_frequency_response, noisy_time_histories
from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG
from app.physics.model import LateralModel
from app.physics.modes import modes
from app.schemas.measurement import measurement_data

OMEGA = np.logspace(np.log10(0.3), np.log10(30.0), 80)  # rad/s
DELAYED = LateralModel(NAVION, (CATALOG["time_delay"]({"tau": 0.05}),))
HIDDEN = measurement_data(noisy_frequency_response(DELAYED, OMEGA, 0.95, 30, seed=2))
PLAIN = measurement_data(noisy_frequency_response(LateralModel(NAVION), OMEGA, 0.95, 30, seed=2))
NAVION_MODEL = {"aircraft": {"preset": "navion"}}
IXZ_OMEGA = np.logspace(np.log10(0.3), np.log10(30.0), 100)  # rad/s


def _post(client, measurement: dict, **body: Any):
    payload = {"model": NAVION_MODEL, "measurement": measurement, **body}
    return client.post("/v1/diagnose", json=payload)


def test_diagnose_names_the_hidden_time_delay_in_words(client) -> None:
    response = _post(client, HIDDEN)
    assert response.status_code == 200
    body = response.json()
    assert body["verdict"]["missing_effect"] == "time_delay"
    explanation = body["verdict"]["explanation"]
    assert explanation.startswith("The model misses the data beyond the noise")  # the misfit first
    assert "Missing: Pure time delay" in explanation and "tau = 0.05" in explanation
    best = body["ranking"][0]
    assert best["effect"] == "time_delay" and best["identifiable"] and best["plausible"]
    assert best["p_value"] < 1e-6 and best["delta_bic"] < 0
    tau = best["parameters"]["time_delay.tau"]
    assert abs(tau["value"] - 0.05) < 4 * tau["std"]
    assert best["after"]["J"] < body["baseline"]["J"]
    # The navion preset states no Ixz: its correction is a candidate without `unknown`.
    assert {c["effect"] for c in body["ranking"]} == set(CATALOG) - {
        "custom_transfer", "tabulated_indicial"
    }  # fmt: skip
    assert body["unknown"] == ["Ixz"] and "not stated" in body["assumed"]["Ixz"]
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
    free = list(DEFAULT_FREE_DERIVATIVES)  # the moment derivatives free, as the name says
    response = _post(client, PLAIN, effects=["inertia_coupling"], free=free)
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


def _records(model: LateralModel, seed: int, count: int, periods: int = 2) -> list[dict]:
    """``count`` noisy manoeuvres of ``model`` flying ``periods`` periods of one multisine (20 s
    each at 50 Hz), as the JSON records of a time history."""
    u = multisine(0.02, (0.5, 15.0), 20.0, 50.0)  # rad; band rad/s; period s; Hz
    noise = {"beta": 1e-3, "p": 5e-3, "r": 2e-3, "phi": 1e-3}  # rad, rad/s, rad/s, rad
    out = []
    for record in noisy_time_histories(
        model, np.tile(u, periods), 50.0, noise, seed, records=count
    ):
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
    """A 4 ms delay: significant (p ~ 1e-83), it changes the phase by 6.3 deg at 30 rad/s:
    named at the default tolerance (3.8 deg, 10 %; with actuator_lag, which a lag that short
    cannot be told from), minor at 10 deg and 20 %."""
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
    shift = delay["largest_shift"]  # none when the selection freed no derivative
    assert delay["phase_change_deg"] < 10.0 and (shift is None or shift["percent"] < 20.0)


def test_a_stated_ixz_is_held_unless_marked_unknown(client) -> None:
    stated = {"aircraft": {"preset": "navion", "Ixz": 0.0}}
    held = _post(client, PLAIN, model=stated).json()
    assert "inertia_coupling" not in {c["effect"] for c in held["ranking"]}
    assert held["unknown"] == [] and held["assumed"] == {}
    assert held["not_tried"]["inertia_coupling"].startswith("Ixz is stated")
    marked = _post(client, PLAIN, model=stated, unknown=["Ixz"]).json()
    assert "inertia_coupling" in {c["effect"] for c in marked["ranking"]}
    assert marked["unknown"] == ["Ixz"] and marked["assumed"] == {}


def test_hidden_ixz_of_an_unstated_navion_is_named_not_described_as_a_delay(client) -> None:
    """A held-out Navion whose true Ixz is 250 slug ft^2; the navion preset states none (0
    assumed), the moment derivatives are held (known), only Cy_p and Cy_r free. Before, Ixz
    was held at 0 and the verdict was out_of_catalog with "a pure delay of 0.0887 s on r
    removes 79 % of the excess" (reduced chi-square 144.8). Now its correction is tried and
    named, dIxz = 250.0 +- 1.1; the refit is within the noise (1.00)."""
    truth = LateralModel(replace(NAVION, Ixz=250.0))
    measured = measurement_data(noisy_frequency_response(truth, IXZ_OMEGA, 0.95, 30, seed=0))
    free = ["Cy_p", "Cy_r"]
    body = _post(client, measured, free=free).json()
    verdict = body["verdict"]
    assert verdict["missing_effect"] == "inertia_coupling", verdict["explanation"]
    assert verdict["kind"] == "missing_single_record"
    dIxz = body["ranking"][0]["parameters"]["inertia_coupling.dIxz"]
    assert abs(dIxz["value"] - 250.0) < 3 * dIxz["std"], dIxz
    assert all(f["proposal"] is None for f in verdict["findings"])
    assert "delay" not in verdict["explanation"]
    assert body["unknown"] == ["Ixz"]
    assert body["assumed"]["Ixz"] == (
        "not stated (by the request or preset 'navion'): 0 assumed, and its correction "
        "inertia_coupling tried"
    )

    stated = {"aircraft": {"preset": "navion", "Ixz": 0.0}}
    held = _post(client, measured, model=stated, free=free).json()
    assert "inertia_coupling" not in {c["effect"] for c in held["ranking"]}
    verdict = held["verdict"]
    assert verdict["kind"] == "out_of_catalog"
    why = "inertia_coupling (Ixz is stated, so held at its value: list 'Ixz' in unknown to try"
    assert why in verdict["explanation"]
    assert why in verdict["findings"][0]["explanation"]


def test_diagnose_refuses_an_unknown_property_and_too_many_replicates(client) -> None:
    response = _post(client, PLAIN, unknown=["mass"])
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "unknown", 0]
    response = _post(client, PLAIN, replicates=[PLAIN] * 5)
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "replicates"]


def _assert_not_independent(response, loc: list) -> str:
    assert response.status_code == 422, response.text
    (error,) = response.json()["detail"]
    assert error["loc"] == ["body", *loc]
    assert "not independent" in error["msg"]
    return error["msg"]


def test_a_replicate_that_is_the_measurement_again_is_refused(client) -> None:
    """A record passed as its own replicate "confirmed" the effect (missing_confirmed)."""
    message = _assert_not_independent(_post(client, HIDDEN, replicates=[HIDDEN]), ["replicates", 0])
    assert f"at all {OMEGA.size} shared frequencies" in message


def test_a_replicate_that_is_a_slice_of_the_measurements_grid_is_refused(client) -> None:
    part = slice(20, 60)
    sliced = {**HIDDEN, "omega_rad_s": HIDDEN["omega_rad_s"][part],
              "channels": {name: {key: values[part] for key, values in channel.items()}
                           for name, channel in HIDDEN["channels"].items()}}  # fmt: skip
    second = measurement_data(noisy_frequency_response(DELAYED, OMEGA, 0.95, 30, seed=3))
    response = _post(client, HIDDEN, replicates=[second, sliced])
    message = _assert_not_independent(response, ["replicates", 1])
    assert "at all 40 shared frequencies" in message


def test_a_time_history_replicate_that_is_a_slice_of_the_measured_record_is_refused(
    client,
) -> None:
    (record,) = _records(DELAYED, seed=4, count=1, periods=3)  # 60 s
    history = {"kind": "time_history", "records": [record], "band_rad_s": [0.5, 15.0],
               "period_s": 20.0}  # fmt: skip
    last_periods = {key: values[1000:] for key, values in record.items()}
    last_periods["t"] = [t - last_periods["t"][0] for t in last_periods["t"]]  # clock set back
    replicate = {**history, "records": [last_periods]}
    message = _assert_not_independent(
        _post(client, history, replicates=[replicate]), ["replicates", 0]
    )
    assert "samples 1000 to 2999" in message


def test_a_record_of_a_time_history_that_repeats_record_1_is_refused_as_its_replicate(
    client,
) -> None:
    (record,) = _records(DELAYED, seed=4, count=1)
    history = {"kind": "time_history", "records": [record, record], "band_rad_s": [0.5, 15.0],
               "period_s": 20.0}  # fmt: skip
    _assert_not_independent(_post(client, history), ["measurement", "records", 1])
    combined = _post(client, history, replicate_records=False)
    assert combined.status_code == 200, combined.text


def test_the_baseline_and_the_accepted_candidate_carry_modes_with_sigma(client) -> None:
    """A delay moves no mode: the refit with it has the truth's modes within 3 sigma (the
    default derivatives free, which move them); the candidates the verdict does not adopt
    carry none."""
    body = _post(client, HIDDEN, free=list(DEFAULT_FREE_DERIVATIVES)).json()
    truth = {m.name: m for m in modes(DELAYED)}
    accepted, *others = body["ranking"]
    assert accepted["effect"] == "time_delay" and accepted["finding"] == "missing"
    assert all(c["modes"] is None for c in others)
    for found in (accepted["modes"], body["baseline_modes"]):
        assert {m["name"] for m in found} == set(truth)
    dutch_roll = next(m for m in accepted["modes"] if m["name"] == "dutch_roll")
    for key, std in [("natural_frequency_rad_s", "natural_frequency_std_rad_s"),
                     ("damping_ratio", "damping_ratio_std")]:  # fmt: skip
        assert 0 < dutch_roll[std] < 0.05 * dutch_roll[key]
        assert abs(dutch_roll[key] - getattr(truth["dutch_roll"], key)) < 3 * dutch_roll[std]

"""From time histories with a hidden effect to the missing effect, through the public API
only: synthesize, estimate and fit, diagnose, add the named effect, refit; the error falls at
each step."""

import pytest

HIDDEN = {"name": "sideslip_vane_lag", "params": {"tau": 0.06}}
RECIPE = {
    "input": {
        "kind": "multisine",
        "amplitude_rad": 0.02,
        "band_rad_s": [0.5, 20.0],
        "duration_s": 60.0,
        "sample_rate_hz": 50.0,
    },
    "noise": {"beta": 2e-4, "p": 1e-3, "r": 5e-4, "phi": 2e-4},
    "records": 4,
    "seed": 21,
}
START = {"aircraft": {"preset": "navion", "Cn_r": -0.11, "Cl_p": -0.42, "Cn_beta_wf": -0.25}}


@pytest.mark.slow
def test_time_histories_with_a_hidden_vane_lag_lead_to_it_and_the_error_falls(client):
    made = client.post("/v1/synthesize", json={"truth": {"effects": [HIDDEN]},
                                               "time_history": RECIPE})  # fmt: skip
    assert made.status_code == 200, made.text
    measurement = made.json()["measurement"]
    assert measurement["kind"] == "time_history"

    fitted = client.post("/v1/fit", json={"model": START, "measurement": measurement})
    assert fitted.status_code == 200, fitted.text
    fitted = fitted.json()
    assert fitted["after"]["J"] < fitted["before"]["J"]

    diagnosis = client.post("/v1/diagnose", json={"model": fitted["model"],
                                                  "measurement": measurement})  # fmt: skip
    assert diagnosis.status_code == 200, diagnosis.text
    verdict = diagnosis.json()["verdict"]
    assert verdict["missing_effect"] == HIDDEN["name"], verdict["explanation"]

    improved = {**fitted["model"], "effects": [{"name": verdict["missing_effect"]}]}
    refit = client.post("/v1/fit", json={"model": improved, "measurement": measurement})
    assert refit.status_code == 200, refit.text
    refit = refit.json()
    assert refit["after"]["J"] < fitted["after"]["J"]
    assert refit["after"]["reduced_chi_square"] < fitted["after"]["reduced_chi_square"]
    assert refit["after"]["reduced_chi_square"] < 1.5
    tau = refit["estimates"]["sideslip_vane_lag.tau"]
    assert abs(tau["value"] - 0.06) < 4 * tau["std"]

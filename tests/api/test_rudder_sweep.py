"""A rudder sweep with a lateral accelerometer, uploaded as CSV, compared and fitted (issue 9).

The flights are simulated by python-control on the state-space matrices written out in
``tests/reference.py`` from docs/model.md's equations, for the ``t37`` preset's numbers: white
rudder noise, the aileron held at trim, 2 % sensor noise on every output, ``ay`` included.
"""

import json

import control
import numpy as np
import pytest

from tests.reference import written_out_state_space

T37 = {"preset": "t37"}
RATE_HZ, DURATION_S, RECORDS = 50.0, 60.0, 4
BAND = (0.8, 12.0)  # rad/s
OUTPUT_COLUMNS = ("beta", "p", "r", "phi", "ay")


@pytest.fixture(scope="module")
def t37(client) -> dict:
    """The t37 preset's fields, as the service lists them."""
    return client.get("/v1/presets/t37").json()["aircraft"]


def _flights(aircraft: dict, *, aileron_too: bool = False) -> list[dict[str, np.ndarray]]:
    """Records of white rudder noise (0.02 rad) through python-control, forced_response
    interpolating the input linearly (a sinc^2 loss of 0.05 dB at 12 rad/s at 50 Hz, well
    inside the noise); with ``aileron_too`` the aileron moves as much at the same time."""
    system = control.ss(*written_out_state_space(aircraft))
    t = np.arange(int(DURATION_S * RATE_HZ)) / RATE_HZ
    rng = np.random.default_rng(11)
    records = []
    for _ in range(RECORDS):
        rudder = 0.02 * rng.standard_normal(t.size)
        aileron = 0.02 * rng.standard_normal(t.size) if aileron_too else np.zeros(t.size)
        y = control.forced_response(system, t, np.vstack([aileron, rudder])).outputs
        y += 0.02 * y.std(axis=1, keepdims=True) * rng.standard_normal(y.shape)
        records.append(
            {
                "t": t,
                "delta_a": aileron,
                "delta_r": rudder,
                **dict(zip(OUTPUT_COLUMNS, y, strict=True)),
            }
        )
    return records


def _csv_files(records: list[dict[str, np.ndarray]]) -> list:
    columns = ("t", "delta_a", "delta_r", *OUTPUT_COLUMNS)
    files = []
    for i, record in enumerate(records):
        rows = [",".join(columns)]
        rows += [
            ",".join(repr(float(x)) for x in row)
            for row in zip(*(record[c] for c in columns), strict=True)
        ]
        files.append(("measurement", (f"rudder{i}.csv", "\n".join(rows), "text/csv")))
    return files


def _form(model: dict) -> dict:
    return {
        "model": json.dumps(model), "band_low_rad_s": str(BAND[0]),
        "band_high_rad_s": str(BAND[1]),
    }  # fmt: skip


def test_an_uploaded_rudder_sweep_with_ay_matches_the_model_within_its_noise(client, t37):
    files = _csv_files(_flights(t37))

    response = client.post("/v1/compare/upload", data=_form({"aircraft": T37}), files=files)

    assert response.status_code == 200, response.text
    body = response.json()
    assert set(body["channels"]) == {f"{o}/delta_r" for o in OUTPUT_COLUMNS}
    assert body["failing_bands"] == [], body["verdict"]


def test_a_rudder_sweep_fits_the_directional_derivatives_back(client, t37):
    """Start 30 % off in Cn_dr, Cn_r, Cn_beta and Cy_beta; the fit of the estimated rudder
    responses brings each back to within 4 of its standard errors."""
    records = _flights(t37)
    measurement = {
        "kind": "time_history",
        "records": [{k: v.tolist() for k, v in r.items()} for r in records],
        "band_rad_s": list(BAND),
    }
    free = ["Cn_dr", "Cn_r", "Cn_beta", "Cy_beta", "Cy_dr", "Cl_dr"]
    start = {
        "aircraft": {**T37, **{k: 1.3 * t37[k] for k in ("Cn_dr", "Cn_r", "Cn_beta", "Cy_beta")}}
    }

    response = client.post(
        "/v1/fit", json={"model": start, "measurement": measurement, "free": free}
    )

    assert response.status_code == 200, response.text
    body = response.json()
    assert body["status"] == "converged"
    for name in free:
        estimate = body["estimates"][name]
        assert abs(estimate["value"] - t37[name]) < 4.0 * estimate["std"], (name, estimate)
    assert body["after"]["J"] < body["before"]["J"]


def test_default_free_derivatives_of_a_rudder_sweep_with_ay_include_the_rudders(client, t37):
    records = _flights(t37)
    measurement = {
        "kind": "time_history",
        "records": [{k: v.tolist() for k, v in r.items()} for r in records],
        "band_rad_s": list(BAND),
    }

    response = client.post("/v1/fit", json={"model": {"aircraft": T37}, "measurement": measurement})

    assert response.status_code == 200, response.text
    free = set(response.json()["estimates"])
    assert {"Cl_dr", "Cn_dr", "Cy_dr", "Cy_beta"} <= free
    assert not {name for name in free if name.endswith("_da")}  # no aileron response measured


def test_records_with_both_inputs_moving_give_the_conditioned_responses_of_both(client, t37):
    """Aileron and rudder white noise at once (issue 10): the conditioned estimate of all ten
    pairs matches the model within its noise."""
    files = _csv_files(_flights(t37, aileron_too=True))

    response = client.post("/v1/compare/upload", data=_form({"aircraft": T37}), files=files)

    assert response.status_code == 200, response.text
    body = response.json()
    assert set(body["channels"]) == {
        *OUTPUT_COLUMNS, *(f"{o}/delta_r" for o in OUTPUT_COLUMNS)
    }  # fmt: skip
    assert body["failing_bands"] == [], body["verdict"]


def test_a_rudder_sweep_against_an_aircraft_without_rudder_data_is_refused(client, t37):
    files = _csv_files(_flights(t37))

    response = client.post("/v1/compare/upload", data=_form({}), files=files)  # the navion

    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert "no control power in delta_r" in error["msg"]


def test_a_synthesized_rudder_sweep_with_ay_compares_within_its_noise(client):
    recipe = {
        "input": {"kind": "multisine", "surface": "delta_r", "amplitude_rad": 0.03,
                  "band_rad_s": [0.5, 12.0], "duration_s": 40.0, "sample_rate_hz": 50.0},
        "noise": {"r": 0.001, "ay": 0.05},
        "channels": ["beta", "r", "ay"],
        "records": 3,
        "seed": 2,
    }  # fmt: skip
    synthesized = client.post(
        "/v1/synthesize", json={"truth": {"aircraft": T37}, "time_history": recipe}
    )
    assert synthesized.status_code == 200, synthesized.text
    measurement = synthesized.json()["measurement"]
    assert set(measurement["records"][0]) == {"t", "delta_r", "beta", "r", "ay"}

    compared = client.post(
        "/v1/compare", json={"model": {"aircraft": T37}, "measurement": measurement}
    )

    assert compared.status_code == 200, compared.text
    assert set(compared.json()["channels"]) == {"beta/delta_r", "r/delta_r", "ay/delta_r"}
    assert compared.json()["failing_bands"] == []


def test_a_study_of_a_rudder_sweep_holds_its_pairs_and_its_error_falls(client, store, t37):
    files = _csv_files(_flights(t37))
    start = {"aircraft": {**T37, "Cn_dr": 1.3 * t37["Cn_dr"]}}
    created = client.post("/v1/studies/upload", data=_form(start), files=files)
    assert created.status_code == 201, created.text
    study = created.json()

    refit = client.post(
        f"/v1/studies/{study['id']}/iterations", json={"free": ["Cn_dr", "Cl_dr", "Cy_dr"]}
    )

    assert refit.status_code == 201, refit.text
    before, after = study["iterations"][0]["costs"], refit.json()["costs"]
    assert set(before["channels"]) == {f"{o}/delta_r" for o in OUTPUT_COLUMNS}
    assert after["J"] < before["J"]
    assert refit.json()["parameters"]["Cn_dr"] == pytest.approx(t37["Cn_dr"], rel=0.05)

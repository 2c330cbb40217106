"""A pair that its input does not excite is left out of a time history's estimate, said so in
``estimation.dropped_pairs``, and the other pairs are estimated, compared, fitted and stored.

The flight: one record in which the aileron and the rudder move at once (independent white
noise, the aileron a twentieth of the rudder, as in a rudder sweep with small aileron
corrections), simulated by python-control on the whole-airframe state space written out in
``tests/reference.py``. The aircraft has no aileron side force (``Cy_da = 0``, as the pa28 and
the Cessna 172), ``Cy_p = Cy_r = 0`` and the accelerometer at the centre of gravity, so the
aileron reaches ``ay`` only through sideslip, and the accelerometer's noise (0.08 ft/s^2)
drowns that: ``ay/delta_a`` is below the coherence threshold, ``ay/delta_r`` well above it.
"""

import re
from typing import Any

import control
import numpy as np
import pytest

from tests.reference import WHOLE_AIRFRAME, written_out_state_space

RATE_HZ, DURATION_S = 50.0, 120.0
BAND = (0.8, 12.0)  # rad/s
AILERON, RUDDER = 0.001, 0.02  # standard deviations of the white inputs, rad
OUTPUTS = ("beta", "p", "r", "phi", "ay")
NOISE = np.array([2e-5, 2e-5, 2e-5, 2e-5, 0.08])  # rad, rad/s, rad/s, rad, ft/s^2
AIRCRAFT = {**WHOLE_AIRFRAME, "Cy_p": 0.0, "Cy_r": 0.0, "sensor_x": 0.0, "sensor_z": 0.0}
MODEL = {"aircraft": {"preset": None, "tail": "none", **AIRCRAFT}}
SYSTEM = control.ss(*written_out_state_space(AIRCRAFT))
ALL_PAIRS = {name for o in OUTPUTS for name in (o, f"{o}/delta_r")}
REASON = r"[0-2] of \d+ points with coherence >= 0.6: {} not excited by delta_a in this band"


def _record(noise: np.ndarray = NOISE) -> dict[str, Any]:
    t = np.arange(int(DURATION_S * RATE_HZ)) / RATE_HZ
    rng = np.random.default_rng(3)
    aileron, rudder = AILERON * rng.standard_normal(t.size), RUDDER * rng.standard_normal(t.size)
    y = control.forced_response(SYSTEM, t, np.vstack([aileron, rudder])).outputs
    y += noise[:, None] * rng.standard_normal(y.shape)
    columns = {"t": t, "delta_a": aileron, "delta_r": rudder, **dict(zip(OUTPUTS, y, strict=True))}
    return {name: values.tolist() for name, values in columns.items()}


TIME_HISTORY = {"kind": "time_history", "records": [_record()], "band_rad_s": list(BAND)}


@pytest.fixture(scope="module")
def estimate(client) -> dict[str, Any]:
    response = client.post("/v1/measurements/estimate", json=TIME_HISTORY)
    assert response.status_code == 200, response.text
    return response.json()


def test_the_flight_is_the_case_claimed(estimate):
    """The truth's partial coherence (independent white inputs and noise, so ``|H|^2 s_u^2 /
    (|H|^2 s_u^2 + s_n^2)``): ay/delta_a below 0.3 over the grid, ay/delta_r above 0.9."""
    omega = np.array(estimate["measurement"]["omega_rad_s"])
    H = control.frequency_response(SYSTEM, omega).complex[OUTPUTS.index("ay")]
    signal = np.abs(H) ** 2 * np.array([[AILERON**2], [RUDDER**2]])
    coherence = signal / (signal + NOISE[-1] ** 2)
    assert coherence[0].max() < 0.3 and coherence[1].min() > 0.9


def test_the_unexcited_pair_is_left_out_and_said_so(estimate):
    channels = estimate["measurement"]["channels"]
    dropped = estimate["estimation"]["dropped_pairs"]
    assert "ay" in dropped and re.fullmatch(REASON.format("ay"), dropped["ay"])
    assert set(channels) | set(dropped) == ALL_PAIRS and not set(channels) & set(dropped)
    assert {"p", "phi"} | {f"{o}/delta_r" for o in OUTPUTS} <= set(channels)
    assert set(estimate["dropped_points"]) == set(channels)
    for name, reason in dropped.items():  # the aileron's directional pairs, drowned alike
        assert re.fullmatch(REASON.format(name), reason), reason


def test_the_excited_pair_of_the_same_output_is_within_its_stated_error(estimate):
    omega = np.array(estimate["measurement"]["omega_rad_s"])
    ay = estimate["measurement"]["channels"]["ay/delta_r"]
    truth = control.frequency_response(SYSTEM, omega).complex[OUTPUTS.index("ay"), 1]
    used = np.array(ay["coherence"]) >= 0.6
    error_db = np.array(ay["magnitude_db"]) - 20.0 * np.log10(np.abs(truth))
    error_deg = (np.array(ay["phase_deg"]) - np.degrees(np.angle(truth)) + 180.0) % 360.0 - 180.0
    assert used.sum() >= 0.9 * omega.size
    assert np.all(np.abs(error_db[used]) < 4.0 * np.array(ay["std_magnitude_db"])[used])
    assert np.all(np.abs(error_deg[used]) < 4.0 * np.array(ay["std_phase_deg"])[used])


def test_a_fit_and_a_comparison_of_the_record_use_the_pairs_left(client, estimate):
    compared = client.post("/v1/compare", json={"model": MODEL, "measurement": TIME_HISTORY})
    fitted = client.post("/v1/fit", json={"model": MODEL, "measurement": TIME_HISTORY})

    assert compared.status_code == 200, compared.text
    assert set(compared.json()["channels"]) == set(estimate["measurement"]["channels"])
    assert fitted.status_code == 200, fitted.text
    assert fitted.json()["status"] == "converged"


def test_a_study_of_the_record_keeps_the_dropped_pairs(client, store, estimate):
    response = client.post("/v1/studies", json={"measurement": TIME_HISTORY, "model": MODEL})
    assert response.status_code == 201, response.text
    study = response.json()
    assert study["provenance"]["estimation"] == estimate["estimation"]
    assert set(study["provenance"]["records_by_channel"]) == set(
        estimate["measurement"]["channels"]
    )
    document = client.get(f"/v1/studies/{study['id']}/export").json()
    assert client.post("/v1/studies/import", json=document).status_code == 201
    document["provenance"]["estimation"]["dropped_pairs"] = {}
    refused = client.post("/v1/studies/import", json=document)
    assert refused.status_code == 422
    [error] = refused.json()["detail"]
    assert error["loc"][:4] == ["body", "provenance", "estimation", "dropped_pairs"]


def test_no_usable_pair_is_a_422_listing_every_pair(client):
    """Sensors 10000 times noisier: no pair keeps 3 usable points."""
    drowned = {**TIME_HISTORY, "records": [_record(1e4 * NOISE)]}

    response = client.post("/v1/measurements/estimate", json=drowned)

    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "records", 0, "beta"]
    listed = re.findall(r"(\w+/delta_[ar]) \(\d+ of \d+ points", error["msg"])
    assert sorted(listed) == sorted(f"{o}/{i}" for o in OUTPUTS for i in ("delta_a", "delta_r"))

"""POST /v1/models/state-space: the JSON loaded into python-control reproduces the model."""

import control
import numpy as np

from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG
from app.physics.model import LateralModel

OMEGA = np.geomspace(0.1, 30.0, 300)
LAGS = [{"name": "actuator_lag", "params": {"tau": 0.07}}, {"name": "sideslip_vane_lag"},
        {"name": "custom_transfer", "settings": {"target": "output:p", "numerator": [30.0],
                                                 "denominator": [1.0, 30.0]}}]  # fmt: skip
UNSTEADY = [{"name": "unsteady_sidewash"}, {"name": "unsteady_tail_sideforce"}]


def export(client, effects, **body):
    model = {"aircraft": {"preset": "navion"}, "effects": effects}
    return client.post("/v1/models/state-space", json={"model": model, **body})


def python_control_response(body) -> np.ndarray:
    system = control.ss(body["A"], body["B"], body["C"], body["D"])
    return control.frequency_response(system, OMEGA).frdata


def test_rational_channel_filters_export_exactly(client):
    response = export(client, LAGS)
    assert response.status_code == 200
    body = response.json()
    assert body["exact"] is True and body["approximation"] is None
    assert body["inputs"] == ["delta_a", "delta_r"]
    assert body["outputs"] == ["beta", "p", "r", "phi", "ay"]
    assert body["states"][:4] == ["beta", "p", "r", "phi"]
    assert len(body["states"]) == len(body["A"]) == 7
    effects = (CATALOG["actuator_lag"]({"tau": 0.07}), CATALOG["sideslip_vane_lag"](),
               CATALOG["custom_transfer"](target="output:p", numerator=[30.0],
                                          denominator=[1.0, 30.0]))  # fmt: skip
    expected = LateralModel(NAVION, effects).frequency_response(OMEGA)
    scale = np.max(np.abs(expected), axis=-1, keepdims=True)
    error = np.abs(python_control_response(body) - expected) / np.where(scale > 0, scale, 1)
    assert np.max(error) < 1e-9


def test_the_unsteady_model_is_fitted_over_the_band_within_its_stated_error(client):
    response = export(client, UNSTEADY, band_rad_s=[0.1, 30.0], lags_per_decade=4)
    assert response.status_code == 200
    body = response.json()
    assert body["exact"] is False
    approximation = body["approximation"]
    assert approximation["worst_magnitude_db"] < 0.01
    assert approximation["worst_phase_deg"] < 0.05
    assert approximation["spurious_poles"] == []
    model = LateralModel(NAVION, tuple(CATALOG[e["name"]]() for e in UNSTEADY))
    expected = model.frequency_response(OMEGA)
    ratio = python_control_response(body)[:, 0] / expected[:, 0]  # the Navion's aileron
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) <= approximation["worst_magnitude_db"]
    assert np.max(np.abs(np.angle(ratio, deg=True))) <= approximation["worst_phase_deg"]


def test_a_model_without_exact_state_space_needs_a_band(client):
    response = export(client, UNSTEADY)
    assert response.status_code == 422
    error = response.json()["detail"][0]
    assert error["loc"] == ["body", "band_rad_s"]
    assert "unsteady_sidewash" in error["msg"] and "give band_rad_s" in error["msg"]
    delayed = export(client, [{"name": "time_delay"}])
    assert delayed.status_code == 422
    assert "it has a delay" in delayed.json()["detail"][0]["msg"]


def test_a_delay_is_exported_as_a_pade_approximant(client):
    response = export(client, [{"name": "time_delay", "params": {"tau": 0.05}}],
                      band_rad_s=[0.1, 30.0])  # fmt: skip
    assert response.status_code == 200
    approximation = response.json()["approximation"]
    assert approximation["lag_states"] == 0
    assert set(approximation["pade_order"]) == {"input:delta_a", "input:delta_r"}
    assert approximation["worst_phase_deg"] < 0.1


def test_a_band_must_increase(client):
    response = export(client, UNSTEADY, band_rad_s=[30.0, 0.1])
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "band_rad_s"]


def test_an_aircraft_whose_values_vanish_is_a_422_at_the_aircraft(client):
    """Fuzzing found a 500: values of 5e-324 (the smallest double) make no finite state space."""
    tiny = {name: 5e-324 for name in ("Ix", "Iz", "V", "mass", "rho", "span", "wing_area",
                                      "wing_chord", "Zv", "tail_area", "tail_chord")}  # fmt: skip
    model = {"aircraft": {"preset": "navion", **tiny}, "effects": [{"name": "actuator_lag"}]}
    response = client.post("/v1/models/state-space", json={"model": model, "band_rad_s": [0.1, 30]})
    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"] == ["body", "model", "aircraft"]

"""GET /v1/presets and GET /v1/presets/{name}: the seed's Navion, in imperial and SI units."""

import pytest

from app.physics.aircraft import NUMERIC_FIELDS

NAVION = {
    "mass": 91.55, "Ix": 1284.08, "Iz": 3234.72, "span": 33.38, "wing_chord": 5.7,
    "tail_chord": 3.1, "wing_area": 184.0, "tail_area": 12.5, "lv": 17.13, "Zv": 2.0,
    "V": 240.0, "rho": 0.00205,
    "Cy_r": 5.24, "Cy_p": 4.7, "Cl_r": 0.11, "Cl_p": -0.49, "Cl_da": 0.154,
    "Cn_r": -0.09, "Cn_p": -0.04, "Cn_da": -0.004,
    "Cl_beta_wf": -0.029, "Cn_beta_wf": -0.229, "Cy_beta_v": -2.08, "dsigma_dbeta": -0.1177,
}  # fmt: skip
"""MODEL.md's Navion (seed Table 1 and text), slug / ft / s and per rad."""

SI_FACTORS = {
    "mass": 14.59390294, "Ix": 1.35581795, "Iz": 1.35581795,
    "span": 0.3048, "wing_chord": 0.3048, "tail_chord": 0.3048, "lv": 0.3048, "Zv": 0.3048,
    "V": 0.3048, "wing_area": 0.09290304, "tail_area": 0.09290304, "rho": 515.378818,
}  # fmt: skip
"""Imperial -> SI (NIST SP 811 factors, to their printed digits); derivatives are unchanged."""


def test_presets_lists_the_navion_with_every_aircraft_field(client):
    response = client.get("/v1/presets")
    assert response.status_code == 200
    (navion,) = [p for p in response.json() if p["name"] == "navion"]
    assert navion["description"]
    aircraft = navion["aircraft"]
    assert set(NUMERIC_FIELDS) == set(NAVION)  # the physics' fields are the ones typed here
    assert {k: aircraft[k] for k in NAVION} == NAVION
    assert aircraft["units"] == "imperial"
    assert aircraft["tail_moment_reference"] == "mean_chord"


def test_preset_in_si_converts_dimensional_fields_only(client):
    response = client.get("/v1/presets/navion", params={"units": "si"})
    assert response.status_code == 200
    aircraft = response.json()["aircraft"]
    assert aircraft["units"] == "si"
    for name, value in NAVION.items():
        assert aircraft[name] == pytest.approx(value * SI_FACTORS.get(name, 1.0), rel=1e-8)


def test_unknown_preset_is_404_naming_it(client):
    response = client.get("/v1/presets/cessna")
    assert response.status_code == 404
    assert "cessna" in response.json()["detail"]
    assert "navion" in response.json()["detail"]

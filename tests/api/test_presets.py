"""GET /v1/presets and GET /v1/presets/{name}: the seed's Navion, in imperial and SI units."""

import pytest

from app.physics.aircraft import NUMERIC_FIELDS
from tests.reference import NAVION_NUMBERS

NAVION = NAVION_NUMBERS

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

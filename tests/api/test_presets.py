"""GET /v1/presets and GET /v1/presets/{name}: the seed's Navion, in imperial and SI units."""

import pytest

from app.schemas.aircraft import (
    FIN_GEOMETRY_FIELDS,
    SPEC_NUMERIC_FIELDS,
    WHOLE_AIRFRAME_FIELDS,
    ZERO_BY_DEFAULT,
)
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
    # the seed form's fields are the ones typed here, and those the seed does not give are 0
    seed_form = set(SPEC_NUMERIC_FIELDS) - set(WHOLE_AIRFRAME_FIELDS) - set(FIN_GEOMETRY_FIELDS)
    assert seed_form - set(ZERO_BY_DEFAULT) == set(NAVION)
    assert {k: aircraft[k] for k in NAVION} == NAVION
    assert all(aircraft[k] == 0.0 for k in ZERO_BY_DEFAULT)
    assert all(aircraft[k] is None for k in WHOLE_AIRFRAME_FIELDS)
    assert aircraft["tail"] == "seed" and navion["inputs"] == ["delta_a"]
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

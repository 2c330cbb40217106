"""GET /v1/effects: the catalog, with the seed's parameters as defaults (MODEL.md)."""

from app.physics.effects import CATALOG

SEED_DEFAULTS = {
    "unsteady_sidewash": {"F": 0.318, "G": 3.04, "H": 1.330},
    "unsteady_tail_sideforce": {"y": 0.151, "z": 0.680},
}
"""The seed's unsteady parameters (seed text, MODEL.md)."""


def test_effects_lists_every_effect_of_the_catalog(client):
    response = client.get("/v1/effects")
    assert response.status_code == 200
    effects = response.json()
    assert [e["name"] for e in effects] == list(CATALOG)
    for effect in effects:
        assert effect["description"] and effect["documentation"]
        for p in effect["parameters"]:
            assert p["unit"] and p["description"]
            assert p["lower"] <= p["default"] <= p["upper"], (effect["name"], p)


def test_seed_effects_default_to_the_seed_parameters(client):
    effects = {e["name"]: e for e in client.get("/v1/effects").json()}
    for name, defaults in SEED_DEFAULTS.items():
        assert {p["name"]: p["default"] for p in effects[name]["parameters"]} == defaults
    assert effects["unsteady_sidewash"]["rational"] is False  # the Ei term (seed eq. 14)
    assert effects["unsteady_sidewash"]["replaces"] == "sidewash"
    assert effects["unsteady_tail_sideforce"]["replaces"] == "tail_sideforce"

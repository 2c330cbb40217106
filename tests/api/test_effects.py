"""GET /v1/effects: the catalog, with the seed's parameters as defaults (MODEL.md); POST
/v1/effects/applicability: which effects can act on an aircraft, as the model itself decides."""

import pytest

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


# A whole airframe (the T-37's fifteen derivatives) with the fin of the seed's Navion: the two
# unsteady tail terms need its area, arms, chords, side-force slope and sidewash gradient.
FIN = {"tail_area": 12.0, "lv": 16.0, "Zv": 3.0, "tail_chord": 3.5, "wing_chord": 5.7,
       "Cy_beta_v": -2.5, "dsigma_dbeta": 0.2}  # fmt: skip


def whole_airframe(client, **fin: float) -> dict:
    aircraft = client.get("/v1/presets").json()
    t37 = next(p for p in aircraft if p["name"] == "t37")["aircraft"]
    return {**t37, "preset": None, **fin}


@pytest.mark.parametrize("fin", [{}, FIN, {k: v for k, v in FIN.items() if k != "dsigma_dbeta"}])
def test_applicability_says_what_each_effect_needs_and_the_model_agrees(client, fin):
    aircraft = whole_airframe(client, **fin)
    response = client.post("/v1/effects/applicability", json={"aircraft": aircraft})
    assert response.status_code == 200, response.text
    answers = {a["name"]: a for a in response.json()}
    assert set(answers) == {n for n, e in CATALOG.items() if not e.required_settings}

    # Every answer is the model's own: an effect that applies computes, one that does not is
    # the frequency response's 422, whose message holds the reason given here.
    for name in ("unsteady_sidewash", "unsteady_tail_sideforce", "wing_body_sideforce"):
        body = {"aircraft": aircraft, "models": {"m": {"effects": [{"name": name}]}},
                "frequency": {"omega": [1.0, 3.0]}}  # fmt: skip
        computed = client.post("/v1/frequency-response", json=body)
        if answers[name]["applies"]:
            assert answers[name]["reason"] is None
            assert computed.status_code == 200, (name, computed.text)
        else:
            assert computed.status_code == 422, name
            assert answers[name]["reason"] in computed.json()["detail"][0]["msg"]
    tail = {n: answers[n]["applies"] for n in ("unsteady_sidewash", "unsteady_tail_sideforce")}
    expected = {
        0: {"unsteady_sidewash": False, "unsteady_tail_sideforce": False},  # no fin given
        7: {"unsteady_sidewash": True, "unsteady_tail_sideforce": True},
        6: {"unsteady_sidewash": False, "unsteady_tail_sideforce": True},  # no gradient
    }[len(fin)]
    assert tail == expected

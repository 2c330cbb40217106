"""POST /v1/frequency-response: MODEL.md's reference numbers through HTTP, and every bad-input
rule of issue 2 rejected with a 422 that names the field."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from app.config import get_settings
from app.main import create_app
from app.physics.aircraft import NAVION, NUMERIC_FIELDS
from app.physics.model import LateralModel
from tests.reference import REFERENCE_TABLE

URL = "/v1/frequency-response"

REFERENCE = REFERENCE_TABLE

REFERENCE_OMEGA = sorted({row[0] for row in REFERENCE})


def wrapped(degrees: float) -> float:
    """An angle in degrees brought into (-180, 180]."""
    return 180.0 - (180.0 - degrees) % 360.0


def assert_rejected(response, loc: list, *words: str) -> dict:
    """A 422 with an error at ``loc`` whose message holds every one of ``words``."""
    assert response.status_code == 422, response.text
    errors = [e for e in response.json()["detail"] if e["loc"] == loc]
    assert errors, f"no error at {loc}: {response.json()['detail']}"
    for word in words:
        assert word in errors[0]["msg"], errors[0]["msg"]
    return errors[0]


@pytest.fixture(scope="module")
def seed_answer(client) -> dict:
    """The default models (steady, unsteady) at the table's frequencies."""
    response = client.post(URL, json={"frequency": {"omega": REFERENCE_OMEGA}})
    assert response.status_code == 200, response.text
    return response.json()


# -- the numbers ------------------------------------------------------------------------------
@pytest.mark.parametrize(("omega", "channel", "s_db", "s_deg", "u_db", "u_deg"), REFERENCE)
def test_default_models_match_model_md_table(seed_answer, omega, channel, s_db, s_deg, u_db, u_deg):
    i = seed_answer["omega_rad_s"].index(omega)
    for model, db, deg in (("steady", s_db, s_deg), ("unsteady", u_db, u_deg)):
        bode = seed_answer["responses"][model][channel]
        assert bode["magnitude_db"][i] == pytest.approx(db, abs=1e-3), model
        assert wrapped(bode["phase_deg"][i] - deg) == pytest.approx(0.0, abs=1e-2), model


def test_modes_match_model_md(seed_answer):
    steady = {m["name"]: m for m in seed_answer["modes"]["steady"]}
    assert steady["roll"]["eigenvalue"]["real"] == pytest.approx(-9.2381, abs=1e-4)
    assert steady["spiral"]["eigenvalue"]["real"] == pytest.approx(0.0259, abs=1e-4)
    dutch_roll = steady["dutch_roll"]
    assert dutch_roll["eigenvalue"] == pytest.approx({"real": -0.5951, "imag": 4.8559}, abs=1e-4)
    assert dutch_roll["natural_frequency_rad_s"] == pytest.approx(4.8922, abs=1e-4)
    assert dutch_roll["damping_ratio"] == pytest.approx(0.1216, abs=1e-4)
    assert dutch_roll["time_constant_s"] is None
    unsteady = {m["name"]: m for m in seed_answer["modes"]["unsteady"]}["dutch_roll"]
    assert unsteady["eigenvalue"] == pytest.approx({"real": -0.4147, "imag": 4.9409}, abs=1e-4)
    assert unsteady["damping_ratio"] == pytest.approx(0.0836, abs=1e-4)
    assert unsteady["converged"] is True


def test_fields_of_a_channel_agree_and_phase_is_continuous(client):
    frequency = {"start": 0.01, "stop": 100.0, "points": 2000, "spacing": "log"}
    answer = client.post(URL, json={"frequency": frequency}).json()
    assert answer["omega_rad_s"] == pytest.approx(np.geomspace(0.01, 100.0, 2000), rel=1e-12)
    for model in ("steady", "unsteady"):
        for channel, bode in answer["responses"][model].items():
            h = np.array(bode["real"]) + 1j * np.array(bode["imag"])
            phase = np.array(bode["phase_deg"])
            assert np.abs(np.diff(phase)).max() < 180.0, (model, channel)
            assert -180.0 < phase[0] <= 180.0
            assert np.array(bode["magnitude_db"]) == pytest.approx(20 * np.log10(np.abs(h)))
            assert np.cos(np.radians(phase)) == pytest.approx(np.cos(np.angle(h)), abs=1e-12)
            assert np.sin(np.radians(phase)) == pytest.approx(np.sin(np.angle(h)), abs=1e-12)


def test_hz_frequencies_are_converted_to_rad_s(client):
    frequency = {"start": 0.1, "stop": 2.0, "points": 5, "spacing": "linear", "unit": "Hz"}
    answer = client.post(URL, json={"frequency": frequency}).json()
    assert answer["omega_rad_s"] == pytest.approx(2 * math.pi * np.linspace(0.1, 2.0, 5))


def test_si_navion_gives_the_imperial_response(client):
    """The equations are homogeneous: only g's rounding (32.174 ft/s^2 against 9.80665 m/s^2,
    1.6e-6 apart) separates the two unit systems; ay is in ft/s^2 against m/s^2."""
    body = {"frequency": {"omega": REFERENCE_OMEGA}}
    imperial = client.post(URL, json=body).json()["responses"]
    si = client.post(URL, json={**body, "aircraft": {"units": "si"}}).json()["responses"]
    for model in imperial:
        for channel in imperial[model]:
            a, b = imperial[model][channel], si[model][channel]
            h_a, h_b = (np.array(x["real"]) + 1j * np.array(x["imag"]) for x in (a, b))
            if channel.startswith("ay"):
                h_b = h_b / 0.3048  # m/s^2 -> ft/s^2
            assert np.abs(h_b - h_a) / np.abs(h_a) == pytest.approx(0.0, abs=1e-5)


def test_named_models_and_overrides_are_resolved(client):
    body = {
        "aircraft": {"preset": "navion", "V": 260.0},
        "models": {"sidewash": {"effects": [{"name": "unsteady_sidewash", "params": {"F": 0.2}}]}},
        "frequency": {"omega": [5.0]},
    }
    answer = client.post(URL, json=body).json()
    assert set(answer["responses"]) == set(answer["modes"]) == {"sidewash"}
    resolved = answer["resolved"]
    assert resolved["aircraft"]["V"] == 260.0
    assert resolved["aircraft"]["mass"] == 91.55
    assert set(NUMERIC_FIELDS) <= set(resolved["aircraft"])
    (effect,) = resolved["models"]["sidewash"]["effects"]
    assert effect["params"] == {"F": 0.2, "G": 3.04, "H": 1.33}
    assert resolved["frequency"] == {"omega": [5.0], "unit": "rad/s"}


def test_default_models_are_the_seed_steady_and_unsteady(seed_answer):
    models = seed_answer["resolved"]["models"]
    assert models["steady"] == {"effects": []}
    params = {e["name"]: e["params"] for e in models["unsteady"]["effects"]}
    assert params == {
        "unsteady_sidewash": {"F": 0.318, "G": 3.04, "H": 1.33},
        "unsteady_tail_sideforce": {"y": 0.151, "z": 0.68},
    }


# -- results that cannot be a 200 -------------------------------------------------------------
def test_frequency_on_an_undamped_pole_is_rejected_naming_frequency(client):
    """Cn_r chosen so that the steady Dutch roll has zero damping; its frequency is a pole."""

    def dutch_roll(cn_r: float) -> complex:
        A = LateralModel(NAVION.with_values(Cn_r=cn_r)).state_space(0j)[0]
        roots = np.linalg.eigvals(A)
        return roots[np.argmax(roots.imag)]

    cn_r = brentq(lambda c: dutch_roll(c).real, -0.09, 0.3, xtol=1e-16, rtol=1e-15)
    body = {
        "aircraft": {"Cn_r": cn_r},
        "models": {"steady": {"effects": []}},
        "frequency": {"omega": [dutch_roll(cn_r).imag]},
    }
    assert_rejected(client.post(URL, json=body), ["body", "frequency"], "singular", "pole")


def test_channel_without_control_power_is_rejected_not_minus_infinity(client):
    body = {"aircraft": {"Cl_da": 0.0, "Cn_da": 0.0}, "frequency": {"omega": [1.0]}}
    assert_rejected(
        client.post(URL, json=body), ["body", "models", "steady"], "finite", "no control"
    )


def test_an_input_without_control_power_is_left_out_of_the_answer(client):
    """Rudder data but no aileron data: the rudder pairs only (the aileron's would be 0)."""
    aircraft = {"Cl_da": 0.0, "Cn_da": 0.0, "Cy_dr": 0.144, "Cl_dr": 0.0107, "Cn_dr": -0.072}
    response = client.post(URL, json={"aircraft": aircraft, "frequency": {"omega": [1.0]}})
    assert response.status_code == 200, response.text
    assert set(response.json()["responses"]["steady"]) == {
        f"{output}/delta_r" for output in ("beta", "p", "r", "phi", "ay")
    }


def test_overflowing_inputs_are_rejected_not_nan(client):
    body = {"aircraft": {"V": 1e300}, "frequency": {"omega": [1.0]}}
    assert_rejected(client.post(URL, json=body), ["body", "aircraft"], "overflow")


# -- one test per bad-input rule --------------------------------------------------------------
def post_raw(client, text: str):
    """POST a body that JSON allows Python to write but not to parse strictly (Infinity, NaN)."""
    return client.post(URL, content=text, headers={"content-type": "application/json"})


def test_non_positive_mass_is_rejected(client):
    response = client.post(URL, json={"aircraft": {"mass": 0.0}})
    assert_rejected(response, ["body", "aircraft", "mass"], "greater than 0")


def test_infinite_density_is_rejected(client):
    response = post_raw(client, '{"aircraft": {"rho": Infinity}}')
    error = assert_rejected(response, ["body", "aircraft", "rho"], "finite")
    assert error["input"] == "Infinity"


def test_nan_derivative_is_rejected(client):
    response = post_raw(client, '{"aircraft": {"Cn_r": NaN}}')
    assert_rejected(response, ["body", "aircraft", "Cn_r"], "finite")


def test_tail_arm_not_beyond_the_wing_chord_is_rejected_saying_why(client):
    response = client.post(URL, json={"aircraft": {"lv": 5.7}})
    assert_rejected(response, ["body", "aircraft", "lv"], "wing_chord", "T0", "t = 0")


def test_omega_not_increasing_is_rejected(client):
    response = client.post(URL, json={"frequency": {"omega": [1.0, 3.0, 3.0]}})
    assert_rejected(response, ["body", "frequency", "omega", 2], "strictly increasing")


def test_negative_omega_is_rejected(client):
    response = client.post(URL, json={"frequency": {"omega": [-1.0, 3.0]}})
    assert_rejected(response, ["body", "frequency", "omega", 0], "positive")


def test_more_than_20000_points_is_rejected_naming_the_limit(client):
    frequency = {"start": 0.1, "stop": 10.0, "points": 20001}
    response = client.post(URL, json={"frequency": frequency})
    assert_rejected(response, ["body", "frequency", "points"], "20000")


def test_range_too_narrow_for_its_points_is_rejected(client):
    frequency = {"start": 1.0, "stop": 1.0000000000000002, "points": 20, "spacing": "linear"}
    response = client.post(URL, json={"frequency": frequency})
    assert_rejected(response, ["body", "frequency", "points"], "not distinct")


def test_unknown_spacing_is_rejected(client):
    frequency = {"start": 0.1, "stop": 10.0, "points": 10, "spacing": "octave"}
    response = client.post(URL, json={"frequency": frequency})
    assert_rejected(response, ["body", "frequency", "spacing"], "log", "linear")


def test_more_than_16_models_is_rejected_naming_the_limit(client):
    models = {f"m{i}": {"effects": []} for i in range(17)}
    response = client.post(URL, json={"models": models})
    assert_rejected(response, ["body", "models"], "16")


def test_unknown_effect_is_rejected(client):
    models = {"m": {"effects": [{"name": "ground_effect"}]}}
    response = client.post(URL, json={"models": models})
    assert_rejected(response, ["body", "models", "m", "effects", 0, "name"], "ground_effect")


def test_unknown_effect_parameter_is_rejected(client):
    models = {"m": {"effects": [{"name": "unsteady_sidewash", "params": {"K": 1.0}}]}}
    response = client.post(URL, json={"models": models})
    assert_rejected(response, ["body", "models", "m", "effects", 0, "params", "K"], "'K'")


def test_effect_parameter_out_of_bounds_is_rejected(client):
    models = {"m": {"effects": [{"name": "unsteady_tail_sideforce", "params": {"y": 1.5}}]}}
    response = client.post(URL, json={"models": models})
    loc = ["body", "models", "m", "effects", 0, "params", "y"]
    assert_rejected(response, loc, "unsteady_tail_sideforce.y", "bounds")


def test_duplicated_effect_is_rejected(client):
    effect = {"name": "unsteady_sidewash"}
    response = client.post(URL, json={"models": {"m": {"effects": [effect, effect]}}})
    assert_rejected(response, ["body", "models", "m", "effects", 1, "name"], "twice")


def test_unknown_preset_is_rejected(client):
    response = client.post(URL, json={"aircraft": {"preset": "cessna"}})
    assert_rejected(response, ["body", "aircraft", "preset"], "cessna")


def test_missing_fields_without_preset_are_each_rejected(client):
    navion = client.get("/v1/presets/navion").json()["aircraft"]
    aircraft = {k: v for k, v in navion.items() if k not in ("Iz", "V") and v is not None}
    response = client.post(URL, json={"aircraft": {**aircraft, "preset": None}})
    assert response.status_code == 422
    detail = response.json()["detail"]
    assert sorted(e["loc"][-1] for e in detail) == ["Iz", "V"]
    assert all("preset is null" in e["msg"] for e in detail)


@pytest.mark.parametrize(
    ("body", "loc"),
    [
        ({"frequency": {"omega": [1.0], "unit": "deg/s"}}, ["body", "frequency", "unit"]),
        ({"aircraft": {"units": "metric"}}, ["body", "aircraft", "units"]),
    ],
)
def test_wrong_unit_is_rejected(client, body, loc):
    assert_rejected(client.post(URL, json=body), loc, "Input should be")


def test_body_above_max_body_bytes_is_refused_unread(monkeypatch, client_of):
    monkeypatch.setenv("MAX_BODY_BYTES", "100")
    get_settings.cache_clear()
    try:
        small = client_of(create_app())
    finally:
        get_settings.cache_clear()
    response = small.post(URL, json={"frequency": {"omega": list(range(1, 40))}})
    assert response.status_code == 413
    assert "MAX_BODY_BYTES=100" in response.json()["detail"]


def test_custom_transfer_on_an_unknown_channel_is_rejected_at_its_target(client):
    effect = {
        "name": "custom_transfer",
        "settings": {"target": "output:q", "numerator": [1.0], "denominator": [0.03, 1.0]},
    }
    response = client.post(URL, json={"models": {"m": {"effects": [effect]}}})
    loc = ["body", "models", "m", "effects", 0, "settings", "target"]
    assert_rejected(response, loc, "output:p", "input:delta_a")


def test_custom_transfer_on_a_sensor_lags_that_output_only(client):
    """At 20 rad/s a 0.05 s lag is 1 / (1 + j): -3.01 dB and -45 deg on p; no mode moves."""
    effect = {
        "name": "custom_transfer",
        "settings": {"target": "output:p", "numerator": [1.0], "denominator": [0.05, 1.0]},
    }
    models = {"steady": {"effects": []}, "lagged": {"effects": [effect]}}
    response = client.post(URL, json={"models": models, "frequency": {"omega": [20.0]}})
    assert response.status_code == 200, response.text
    body = response.json()
    steady, lagged = body["responses"]["steady"], body["responses"]["lagged"]
    gain_db = lagged["p"]["magnitude_db"][0] - steady["p"]["magnitude_db"][0]
    assert gain_db == pytest.approx(-10 * math.log10(2.0), abs=1e-9)
    assert lagged["p"]["phase_deg"][0] - steady["p"]["phase_deg"][0] == pytest.approx(-45.0)
    assert all(lagged[o] == steady[o] for o in ("beta", "r", "phi", "ay"))
    assert body["modes"]["lagged"] == body["modes"]["steady"]


def test_only_the_pairs_asked_for_are_answered_and_equal_to_the_whole_answer(client):
    body = {"aircraft": {"preset": "t37"}, "frequency": {"start": 0.1, "stop": 20.0, "points": 200}}
    whole = client.post("/v1/frequency-response", json=body).json()
    some = client.post("/v1/frequency-response", json={**body, "pairs": ["r", "p/delta_r"]})
    assert some.status_code == 200, some.text
    for name, responses in some.json()["responses"].items():
        assert set(responses) == {"r", "p/delta_r"}
        assert responses == {k: whole["responses"][name][k] for k in responses}
    whole_bytes = len(client.post("/v1/frequency-response", json=body).content)
    assert len(some.content) < 0.3 * whole_bytes  # 2 of the 10 pairs: the answer shrinks


def test_an_unknown_pair_is_a_422_at_it(client):
    body = {"aircraft": {"preset": "t37"}, "pairs": ["r", "yaw/delta_r"]}
    response = client.post("/v1/frequency-response", json=body)
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "pairs", 1]

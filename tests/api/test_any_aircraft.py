"""Issue 9 over HTTP: a whole-airframe aircraft with both controls, the rules that keep the
two aircraft forms apart, rudder and lateral-acceleration channels in measurements."""

import control
import numpy as np
import pytest

from tests.reference import WHOLE_AIRFRAME, written_out_state_space

URL = "/v1/frequency-response"
OMEGA = [0.3, 1.0, 2.5, 6.0, 15.0]  # rad/s
WHOLE = {"preset": None, "tail": "none", **WHOLE_AIRFRAME}


def _rejected(response, *words: str) -> list:
    assert response.status_code == 422, response.text
    detail = response.json()["detail"]
    messages = " ".join(str(e["loc"]) + " " + e["msg"] for e in detail)
    for word in words:
        assert word in messages, messages
    return detail


def test_whole_airframe_aircraft_returns_every_pair_as_python_control(client):
    body = {"aircraft": WHOLE, "models": {"rigid": {"effects": []}}, "frequency": {"omega": OMEGA}}

    response = client.post(URL, json=body)

    assert response.status_code == 200, response.text
    answer = response.json()["responses"]["rigid"]
    expected = control.frequency_response(
        control.ss(*written_out_state_space(WHOLE_AIRFRAME)), np.array(OMEGA)
    ).frdata
    for o, output in enumerate(("beta", "p", "r", "phi", "ay")):
        for i, key in enumerate((output, f"{output}/delta_r")):  # bare: the aileron response
            got = np.array(answer[key]["real"]) + 1j * np.array(answer[key]["imag"])
            np.testing.assert_allclose(got, expected[o, i], rtol=1e-10)


def test_whole_airframe_aircraft_refuses_the_seed_tail_effects(client):
    body = {
        "aircraft": WHOLE,
        "models": {"unsteady": {"effects": [{"name": "unsteady_sidewash"}]}},
        "frequency": {"omega": OMEGA},
    }

    _rejected(client.post(URL, json=body), "unsteady_sidewash", "tail='seed'")


def test_whole_airframe_aircraft_refuses_a_duplicate_of_its_own_derivative(client):
    body = {
        "aircraft": WHOLE,
        "models": {"m": {"effects": [{"name": "aileron_sideforce"}]}},
        "frequency": {"omega": OMEGA},
    }

    _rejected(client.post(URL, json=body), "aileron_sideforce", "Cy_da", "free it")


@pytest.mark.parametrize(
    ("aircraft", "words"),
    [
        ({"preset": "navion", "Cl_beta": -0.1}, ("Cl_beta", "not a field")),
        ({"preset": None, "tail": "none", **WHOLE_AIRFRAME, "lv": 15.0}, ("lv", "not a field")),
        ({"preset": "navion", "tail": "none"}, ("tail", "seed")),
        ({"preset": "navion", "Ixz": 2100.0}, ("Ixz", "sqrt(Ix Iz)")),
        ({"preset": "navion", "alpha0": 1.2}, ("alpha0",)),
        ({"preset": None, "tail": "none", "mass": 80.0}, ("Cn_beta", "required")),
    ],
)
def test_aircraft_form_rules_are_422_naming_the_field(client, aircraft, words):
    _rejected(client.post(URL, json={"aircraft": aircraft, "frequency": {"omega": OMEGA}}), *words)


def test_navion_has_no_rudder_data_and_says_so(client):
    preset = client.get("/v1/presets/navion").json()
    answer = client.post(URL, json={"frequency": {"omega": OMEGA}}).json()

    assert preset["inputs"] == ["delta_a"]
    assert "rudder" in preset["description"]
    assert set(answer["responses"]["steady"]) == {"beta", "p", "r", "phi", "ay"}


def test_navion_trim_angles_change_the_answer_and_zero_keeps_the_seed(client):
    seed = client.post(URL, json={"frequency": {"omega": OMEGA}}).json()
    zero = client.post(
        URL, json={"aircraft": {"preset": "navion", "alpha0": 0.0}, "frequency": {"omega": OMEGA}}
    ).json()
    climbing = client.post(
        URL,
        json={"aircraft": {"preset": "navion", "alpha0": 0.08, "theta0": 0.12},
              "frequency": {"omega": OMEGA}},
    ).json()  # fmt: skip

    beta = [a["responses"]["steady"]["beta"]["magnitude_db"] for a in (seed, zero, climbing)]
    assert beta[0] == beta[1]
    assert np.max(np.abs(np.subtract(beta[0], beta[2]))) > 0.05


def test_default_models_of_a_whole_airframe_aircraft_are_the_steady_one(client):
    response = client.post(URL, json={"aircraft": WHOLE, "frequency": {"omega": OMEGA}})

    assert response.status_code == 200, response.text
    assert list(response.json()["responses"]) == ["steady"]


def test_t37_preset_has_both_controls(client):
    answer = client.post(URL, json={"aircraft": {"preset": "t37"}, "frequency": {"omega": OMEGA}})

    assert answer.status_code == 200, answer.text
    assert {"ay", "ay/delta_r", "r/delta_r"} <= set(answer.json()["responses"]["steady"])


def test_a_huge_product_of_inertia_is_a_422_not_an_overflow(client):
    aircraft = {"preset": "navion", "Ixz": 1e300, "Ix": 1e-300}
    _rejected(client.post(URL, json={"aircraft": aircraft}), "Ixz", "sqrt(Ix Iz)")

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


def test_whole_airframe_aircraft_without_a_fin_refuses_the_seed_tail_effects(client):
    body = {
        "aircraft": WHOLE,
        "models": {"unsteady": {"effects": [{"name": "unsteady_sidewash"}]}},
        "frequency": {"omega": OMEGA},
    }

    _rejected(client.post(URL, json=body), "unsteady_sidewash", "tail_area", "Cy_beta_v")


FIN = {"tail_area": 38.0, "tail_chord": 4.4, "lv": 19.5, "Zv": 3.1, "Cy_beta_v": -2.6}


def test_whole_airframe_with_a_fin_gets_the_unsteady_model_by_default_and_its_share(client):
    body = {"aircraft": {**WHOLE, **FIN}, "frequency": {"omega": OMEGA}}

    response = client.post(URL, json=body)

    assert response.status_code == 200, response.text
    answer = response.json()
    assert list(answer["responses"]) == ["steady", "unsteady"]
    assert [e["name"] for e in answer["resolved"]["models"]["unsteady"]["effects"]] == [
        "unsteady_tail_sideforce"
    ]
    fin = answer["fin"]
    assert fin["share"]["Cy_beta"] == pytest.approx(38.0 / 250.0 * -2.6, rel=1e-12)
    assert fin["share"]["Cn_beta"] > 0 and fin["share"]["Cl_beta"] < 0
    assert "dsigma_dbeta" in fin["assumed"] and answer["resolved"]["aircraft"]["dsigma_dbeta"] == 0
    assert fin["missing"] == ["wing_chord"]
    assert "unsteady_sidewash cannot" in fin["unsteady"] and "wing_chord" in fin["unsteady"]
    steady = answer["responses"]["steady"]["r"]["magnitude_db"]
    unsteady = answer["responses"]["unsteady"]["r"]["magnitude_db"]
    assert steady != unsteady


def test_a_fin_estimated_from_its_geometry_says_so(client):
    fin = {k: v for k, v in FIN.items() if k != "Cy_beta_v"}
    body = {"aircraft": {**WHOLE, **fin, "tail_span": 6.5}, "frequency": {"omega": OMEGA}}

    answer = client.post(URL, json=body).json()

    slope = answer["resolved"]["aircraft"]["Cy_beta_v"]
    aspect = 1.55 * 6.5**2 / 38.0
    assert slope == pytest.approx(-2 * np.pi * aspect / (2 + np.sqrt(aspect**2 + 4)), rel=1e-12)
    assert "Helmbold" in answer["fin"]["assumed"]["Cy_beta_v"]


@pytest.mark.parametrize(
    ("fin", "words"),
    [
        ({**FIN, "Cy_beta_v": 2.6}, ("Cy_beta_v", "must be negative")),
        ({**FIN, "tail_area": 90.0}, ("Cy_beta", "tail_area", "larger in magnitude")),
    ],
)
def test_a_fin_whose_share_cannot_be_is_a_422_naming_the_fields(client, fin, words):
    body = {"aircraft": {**WHOLE, **fin}, "frequency": {"omega": OMEGA}}

    _rejected(client.post(URL, json=body), *words)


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
        (
            {"preset": None, "tail": "none", **WHOLE_AIRFRAME, "Cn_beta_wf": -0.1},
            ("Cn_beta_wf", "not a field"),
        ),
        ({"preset": "navion", "tail_span": 5.0}, ("tail_span", "not a field")),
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


def test_default_models_of_a_whole_airframe_aircraft_without_a_fin_are_the_steady_one(client):
    response = client.post(URL, json={"aircraft": WHOLE, "frequency": {"omega": OMEGA}})

    assert response.status_code == 200, response.text
    assert list(response.json()["responses"]) == ["steady"]
    fin = response.json()["fin"]
    assert fin["share"] is None and "tail_area" in fin["missing"]
    assert "unsteady_tail_sideforce cannot" in fin["unsteady"]


def test_t37_preset_has_both_controls(client):
    answer = client.post(URL, json={"aircraft": {"preset": "t37"}, "frequency": {"omega": OMEGA}})

    assert answer.status_code == 200, answer.text
    assert {"ay", "ay/delta_r", "r/delta_r"} <= set(answer.json()["responses"]["steady"])


def test_a_huge_product_of_inertia_is_a_422_not_an_overflow(client):
    aircraft = {"preset": "navion", "Ixz": 1e300, "Ix": 1e-300}
    _rejected(client.post(URL, json={"aircraft": aircraft}), "Ixz", "sqrt(Ix Iz)")

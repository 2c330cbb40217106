"""POST /v1/aircraft/jsbsim: a JSBSim aircraft imported in the whole-airframe form, ready to
POST again; 501 without the optional extra, 422s naming the field."""

import sys
from pathlib import Path

import pytest

URL = "/v1/aircraft/jsbsim"
T6 = {"aircraft": "t6texan2", "airspeed_fps": 300.0, "altitude_ft": 5000.0}


def test_an_imported_aircraft_is_whole_airframe_and_computes(client):
    pytest.importorskip("jsbsim")

    response = client.post(URL, json=T6)

    assert response.status_code == 200, response.text
    body = response.json()
    aircraft = body["aircraft"]
    assert aircraft["tail"] == "none" and aircraft["preset"] is None
    assert aircraft["Ixz"] == pytest.approx(997.41, abs=0.01)  # -JSBSim's inertia/ixz
    assert aircraft["Cn_dr"] < 0 < aircraft["Cl_da"]
    assert "t6texan2.xml" in body["description"]
    body = {"aircraft": aircraft, "frequency": {"omega": [1.0, 5.0]}}
    bode = client.post("/v1/frequency-response", json=body)
    assert bode.status_code == 200, bode.text
    assert "r/delta_r" in bode.json()["responses"]["steady"]


def test_a_single_propeller_aircraft_is_imported_through_the_full_trim(client):
    """The pa28's propeller torque leaves a level trim rolling (0.46 rad/s^2): JSBSim's full
    trim balances it with aileron, and the import says so (it was a 422)."""
    pytest.importorskip("jsbsim")

    response = client.post(URL, json={"aircraft": "pa28", "airspeed_fps": 140.0,
                                      "altitude_ft": 3000.0})  # fmt: skip

    assert response.status_code == 200, response.text
    assert "full trim" in response.json()["description"]
    assert "deg of aileron" in response.json()["description"]


def test_an_unknown_aircraft_is_a_422_at_aircraft(client):
    pytest.importorskip("jsbsim")

    response = client.post(URL, json={**T6, "aircraft": "no_such_aircraft"})

    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"] == ["body", "aircraft"]


@pytest.mark.parametrize("name", ["app", "tests", "docs"])
def test_a_folder_of_the_working_directory_is_not_an_aircraft(client, name, monkeypatch):
    """Names are looked up in the jsbsim package only: the server's own folders (it runs from
    the checkout) never reach JSBSim's loader, which is not even started."""
    pytest.importorskip("jsbsim")
    monkeypatch.chdir(Path(__file__).resolve().parents[2])
    started = []
    monkeypatch.setattr("subprocess.run", lambda *a, **k: started.append(a))

    response = client.post(URL, json={**T6, "aircraft": name})

    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "aircraft"] and "is not one of the" in error["msg"]
    assert started == []


@pytest.mark.parametrize("name", ["../t6texan2", "aircraft/T37", "", "a" * 65])
def test_a_name_that_is_not_a_folder_name_is_refused_before_jsbsim(client, name):
    response = client.post(URL, json={**T6, "aircraft": name})

    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"] == ["body", "aircraft"]


def test_without_the_extra_the_import_is_a_501_and_the_rest_works(client, monkeypatch):
    monkeypatch.setitem(sys.modules, "jsbsim", None)  # makes `import jsbsim` fail

    response = client.post(URL, json=T6)

    assert response.status_code == 501, response.text
    assert "jsbsim" in response.json()["detail"]
    assert client.post("/v1/frequency-response", json={}).status_code == 200


def test_the_answer_says_what_the_file_gives_of_the_fin(client):
    """The t6texan2's file gives its fin's area (50 ft^2) and an arm of 0: the answer's fin has
    the area and the wing chord, lists the rest as missing and says why."""
    pytest.importorskip("jsbsim")

    response = client.post(URL, json=T6)

    assert response.status_code == 200, response.text
    fin = response.json()["fin"]
    assert fin["found"] == pytest.approx({"tail_area": 50.0, "wing_chord": 5.27})
    assert fin["missing"] == ["lv", "Zv", "tail_chord", "Cy_beta_v", "dsigma_dbeta"]
    assert "<vtailarm> is 0" in fin["explanation"]


CUB = {"aircraft": "J3Cub", "airspeed_fps": 110.0, "altitude_ft": 2000.0}


def _pilot_location_in(jsbsim) -> tuple[float, float]:
    """The J3Cub's pilot (x, z), in, read from the aircraft file, independently of the import."""
    import xml.etree.ElementTree as ET
    from pathlib import Path

    xml = Path(jsbsim.get_default_root_dir()) / "aircraft" / "J3Cub" / "J3Cub.xml"
    pilot = ET.parse(xml).getroot().find("mass_balance/pointmass[@name='Pilot']/location")
    assert pilot is not None and pilot.get("unit") == "IN"
    return float(pilot.findtext("x")), float(pilot.findtext("z"))


def test_payload_and_fuel_move_the_weight_and_cg_as_their_moments_say(client):
    jsbsim = pytest.importorskip("jsbsim")
    as_loaded = client.post(URL, json=CUB)
    heavier = client.post(
        URL, json={**CUB, "payload_lbs": {"Pilot": 237.22}, "fuel_fraction": 0.25}
    )
    assert as_loaded.status_code == heavier.status_code == 200, heavier.text
    before, after = as_loaded.json()["loading"], heavier.json()["loading"]

    # The answer names the file's point mass and tanks, as loaded: 137.22 lbs, 65 of 75 lbs.
    assert before["payload_lbs"] == {"Pilot": pytest.approx(137.22)}
    [tank] = before["tanks"]
    assert after["payload_lbs"]["Pilot"] == pytest.approx(237.22)
    assert after["tanks"][0]["contents_lbs"] == pytest.approx(0.25 * tank["capacity_lbs"])
    fuel_change = after["tanks"][0]["contents_lbs"] - tank["contents_lbs"]
    assert after["weight_lbs"] - before["weight_lbs"] == pytest.approx(100.0 + fuel_change)
    # The CG moves by the 100 lbs at the pilot's station (the fuel's own moment left aside:
    # its tank's location is taken from the CG shift of the fuel alone).
    x_pilot, _ = _pilot_location_in(jsbsim)
    fuel_only = client.post(URL, json={**CUB, "fuel_fraction": 0.25}).json()["loading"]
    moment = fuel_only["cg_in"]["x"] * fuel_only["weight_lbs"] + 100.0 * x_pilot
    assert after["cg_in"]["x"] == pytest.approx(moment / after["weight_lbs"], abs=1e-6)
    # The model's mass is the gross weight in JSBSim's slugs (32.174049 lbs each); the loading
    # asked for is stated in the description.
    mass = heavier.json()["aircraft"]["mass"]
    assert mass * 32.174049 == pytest.approx(after["weight_lbs"], rel=1e-9)
    assert "payload Pilot 237.22 lbs" in heavier.json()["description"]
    assert "fuel 25% of capacity" in heavier.json()["description"]


@pytest.mark.parametrize(
    ("body", "loc", "match"),
    [
        ({**CUB, "payload_lbs": {"Copilot": 170.0}}, ["body", "payload_lbs", "Copilot"], "Pilot"),
        ({"aircraft": "SGS", "airspeed_fps": 80.0, "altitude_ft": 3000.0, "fuel_fraction": 0.5},
         ["body", "fuel_fraction"], "no fuel tank"),
        ({**CUB, "fuel_fraction": 1.5}, ["body", "fuel_fraction"], "less than or equal to 1"),
        ({**CUB, "payload_lbs": {"Pilot": -1.0}}, ["body", "payload_lbs", "Pilot"], "weight"),
    ],
)  # fmt: skip
def test_a_loading_that_does_not_fit_the_aircraft_is_a_422_at_its_field(client, body, loc, match):
    pytest.importorskip("jsbsim")
    response = client.post(URL, json=body)
    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == loc and match in error["msg"]

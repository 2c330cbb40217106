"""/v1/studies through the ASGI app, on a temporary SQLite store: a study's iterations and its
falling error, located 422s that store nothing, 404s, export and import, challenges."""

import json
import threading
from typing import Any

import numpy as np
import pytest

from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG
from app.physics.model import LateralModel
from app.schemas.measurement import measurement_data

OMEGA = np.logspace(-1, np.log10(20.0), 60)  # rad/s
TRUTH = LateralModel(NAVION, (CATALOG["unsteady_sidewash"](),))
MEASUREMENT = measurement_data(noisy_frequency_response(TRUTH, OMEGA, 0.9, 20, seed=3))
START = {"aircraft": {"preset": "navion", "Cn_r": -0.11, "Cl_p": -0.42}}
FREE = ["Cn_r", "Cl_p", "Cl_da", "Cn_da", "Cn_beta_wf"]
MISSING = "0" * 32


def create(client, **body: Any) -> dict[str, Any]:
    response = client.post("/v1/studies", json={"measurement": MEASUREMENT, "model": START, **body})
    assert response.status_code == 201, response.text
    return response.json()


def iterate(client, study_id: str, **change: Any) -> dict[str, Any]:
    response = client.post(f"/v1/studies/{study_id}/iterations", json=change)
    assert response.status_code == 201, response.text
    return response.json()


def test_a_new_study_holds_iteration_0_the_unchanged_model_compared(client, store):
    study = create(client, name="flight 12")
    assert (study["name"], study["challenge"], study["revealed"]) == ("flight 12", False, False)
    assert study["measurement"] == MEASUREMENT
    [first] = study["iterations"]
    assert (first["number"], first["parent"], first["fit"]) == (0, None, None)
    assert first["change"] == {
        "label": "baseline", "add_effects": [], "remove_effects": [], "free": [], "priors": {}
    }  # fmt: skip
    assert first["parameters"]["Cn_r"] == -0.11 and first["model"]["aircraft"]["Cn_r"] == -0.11
    compared = client.post("/v1/compare", json={"model": START, "measurement": MEASUREMENT})
    assert first["costs"]["J"] == pytest.approx(compared.json()["overall"]["J"], rel=1e-12)
    bands = compared.json()["failing_bands"]
    assert len(first["failing_bands"]) == len(bands) > 0
    for stored, direct in zip(first["failing_bands"], bands, strict=True):
        numbers = {k for k, v in direct.items() if isinstance(v, float)}
        assert {k: stored[k] for k in numbers} == pytest.approx(
            {k: direct[k] for k in numbers}, rel=1e-9
        )  # the stored frequency response went through dB and deg
        assert {k: v for k, v in stored.items() if k not in numbers} == {
            k: v for k, v in direct.items() if k not in numbers
        }
    residuals = 2 * 4 * OMEGA.size
    chi_square = first["costs"]["chi_square"]
    assert first["costs"]["reduced_chi_square"] == pytest.approx(chi_square / residuals)
    assert client.get(f"/v1/studies/{study['id']}").json() == study


def test_the_error_falls_as_the_model_is_refitted_and_the_missing_effect_added(client, store):
    study_id = create(client)["id"]
    refit = iterate(client, study_id, free=FREE)
    added = iterate(client, study_id, add_effects=["unsteady_sidewash"])
    assert (refit["number"], refit["parent"], added["number"], added["parent"]) == (1, 0, 2, 1)
    assert refit["fit"]["status"] == added["fit"]["status"] == "converged"
    assert added["change"]["free"] == [*FREE, "unsteady_sidewash.F", "unsteady_sidewash.G",
                                       "unsteady_sidewash.H"]  # fmt: skip
    assert added["change"]["label"] == "+unsteady_sidewash"
    sidewash = added["model"]["effects"][0]
    for name, value in added["parameters"].items():
        effect, _, param = name.rpartition(".")
        assert value == (sidewash["params"][param] if effect else added["model"]["aircraft"][name])
    for name, estimate in added["fit"]["estimates"].items():
        assert added["parameters"][name] == estimate["value"]
    dutch_roll = next(m for m in added["fit"]["modes"] if m["name"] == "dutch_roll")
    assert (dutch_roll["natural_frequency_std_rad_s"] or 0) > 0 or dutch_roll["std_note"]
    points = client.get(f"/v1/studies/{study_id}/history").json()["points"]
    assert [p["label"] for p in points] == ["baseline", "refit", "+unsteady_sidewash"]
    J = [p["J"] for p in points]
    assert J[0] > J[1] > J[2]
    dof = added["fit"]["degrees_of_freedom"]
    assert abs(points[2]["reduced_chi_square"] - 1.0) < 4.0 * np.sqrt(2.0 / dof)  # the noise
    assert points[1]["reduced_chi_square"] > 1.0 + 4.0 * np.sqrt(2.0 / dof)
    assert points[2]["channels"] == {
        c: added["costs"]["channels"][c]["J"] for c in ["beta", "p", "r", "phi"]
    }


def test_omitting_the_free_set_keeps_the_previous_one_without_a_removed_effect(client, store):
    study_id = create(client)["id"]
    iterate(client, study_id, free=FREE, add_effects=["unsteady_sidewash"],
            priors={"Cn_r": {"mean": -0.09, "std": 0.02}})  # fmt: skip
    removed = iterate(client, study_id, remove_effects=["unsteady_sidewash"])
    assert removed["change"]["free"] == FREE
    assert removed["change"]["priors"] == {"Cn_r": {"mean": -0.09, "std": 0.02}}
    assert removed["model"]["effects"] == []


@pytest.mark.parametrize(
    ("change", "loc", "match"),
    [
        ({"add_effects": ["unsteady_sidewash", "unsteady_sidewash"]},
         ["body", "add_effects", 1, "name"], "listed twice"),
        ({"add_effects": ["no_such_effect"]}, ["body", "add_effects", 0, "name"], "unknown effect"),
        ({"add_effects": [{"name": "time_delay", "params": {"tau": -1.0}}]},
         ["body", "add_effects", 0, "params", "tau"], "outside its physical bounds"),
        ({"remove_effects": ["time_delay"]}, ["body", "remove_effects", 0], "not in the model"),
        ({"free": ["Cn_r", "Cn_x"]}, ["body", "free", 1], "unknown parameter 'Cn_x'"),
        ({"free": ["time_delay.tau"]}, ["body", "free", 0], "add the effect"),
        ({"free": ["Cn_r"], "priors": {"Cl_q": {"mean": 0.1, "std": 0.1}}},
         ["body", "priors", "Cl_q"], "unknown parameter"),
    ],
)  # fmt: skip
def test_a_bad_change_is_a_422_naming_the_field_and_stores_nothing(
    client, store, change, loc, match
):
    study_id = create(client)["id"]
    response = client.post(f"/v1/studies/{study_id}/iterations", json=change)
    assert response.status_code == 422
    errors = response.json()["detail"]
    assert any(e["loc"] == loc and match in e["msg"] for e in errors), errors
    assert len(client.get(f"/v1/studies/{study_id}/history").json()["points"]) == 1


def test_adding_an_effect_already_present_is_a_422_and_stores_nothing(client, store):
    study_id = create(client, model={**START, "effects": [{"name": "unsteady_sidewash"}]})["id"]
    response = client.post(
        f"/v1/studies/{study_id}/iterations", json={"add_effects": ["unsteady_sidewash"]}
    )
    assert response.status_code == 422
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "add_effects", 0, "name"] and "already" in error["msg"]
    assert len(client.get(f"/v1/studies/{study_id}").json()["iterations"]) == 1


def test_the_diagnosis_is_stored_on_the_latest_iteration_and_its_effect_lowers_J(client, store):
    study_id = create(client)["id"]
    iterate(client, study_id, free=FREE)
    response = client.post(f"/v1/studies/{study_id}/diagnose", json={"time_limit_s": 60})
    assert response.status_code == 200, response.text
    diagnosed = response.json()
    assert diagnosed["number"] == 1
    missing = diagnosed["diagnosis"]["verdict"]["missing_effect"]
    assert missing in ("unsteady_sidewash", "unsteady_tail_sideforce")
    assert diagnosed["diagnosis"]["ranking"][0]["effect"] == missing
    # START gives no Ixz, nor does the navion preset: its correction was a candidate.
    assert diagnosed["diagnosis"]["unknown"] == ["Ixz"]
    assert "inertia_coupling" in {c["effect"] for c in diagnosed["diagnosis"]["ranking"]}
    stored = client.get(f"/v1/studies/{study_id}").json()["iterations"]
    assert stored[1]["diagnosis"] == diagnosed["diagnosis"] and stored[0]["diagnosis"] is None
    added = iterate(client, study_id, add_effects=[missing])
    assert added["costs"]["J"] < stored[1]["costs"]["J"]


def test_a_diagnosis_of_an_unknown_candidate_is_a_422_and_stores_nothing(client, store):
    study_id = create(client)["id"]
    response = client.post(f"/v1/studies/{study_id}/diagnose", json={"effects": ["warp_drive"]})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "effects", 0]
    assert client.get(f"/v1/studies/{study_id}").json()["iterations"][0]["diagnosis"] is None


def test_an_unknown_study_is_404_everywhere(client, store):
    for method, path in [
        ("GET", ""), ("DELETE", ""), ("POST", "/iterations"), ("GET", "/history"),
        ("GET", "/export"), ("POST", "/reveal"), ("POST", "/diagnose"),
    ]:  # fmt: skip
        response = client.request(method, f"/v1/studies/{MISSING}{path}", json={})
        assert response.status_code == 404, (method, path)
        assert MISSING in response.json()["detail"]


def test_delete_removes_the_study(client, store):
    kept, deleted = create(client)["id"], create(client)["id"]
    assert client.request("DELETE", f"/v1/studies/{deleted}").status_code == 204
    assert client.get(f"/v1/studies/{deleted}").status_code == 404
    assert [s["id"] for s in client.get("/v1/studies").json()["studies"]] == [kept]


def test_the_list_is_newest_first_with_the_latest_error(client, store):
    older, newer = create(client, name="older")["id"], create(client, name="newer")["id"]
    refit = iterate(client, older, free=FREE)
    body = client.get("/v1/studies").json()["studies"]
    assert [(s["id"], s["iterations"]) for s in body] == [(newer, 1), (older, 2)]
    assert body[1]["latest"]["J"] == refit["costs"]["J"]
    page = client.get("/v1/studies", params={"limit": 1, "offset": 1}).json()["studies"]
    assert [s["id"] for s in page] == [older]
    assert client.get("/v1/studies", params={"limit": 0}).status_code == 422


def test_two_concurrent_iterations_are_both_stored_with_consecutive_numbers(client, store):
    study_id = create(client)["id"]
    start = threading.Barrier(2)
    numbers: list[int] = []

    def post(free: list[str]) -> None:
        start.wait()
        numbers.append(iterate(client, study_id, free=free)["number"])

    threads = [threading.Thread(target=post, args=(f,)) for f in (["Cn_r"], ["Cl_p"])]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert sorted(numbers) == [1, 2]
    stored = client.get(f"/v1/studies/{study_id}").json()["iterations"]
    assert [(i["number"], i["parent"]) for i in stored][0] == (0, None)
    assert sorted(i["change"]["free"][0] for i in stored[1:]) == ["Cl_p", "Cn_r"]


def test_export_then_import_gives_the_same_study(client, store):
    original = create(client, name="to export")
    iterate(client, original["id"], free=FREE, add_effects=["unsteady_sidewash"])
    document = client.get(f"/v1/studies/{original['id']}/export").json()
    assert document["schema_version"] == 1 and document["truth"] is None
    imported = client.post("/v1/studies/import", json=document)
    assert imported.status_code == 201, imported.text
    copy = imported.json()
    again = client.get(f"/v1/studies/{original['id']}").json()
    assert copy["id"] != again["id"]
    for key in ("name", "measurement", "frequency_response", "starting_model"):
        assert copy[key] == again[key], key
    strip = ("created_at",)
    assert [{k: v for k, v in i.items() if k not in strip} for i in copy["iterations"]] == [
        {k: v for k, v in i.items() if k not in strip} for i in again["iterations"]
    ]


def test_a_starting_model_with_default_effect_values_exports_and_imports(client, store):
    model = {**START, "effects": [{"name": "unsteady_tail_sideforce"}]}
    study_id = create(client, model=model)["id"]
    document = client.get(f"/v1/studies/{study_id}/export").json()
    assert document["starting_model"]["effects"] == [
        {"name": "unsteady_tail_sideforce", "params": {}, "settings": {}}
    ]
    imported = client.post("/v1/studies/import", json=document)
    assert imported.status_code == 201, imported.text
    assert imported.json()["iterations"][0]["parameters"]["unsteady_tail_sideforce.y"] == 0.151


def _document(client) -> dict[str, Any]:
    study_id = create(client)["id"]
    iterate(client, study_id, free=["Cn_r"])
    return client.get(f"/v1/studies/{study_id}/export").json()


def _swap_numbers(d: dict[str, Any]) -> None:
    d["iterations"][1]["number"] = 2


@pytest.mark.parametrize(
    ("spoil", "loc", "match"),
    [
        (lambda d: d.update(schema_version=2), ["body", "schema_version"], "1"),
        (_swap_numbers, ["body", "iterations", 1, "number"], "numbered 0..n-1"),
        (lambda d: d["iterations"][1]["model"]["effects"].append({"name": "warp_drive"}),
         ["body", "iterations", 1, "model", "effects", 0, "name"], "unknown effect"),
        (lambda d: d["iterations"][1]["parameters"].update(Cn_r=1.0),
         ["body", "iterations", 1, "parameters"], "values of the model"),
        (lambda d: d["iterations"][0]["model"]["aircraft"].update(Cn_r=-0.2),
         ["body", "iterations", 0, "model"], "starting model"),
        (lambda d: d["iterations"][1].update(fit=None), ["body", "iterations", 1, "fit"], "null"),
        (lambda d: d["iterations"][1].update(parent=1),
         ["body", "iterations", 1, "parent"], "0..0"),
        (lambda d: d.update(iterations=[]), ["body", "iterations"], "at least 1"),
        (lambda d: d["iterations"][0]["costs"].update(J=0.5),
         ["body", "iterations", 0, "costs", "J"], "gives"),
        (lambda d: d["iterations"][0]["costs"].update(J=10**400),  # beyond double precision
         ["body", "iterations", 0, "costs", "J"], "valid number"),
        (lambda d: d["measurement"]["channels"].pop("beta"),
         ["body", "iterations", 0, "costs", "channels"], "measured channels"),
        (lambda d: d["iterations"][1]["failing_bands"].append(
            d["iterations"][0]["failing_bands"][0]),
         ["body", "iterations", 1, "failing_bands"], "bands"),
        (lambda d: d["iterations"][1]["fit"]["estimates"]["Cn_r"].update(value=-0.5),
         ["body", "iterations", 1, "fit", "estimates", "Cn_r"], "model's value"),
    ],
)  # fmt: skip
def test_an_inconsistent_import_is_a_422_and_stores_nothing(client, store, spoil, loc, match):
    document = _document(client)
    spoil(document)
    response = client.post("/v1/studies/import", json=document)
    assert response.status_code == 422
    errors = response.json()["detail"]
    assert any(e["loc"] == loc and match in e["msg"] for e in errors), errors
    assert len(client.get("/v1/studies").json()["studies"]) == 1


DELAY = {"name": "time_delay", "params": {"tau": 0.08}}
CHALLENGE = {
    "truth": {"aircraft": {"preset": "navion"}, "effects": [DELAY]},
    "frequency_response": {"frequency": {"start": 0.3, "stop": 20.0, "points": 60},
                           "coherence": 0.9, "averages": 20, "seed": 5},
    "model": {"aircraft": {"preset": "navion"}},
    "name": "find the delay",
}  # fmt: skip


def test_a_challenge_hides_its_truth_until_revealed(client, store):
    response = client.post("/v1/studies/synthetic", json=CHALLENGE)
    assert response.status_code == 201, response.text
    study = response.json()
    assert (study["challenge"], study["revealed"]) == (True, False)
    assert "time_delay" not in response.text and "truth" not in study
    assert client.get(f"/v1/studies/{study['id']}/export").json()["truth"] is None
    assert study["iterations"][0]["failing_bands"], "a missing delay shows in the phase"
    added = iterate(client, study["id"], add_effects=["time_delay"], free=["time_delay.tau"])
    revealed = client.post(f"/v1/studies/{study['id']}/reveal")
    assert revealed.status_code == 200
    body = revealed.json()
    assert body["truth"]["model"]["effects"] == [
        {"name": "time_delay", "params": {"tau": 0.08}, "settings": {}}
    ]
    assert body["truth"]["recipe"]["frequency_response"]["seed"] == 5
    assert (body["latest_iteration"], body["missing_effects"], body["extra_effects"]) == (1, [], [])
    tau = added["fit"]["estimates"]["time_delay.tau"]
    assert body["parameters"]["time_delay.tau"] == {"truth": 0.08, "model": tau["value"]}
    assert abs(tau["value"] - 0.08) < 4 * tau["std"]
    document = client.get(f"/v1/studies/{study['id']}/export").json()
    assert document["truth"] == body["truth"]
    copy = client.post("/v1/studies/import", json=document).json()
    assert (copy["challenge"], copy["revealed"]) == (True, True)


def test_reveal_of_a_study_that_is_not_a_challenge_is_409(client, store):
    study_id = create(client)["id"]
    response = client.post(f"/v1/studies/{study_id}/reveal")
    assert response.status_code == 409 and "not a challenge" in response.json()["detail"]


def test_a_challenge_with_a_bad_recipe_is_a_422_and_stores_nothing(client, store):
    body = {**CHALLENGE, "frequency_response": {**CHALLENGE["frequency_response"], "averages": 0}}
    response = client.post("/v1/studies/synthetic", json=body)
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "frequency_response", "averages"]
    assert client.get("/v1/studies").json()["studies"] == []


def test_a_csv_upload_of_time_histories_is_stored_as_ingested(client, store):
    t = np.arange(0.0, 40.0, 0.02).tolist()
    rng = np.random.default_rng(9)
    delta_a = (0.02 * rng.standard_normal(len(t))).tolist()
    rows = ["t,delta_a,p"] + [f"{a!r},{b!r},{0.5 * b!r}" for a, b in zip(t, delta_a, strict=True)]
    files = [("measurement", ("run1.csv", "\n".join(rows), "text/csv"))]
    form = {"model": json.dumps(START), "name": "flight 7", "band_low_rad_s": "1",
            "band_high_rad_s": "10"}  # fmt: skip
    response = client.post("/v1/studies/upload", data=form, files=files)
    assert response.status_code == 201, response.text
    study = client.get(f"/v1/studies/{response.json()['id']}").json()
    assert study["name"] == "flight 7"
    stored = study["measurement"]
    assert stored["kind"] == "time_history"
    assert stored["records"][0]["delta_a"] == pytest.approx(delta_a)


def test_a_csv_upload_with_a_ragged_row_stores_nothing(client, store):
    files = [
        ("measurement", ("fr.csv", "omega_rad_s,channel,mag_db,phase_deg\n1,r,2\n", "text/csv"))
    ]
    response = client.post("/v1/studies/upload", data={"model": "{}"}, files=files)
    assert response.status_code == 422
    assert "line 2" in response.text
    assert client.get("/v1/studies").json()["studies"] == []


def test_a_name_with_a_nul_byte_is_a_422(client, store):
    response = client.post(
        "/v1/studies", json={"measurement": MEASUREMENT, "model": START, "name": "a\u0000b"}
    )
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "name"]


def test_an_id_with_a_nul_byte_is_404(client, store):
    assert client.get("/v1/studies/%00").status_code == 404


def test_a_fit_stored_before_residual_correlation_was_reported_still_reads(client, database):
    """Studies outlive versions: an iteration whose stored fit lacks a field added since (here
    ``residual_correlation``) is answered with it null, not a 500."""
    import sqlalchemy

    study = create(client)
    iterate(client, study["id"], free=FREE)
    engine = sqlalchemy.create_engine(database)
    with engine.begin() as connection:
        rows = connection.execute(sqlalchemy.text("SELECT id, fit FROM iterations")).all()
        for row_id, fit in rows:
            if fit is not None:
                old = {k: v for k, v in json.loads(fit).items() if k != "residual_correlation"}
                connection.execute(sqlalchemy.text("UPDATE iterations SET fit = :f WHERE id = :i"),
                                   {"f": json.dumps(old), "i": row_id})  # fmt: skip
    engine.dispose()

    response = client.get(f"/v1/studies/{study['id']}")
    assert response.status_code == 200, response.text
    fitted = response.json()["iterations"][1]["fit"]
    assert fitted["residual_correlation"] is None and fitted["estimates"]["Cn_r"]["std"] > 0


def test_a_404_quotes_a_long_id_cut_not_whole(client, store):
    long_id = "a" * 20_000
    for path in (f"/v1/studies/{long_id}", f"/v1/studies/{long_id}/history"):
        response = client.get(path)
        assert response.status_code == 404
        assert len(response.content) < 300 and "(20000 characters)" in response.json()["detail"]
    assert repr(MISSING) in client.get(f"/v1/studies/{MISSING}").json()["detail"]  # short: whole

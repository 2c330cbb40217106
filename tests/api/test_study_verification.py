"""A study's verification records through the ASGI app: every iteration's Jrms and worst
Theil coefficient on time histories the fits never see, beside its frequency-domain error."""

import json

import numpy as np
import pytest

from app.identification.verification import verify
from app.schemas.measurement import MeasuredRecord
from app.schemas.model import ModelSpec
from tests.api.test_studies import FREE, MEASUREMENT, START, create, iterate

DT = 0.02
T = np.arange(0.0, 12.0, DT)
AILERON = np.where((T >= 1) & (T < 2), 0.03, np.where((T >= 2) & (T < 3), -0.03, 0.0))
RUDDER = np.where((T >= 6) & (T < 7), 0.03, np.where((T >= 7) & (T < 8), -0.03, 0.0))
TRUTH = {"aircraft": {"preset": "navion"}, "effects": [{"name": "unsteady_sidewash"}]}


@pytest.fixture
def record(client) -> dict:
    """A doublet on each control, simulated from the study's truth by POST /v1/simulate."""
    body = {"model": TRUTH, "t": T.tolist(), "delta_a": AILERON.tolist(),
            "delta_r": RUDDER.tolist()}  # fmt: skip
    response = client.post("/v1/simulate", json=body)
    assert response.status_code == 200, response.text
    simulated = response.json()["record"]
    return {name: simulated[name] for name in ("t", "delta_a", "delta_r", "beta", "p", "r", "phi")}


def test_each_iteration_reports_its_jrms_on_the_records_and_the_fitted_truth_has_the_least(
    client, store, record
):
    study = create(client, verification=[record])
    assert study["verification"] == [record]
    [first] = study["iterations"]
    [match] = first["verification"]
    direct = client.post("/v1/verify", json={"model": START, "record": record}).json()
    assert match["record"] == 0
    assert match["jrms"] == pytest.approx(direct["jrms"], rel=1e-9)
    assert match["tic"] == pytest.approx({k: v["tic"] for k, v in direct["outputs"].items()})
    assert match["worst_tic"] == max(match["tic"].values())
    assert match["tic"][match["worst_output"]] == match["worst_tic"]
    refit = iterate(client, study["id"], free=FREE)
    added = iterate(client, study["id"], add_effects=["unsteady_sidewash"])
    jrms = [i["verification"][0]["jrms"] for i in (first, refit, added)]
    assert jrms[0] > jrms[1] > jrms[2] and jrms[0] > 3 * jrms[2]  # wrong Cn_r, Cl_p vs truth
    assert jrms[2] < 1.0  # CIFER's "good"
    points = client.get(f"/v1/studies/{study['id']}/history").json()["points"]
    assert [p["verification"][0]["jrms"] for p in points] == pytest.approx(jrms)
    assert [p["J"] for p in points][0] > points[2]["J"]  # beside the frequency-domain error
    latest = client.get("/v1/studies").json()["studies"][0]["latest"]
    assert latest["verification"][0]["jrms"] == pytest.approx(jrms[2])
    stored = ModelSpec.model_validate(added["model"]).to_model()
    same = verify(stored, MeasuredRecord.model_validate(record).to_record())
    assert same.jrms == pytest.approx(jrms[2], rel=1e-12)


def test_a_study_without_records_reports_no_verification(client, store):
    study = create(client)
    assert study["verification"] == [] and study["iterations"][0]["verification"] == []
    points = client.get(f"/v1/studies/{study['id']}/history").json()["points"]
    assert points[0]["verification"] == []


def test_export_then_import_keeps_the_records_and_recomputes_the_matches(client, store, record):
    study = create(client, verification=[record])
    document = client.get(f"/v1/studies/{study['id']}/export").json()
    assert document["verification"] == [record]
    document["iterations"][0]["verification"][0]["jrms"] = 0.0  # an import recomputes it
    response = client.post("/v1/studies/import", json=document)
    assert response.status_code == 201, response.text
    imported = response.json()
    assert imported["verification"] == [record]
    assert imported["iterations"][0]["verification"][0]["jrms"] == pytest.approx(
        study["iterations"][0]["verification"][0]["jrms"], rel=1e-12
    )


def _spoiled(record: dict, how: str) -> tuple[list, list]:
    if how == "no output":
        return [{"t": record["t"], "delta_a": record["delta_a"]}], ["body", "verification", 0]
    if how == "short signal":
        return [record, {**record, "p": record["p"][:-1]}], ["body", "verification", 1, "p"]
    if how == "not a number":
        return [{**record, "r": ["x"] * len(record["r"])}], ["body", "verification", 0, "r"]
    if how == "no input":
        bare = {k: v for k, v in record.items() if not k.startswith("delta")}
        return [bare], ["body", "verification", 0, "delta_a"]
    return [record] * 5, ["body", "verification"]


@pytest.mark.parametrize(
    "how", ["no output", "short signal", "not a number", "no input", "too many"]
)
def test_a_bad_record_is_a_422_naming_the_field_and_stores_nothing(client, store, record, how):
    records, loc = _spoiled(record, how)
    body = {"measurement": MEASUREMENT, "model": START, "verification": records}
    response = client.post("/v1/studies", json=body)
    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"][: len(loc)] == loc
    assert client.get("/v1/studies").json()["studies"] == []


def test_a_record_over_the_sample_limit_is_a_422_at_its_time(client, store, record, monkeypatch):
    monkeypatch.setenv("MAX_SYNTHESIS_SAMPLES", "100")
    from app.config import get_settings

    get_settings.cache_clear()
    try:
        body = {"measurement": MEASUREMENT, "model": START, "verification": [record]}
        response = client.post("/v1/studies", json=body)
    finally:
        monkeypatch.delenv("MAX_SYNTHESIS_SAMPLES")
        get_settings.cache_clear()
    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"] == ["body", "verification", 0, "t"]


def test_a_verification_record_whose_match_overflows_is_a_422_at_that_record(client, store):
    """As ``POST /v1/verify``'s 422 at ``record.p`` (a measured roll rate of 9.5e307 rad/s, whose
    residuals' squares overflow), located in the study's request: ``verification.<i>.p``."""
    t = [0.05 * i for i in range(20)]
    record = {"t": t, "delta_a": [0.0] * 4 + [0.02] * 6 + [-0.02] * 6 + [0.0] * 4,
              "p": [0.0] * 5 + [0.01] * 5 + [9.5e307] + [0.01] * 9}  # fmt: skip
    fine = {**record, "p": [0.0] * 5 + [0.01] * 15}
    body = {"name": "overflow", "measurement": MEASUREMENT, "model": START,
            "verification": [fine, record]}  # fmt: skip
    response = client.post("/v1/studies", json=body)
    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"] == ["body", "verification", 1, "p"]
    assert "overflows" in response.json()["detail"][0]["msg"]
    assert client.get("/v1/studies").json()["studies"] == []  # nothing half-made is kept


def test_a_record_of_surface_positions_with_its_trim_stated_matches_as_deflections(
    client, store, record
):
    """The same manoeuvre recorded as surface positions (trims 0.0116 and -0.004 rad added):
    with the trims stated it matches exactly as the deflections do (the match says "stated");
    without them each trim is the quiet stretch's mean, here exact (noise-free record)."""
    trims = {"delta_a": 0.0116, "delta_r": -0.004}
    positions = {**record, **{k: (np.asarray(record[k]) + v).tolist() for k, v in trims.items()}}
    study = create(client, verification=[record, {**positions, "trim": trims}, positions])
    plain, stated, estimated = study["iterations"][0]["verification"]
    assert stated["jrms"] == pytest.approx(plain["jrms"], rel=1e-9)
    assert {k: t["source"] for k, t in stated["trim"].items()} == dict.fromkeys(trims, "stated")
    assert {k: t["source"] for k, t in estimated["trim"].items()} == dict.fromkeys(
        trims, "quiet_stretch"
    )
    for name, value in trims.items():
        assert estimated["trim"][name]["value"] == pytest.approx(value, abs=1e-12)
    assert estimated["jrms"] == pytest.approx(plain["jrms"], rel=1e-6)
    untrimmed = client.post(
        "/v1/verify", json={"model": START, "record": positions, "remove_input_trim": False}
    ).json()
    assert untrimmed["jrms"] > 2 * plain["jrms"]  # the trims matter: a step of each


def test_a_stated_trim_of_an_unrecorded_input_is_a_422_at_it(client, store, record):
    aileron_only = {k: v for k, v in record.items() if k != "delta_r"}
    body = {"measurement": MEASUREMENT, "model": START,
            "verification": [{**aileron_only, "trim": {"delta_r": 0.01}}]}  # fmt: skip
    response = client.post("/v1/studies", json=body)
    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"][:5] == ["body", "verification", 0, "trim",
                                                       "delta_r"]  # fmt: skip


# The study's frequency-response measurement as the upload takes it (one row per channel and
# frequency); iteration 0 is the starting model whatever the measurement.
FR_CSV = "\n".join(
    ["omega_rad_s,channel,mag_db,phase_deg"]
    + [
        f"{w!r},{name},{m!r},{p!r}"
        for name, channel in MEASUREMENT["channels"].items()
        for w, m, p in zip(MEASUREMENT["omega_rad_s"], channel["magnitude_db"],
                           channel["phase_deg"], strict=True)
    ]
)  # fmt: skip


def csv_of(record: dict) -> str:
    """A record as the upload takes it: a header, then one row per sample."""
    names = list(record)
    rows = zip(*(record[n] for n in names), strict=True)
    return "\n".join([",".join(names), *(",".join(repr(v) for v in row) for row in rows)])


def test_an_upload_with_a_verification_file_stores_it_as_the_json_body_would(client, store, record):
    form = {"model": json.dumps(START), "name": "flight 7"}
    files = [("measurement", ("fr.csv", FR_CSV, "text/csv")),
             ("verification", ("doublets.csv", csv_of(record), "text/csv"))]  # fmt: skip
    uploaded = client.post("/v1/studies/upload", data=form, files=files)
    assert uploaded.status_code == 201, uploaded.text
    posted = create(client, verification=[record])

    assert uploaded.json()["verification"] == [record]  # repr() round-trips every float
    [match] = uploaded.json()["iterations"][0]["verification"]
    assert match["jrms"] == pytest.approx(posted["iterations"][0]["verification"][0]["jrms"])


def test_a_verification_file_that_is_not_a_record_is_a_422_at_it(client, store):
    files = [("measurement", ("fr.csv", FR_CSV, "text/csv")),
             ("verification", ("fr.csv", FR_CSV, "text/csv"))]  # fmt: skip
    response = client.post("/v1/studies/upload", data={"model": "{}", "name": "x"}, files=files)
    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "verification", 0] and "not a record" in error["msg"]
    assert client.get("/v1/studies").json()["studies"] == []

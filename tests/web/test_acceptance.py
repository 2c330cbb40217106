"""Issue 24's acceptance, in one flow of the dashboard in headless Chromium: a new user imports
a JSBSim aircraft in the page, uploads two records and a verification record, creates a study,
diagnoses it, adds the named effect and refits, reads the verification, and exports the report,
without typing a derivative."""

import json

import pytest

from tests.web.test_dashboard import choose_jsbsim_test_point, wait_for_bode, wait_idle

pytestmark = pytest.mark.slow

LAG_S = 0.1
"""The aileron actuator lag the records hold and the imported aircraft lacks, s."""

NOISE = {"beta": 5e-4, "p": 2e-3, "r": 1e-3, "phi": 1e-3}  # rad, rad/s: sensor noise


def records(page, aircraft: dict, recipe: dict, seed: int, count: int) -> list[dict]:
    """``count`` noisy records of ``aircraft`` with the lag, made by POST /v1/synthesize (the
    aileron flown, the rudder recorded at trim: 0)."""
    truth = {"aircraft": aircraft, "effects": [{"name": "actuator_lag", "params": {"tau": LAG_S}}]}
    recipe = {"input": recipe, "noise": NOISE, "seed": seed, "records": count}
    body = {"truth": truth, "time_history": recipe}
    made = page.request.post("/v1/synthesize", data=body)
    assert made.status == 200, made.text()
    found = made.json()["measurement"]["records"]
    return [{**r, "delta_r": [0.0] * len(r["t"])} for r in found]


def write_csv(path, record: dict) -> str:
    names = list(record)
    rows = zip(*(record[n] for n in names), strict=True)
    path.write_text("\n".join([",".join(names), *(",".join(map(repr, r)) for r in rows)]))
    return str(path)


def test_import_upload_diagnose_fit_verify_and_report_without_typing_a_derivative(
    page, screenshot, tmp_path
):
    # 1. Import: JSBSim's T-6 at a test point, trimmed by the service.
    choose_jsbsim_test_point(page, "t6texan2", airspeed_fps=300, altitude_ft=5000)
    drawn = page.evaluate("window.dashboard.bodeDrawn")
    page.click("#import-button")
    wait_for_bode(page, drawn + 1)
    imported = page.evaluate("window.dashboard.imported.aircraft")

    # 2. Flight records: two aileron sweeps for the fit, a multisine held out to verify.
    sweep = {"kind": "chirp", "amplitude_rad": 0.02, "band_rad_s": [0.3, 12.0],
             "duration_s": 100.0, "sample_rate_hz": 50.0}  # fmt: skip
    multisine = {"kind": "multisine", "amplitude_rad": 0.02, "band_rad_s": [0.5, 10.0],
                 "duration_s": 30.0, "sample_rate_hz": 50.0}  # fmt: skip
    fitted = [write_csv(tmp_path / f"sweep-{i}.csv", r)
              for i, r in enumerate(records(page, imported, sweep, seed=1, count=2))]  # fmt: skip
    [held_out] = records(page, imported, multisine, seed=3, count=1)
    page.set_input_files("#csv-file", fitted)
    page.set_input_files("#verification-file", write_csv(tmp_path / "multisine.csv", held_out))
    page.click("#upload-button")
    page.wait_for_function("window.dashboard.history && window.dashboard.history.length === 1")
    wait_idle(page)
    study = page.evaluate("window.dashboard.study")
    assert len(study["measurement"]["records"]) == 2 and len(study["verification"]) == 1
    start = study["iterations"][0]["model"]["aircraft"]
    assert {k: start[k] for k in ("Cn_beta", "Cl_p", "Cn_r")} == {
        k: imported[k] for k in ("Cn_beta", "Cl_p", "Cn_r")
    }  # the imported aircraft, untouched

    # 3. Diagnose: the service's stages on the progress line, then the missing effect.
    page.click("#diagnose-button")
    page.wait_for_selector("#add-effect-button:not([disabled])", timeout=60_000)
    assert page.evaluate("window.dashboard.diagnosis.verdict.missing_effect") == "actuator_lag"
    shown = page.evaluate("window.dashboard.progress")
    assert any(
        label.endswith("trying actuator_lag" + label[label.rfind(" (") :]) for label in shown
    )

    # 4. Add it and refit: the lag found within 3 sigma of the truth, on the fit's table.
    page.click("#add-effect-button")
    page.wait_for_function("window.dashboard.history.length === 2", timeout=60_000)
    wait_idle(page)
    rows = page.eval_on_selector_all(
        "#fit-table tbody tr", "rows => rows.map(r => [...r.cells].map(c => c.textContent))"
    )
    [(_, value, std, *_)] = [r for r in rows if r[0] == "actuator_lag.tau"]
    assert abs(float(value) - LAG_S) < 3 * float(std)

    # 5. Verify: on the record the fits never saw, Jrms falls with the effect added.
    verified = page.eval_on_selector_all(
        "#verification-table tbody tr", "rows => rows.map(r => r.cells[2].textContent)"
    )
    before, after = (float(text.split()[0]) for text in verified)
    assert after < 0.5 * before

    # 6. The report: one file, which opens with the verdict and the fitted lag.
    with page.expect_download() as download:
        page.click("#report-button")
    saved = tmp_path / download.value.suggested_filename
    download.value.save_as(saved)
    report = page.context.new_page()
    report.goto(saved.as_uri())
    body = report.inner_text("body")
    assert "actuator_lag.tau" in body and json.dumps(study["id"]).strip('"') in body
    report.close()
    screenshot("acceptance-whole-flow")

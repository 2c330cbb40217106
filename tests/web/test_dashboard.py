"""The dashboard in headless Chromium against a real service: what a person sees and does."""

import re

import pytest

from app.physics.channels import OUTPUTS

pytestmark = pytest.mark.slow


def plotted(page, element_id: str) -> list[dict]:
    """The traces plotly drew in ``element_id``: name, axis and data."""
    return page.evaluate(
        """id => document.getElementById(id).data.map(t => (
               {name: t.name, xaxis: t.xaxis, yaxis: t.yaxis, x: t.x, y: t.y}))""",
        element_id,
    )


def bode_trace(traces: list[dict], model: str, channel: str, row: int) -> dict:
    """The trace of ``model`` in ``channel``'s column, row 0 (magnitude) or 1 (phase)."""
    index = row * len(OUTPUTS) + OUTPUTS.index(channel) + 1
    suffix = "" if index == 1 else str(index)
    (trace,) = [t for t in traces if t["name"] == model and t["xaxis"] == f"x{suffix}"]
    return trace


def wait_for_bode(page, count: int) -> list[dict]:
    """The Bode traces once the page has drawn answer number ``count`` or later."""
    idle = "document.body.getAttribute('aria-busy') !== 'true'"
    page.wait_for_function(f"n => window.dashboard.bodeDrawn >= n && {idle}", arg=count)
    return plotted(page, "bode-plot")


def peak_frequency(trace: dict) -> float:
    """omega (rad/s) of the largest magnitude of a trace."""
    return trace["x"][max(range(len(trace["y"])), key=trace["y"].__getitem__)]


def test_bode_plots_show_the_seed_dutch_roll_and_its_unsteady_peak(page, screenshot):
    traces = wait_for_bode(page, 1)
    assert len(traces) == 2 * 2 * len(OUTPUTS)  # steady and unsteady; magnitude and phase
    steady = bode_trace(traces, "steady", "beta", 0)
    unsteady = bode_trace(traces, "unsteady", "beta", 0)
    # MODEL.md: steady Dutch roll 4.892 rad/s, unsteady 4.958 rad/s with less damping, so a
    # higher resonance: beta/delta_a is -3.2 dB (steady) and +0.1 dB (unsteady) at 5 rad/s.
    assert 4.6 < peak_frequency(steady) < 5.2
    assert 4.6 < peak_frequency(unsteady) < 5.2
    assert max(unsteady["y"]) - max(steady["y"]) > 2.0
    titles = page.evaluate(
        "document.getElementById('bode-plot').layout.annotations.map(a => a.text)"
    )
    # one column per output of GET /v1/channels, titled with the response's unit
    # on two lines (ten columns' titles ran into each other), in the page's (imperial) unit
    assert titles == ["β / δa<br>(rad/rad)", "p / δa<br>((rad/s)/rad)", "r / δa<br>((rad/s)/rad)",
                      "φ / δa<br>(rad/rad)", "ay / δa<br>((ft/s^2)/rad)"]  # fmt: skip
    screenshot("dashboard-model")


def test_editing_a_derivative_redraws_the_plots(page):
    before = bode_trace(wait_for_bode(page, 1), "steady", "beta", 0)
    # Twice the yaw damping Cn_r: a better-damped Dutch roll, a lower resonance peak.
    page.fill("#param-Cn_r", "-0.18")
    page.dispatch_event("#param-Cn_r", "change")
    after = bode_trace(wait_for_bode(page, 2), "steady", "beta", 0)
    assert max(after["y"]) < max(before["y"]) - 3.0


def test_a_refused_value_shows_the_422_detail_and_marks_the_field(page):
    wait_for_bode(page, 1)
    page.fill("#param-unsteady_sidewash-H", "-1")
    page.dispatch_event("#param-unsteady_sidewash-H", "change")
    page.wait_for_selector("#error-box:not([hidden])")
    assert "HTTP 422" in page.inner_text("#error-title")
    assert "params.H" in page.inner_text("#error-message")
    assert page.get_attribute("#param-unsteady_sidewash-H", "aria-invalid") == "true"


def history_costs(page) -> list[float]:
    """The fit's chi-square at each iteration, as plotted in the error-history chart."""
    return page.evaluate("document.getElementById('history-plot').data[0].y")


def wait_idle(page, timeout_ms: float = 60_000) -> None:
    """Until no request of the page is in flight."""
    page.wait_for_function(
        "document.body.getAttribute('aria-busy') === 'false'", timeout=timeout_ms
    )


def create_sidewash_challenge(page, seed: int) -> None:
    """Create, in the page, a challenge hiding the sidewash lag, and wait for its first plots."""
    wait_for_bode(page, 1)
    page.select_option("#challenge-effect", "unsteady_sidewash")
    page.fill("#challenge-seed", str(seed))
    page.click("#challenge-button")
    page.wait_for_function("window.dashboard.history && window.dashboard.history.length === 1")
    wait_idle(page)


def test_challenge_diagnosis_and_the_added_effect_lower_the_error(page, screenshot, tmp_path):
    create_sidewash_challenge(page, seed=1)
    # The steady model misses the sidewash lag: the overlay shades where it fails.
    assert page.evaluate("document.getElementById('overlay-plot').layout.shapes.length") > 0
    (baseline,) = history_costs(page)
    screenshot("dashboard-study")

    page.click("#diagnose-button")
    page.wait_for_selector("#add-effect-button:not([disabled])", timeout=60_000)
    # The diagnosis names a tail effect: sidewash lag, or the tail side-force lag that the
    # data may not tell from it (both lower the Dutch-roll damping, MODEL.md).
    suggested = page.evaluate("window.dashboard.diagnosis.verdict.missing_effect")
    assert suggested in ("unsteady_sidewash", "unsteady_tail_sideforce")
    assert suggested in page.inner_text("#add-effect-button")
    # The verdict leads with the misfit, then names the effect (issue 21's verdict words).
    explanation = page.inner_text("#diagnosis-explanation")
    assert explanation.startswith("The model misses the data") and "Missing: " in explanation
    ranked = page.eval_on_selector_all("#diagnosis-table tbody tr", "rows => rows.length")
    assert ranked >= 2
    shown = page.evaluate("window.dashboard.progress")
    assert any(label.startswith("Running the diagnosis") for label in shown)

    page.click("#add-effect-button")
    page.wait_for_function("window.dashboard.history.length === 2", timeout=60_000)
    wait_idle(page)
    costs = history_costs(page)
    assert costs[0] == pytest.approx(baseline)
    assert costs[1] < costs[0]
    labels = page.evaluate("document.getElementById('history-plot').data[0].text")
    assert labels == ["baseline", f"+{suggested}"]
    assert f"Adding {suggested} and refitting" in page.evaluate("window.dashboard.progress")
    assert page.is_hidden("#progress")
    # The dashed curve of the model before the step is that model, with its own fitted aircraft.
    drawn, expected = page.evaluate(
        """async () => {
            const study = window.dashboard.study, before = study.iterations[0];
            const label = `model 0 (${before.change.label})`;
            const trace = document.getElementById("overlay-plot").data
                .find(t => t.name === label && t.xaxis === "x");
            const answer = await (await fetch("/v1/frequency-response", {
                method: "POST", headers: {"Content-Type": "application/json"},
                body: JSON.stringify({aircraft: before.model.aircraft,
                    models: {m: {effects: before.model.effects}}, frequency: {omega: trace.x}})
            })).json();
            return [trace.y, answer.responses.m.beta.magnitude_db];
        }"""
    )
    assert drawn == pytest.approx(expected, abs=1e-9)
    # The fitted model on the page: every free parameter with its sigma and change, and the
    # modes with theirs, as the stored iteration holds them.
    fit = page.evaluate("window.dashboard.study.iterations[1].fit")
    rows = page.eval_on_selector_all(
        "#fit-table tbody tr", "rows => rows.map(r => [...r.cells].map(c => c.textContent))"
    )
    assert [r[0] for r in rows] == list(fit["estimates"])
    for name, value, std, *_ in rows:
        assert float(value) == pytest.approx(fit["estimates"][name]["value"], rel=1e-3), name
        assert float(std) == pytest.approx(fit["estimates"][name]["std"], rel=0.051), (
            name
        )  # 2 digits
    modes = page.eval_on_selector_all(
        "#fit-modes-table tbody tr", "rows => rows.map(r => r.cells[1].textContent)"
    )
    assert len(modes) == len(fit["modes"]) and any("±" in m for m in modes)
    screenshot("dashboard-challenge")

    # The report: one self-contained HTML file that opens in Chromium with its figures drawn
    # (SVG data URLs: no request leaves the file) and the page's tables and verdict.
    with page.expect_download() as download:
        page.click("#report-button")
    saved = tmp_path / download.value.suggested_filename
    download.value.save_as(saved)
    report = page.context.new_page()
    requests: list[str] = []
    report.on(
        "request", lambda r: requests.append(r.url) if not r.url.startswith("data:") else None
    )
    report.goto(saved.as_uri())
    images = report.eval_on_selector_all(
        "img", "imgs => imgs.map(i => [i.complete, i.naturalWidth, i.src.split(',')[0]])"
    )
    assert len(images) >= 3 and all(done and width > 0 for done, width, _ in images)
    assert {src for *_, src in images} == {"data:image/svg+xml"}
    assert requests == [saved.as_uri()]
    shown = report.eval_on_selector_all(
        "#fit-table tbody tr", "rows => rows.map(r => [...r.cells].map(c => c.textContent))"
    )
    assert shown == rows
    assert page.inner_text("#diagnosis-explanation") in report.inner_text("body")
    assert "plotly.js" in report.inner_text("body") and page.evaluate(
        "window.dashboard.study.id"
    ) in report.inner_text("body")
    report.close()


# MODEL.md's reference table, steady model: r / delta_a at five frequencies (dB, deg).
STEADY_YAW_RATE_CSV = """omega_rad_s,channel,mag_db,phase_deg
1,r,1.723,-53.48
4,r,7.730,-84.17
5,r,11.376,-159.93
7,r,-1.456,126.13
10,r,-10.707,101.82
"""


def test_a_csv_upload_of_the_reference_values_matches_the_steady_model(page, screenshot):
    wait_for_bode(page, 1)
    csv = {"name": "steady-r.csv", "mimeType": "text/csv", "buffer": STEADY_YAW_RATE_CSV.encode()}
    page.set_input_files("#csv-file", files=[csv])
    page.click("#upload-button")
    page.wait_for_function("window.dashboard.history && window.dashboard.history.length === 1")
    wait_idle(page)
    (point,) = page.evaluate("window.dashboard.history")
    assert history_costs(page) == [point["chi_square"]]  # the chart: the fit's chi-square
    J = point["J"]
    # The table is rounded to 0.001 dB and 0.01 deg: J = (20/n) sum(dB^2 + 0.01745 deg^2)
    # is then at most 20 (0.0005^2 + 0.01745 * 0.005^2) = 1.4e-5.
    assert J < 1.5e-5
    assert page.evaluate("window.dashboard.study.name") == "steady-r.csv"
    assert "r" in page.evaluate("Object.keys(window.dashboard.study.frequency_response.channels)")
    screenshot("dashboard-upload")


def test_a_hidden_effect_the_service_cannot_build_shows_its_422(page):
    wait_for_bode(page, 1)
    page.select_option("#challenge-effect", "custom_transfer")  # needs a user's transfer
    page.click("#challenge-button")
    page.wait_for_selector("#error-box:not([hidden])")
    assert "HTTP 422" in page.inner_text("#error-title")
    assert "truth.effects.0" in page.inner_text("#error-message")


def test_a_random_challenge_hides_one_effect_until_revealed(page):
    wait_for_bode(page, 1)
    page.click("#challenge-button")  # the default option: drawn at random
    page.wait_for_selector("#reveal-button:not([disabled])")
    wait_idle(page)
    assert page.is_hidden("#error-box")
    study = page.evaluate("window.dashboard.study")
    assert study["challenge"] and not study["revealed"]
    assert study["starting_model"]["effects"] == []
    page.click("#reveal-button")
    page.wait_for_selector("#reveal-output:not([hidden])")
    (hidden,) = page.evaluate("window.dashboard.reveal.missing_effects")
    assert hidden in page.inner_text("#reveal-output")
    assert hidden not in study["name"]


def test_a_whole_airframe_preset_shows_both_controls_and_no_unsteady_model(page):
    wait_for_bode(page, 1)
    page.select_option("#preset-select", "t37")

    traces = wait_for_bode(page, 2)

    assert {t["name"] for t in traces} == {"steady"}  # no seed tail: no unsteady model
    titles = page.evaluate(
        "document.getElementById('bode-plot').layout.annotations.map(a => a.text)"
    )
    assert len(titles) == 10 and "r / δr<br>((rad/s)/rad)" in titles
    assert page.locator("#param-Cn_dr").input_value() == "-0.0365"
    # No fin is invented: its fields are blank, and the note says what the tail effects need.
    assert page.input_value("#param-lv") == ""
    assert page.get_attribute("#param-lv", "placeholder") == "not given"
    assert "No unsteady_tail_sideforce: it acts on the vertical tail" in page.inner_text(
        "#effect-editor"
    )


def test_a_study_with_a_verification_record_overlays_measured_and_simulated_outputs(
    page, screenshot
):
    from tests.api.test_studies import MEASUREMENT, START
    from tests.api.test_study_verification import AILERON, RUDDER, TRUTH, T

    wait_for_bode(page, 1)
    body = {"model": TRUTH, "t": T.tolist(), "delta_a": AILERON.tolist(),
            "delta_r": RUDDER.tolist()}  # fmt: skip
    simulated = page.request.post("/v1/simulate", data=body).json()["record"]
    record = {k: simulated[k] for k in ("t", "delta_a", "delta_r", "p", "r")}
    created = page.request.post(
        "/v1/studies",
        data={"name": "verified", "measurement": MEASUREMENT, "model": START,
              "verification": [record]},
    )  # fmt: skip
    assert created.status == 201, created.text()
    study_id = created.json()["id"]
    page.reload()
    page.wait_for_function(
        "id => [...document.getElementById('study-picker').options].some(o => o.value === id)",
        arg=study_id,
    )
    page.select_option("#study-picker", study_id)
    page.click("#open-button")
    page.wait_for_function("window.dashboard.verification && window.dashboard.history")
    wait_idle(page)
    traces = plotted(page, "verification-plot")
    names = [t["name"] for t in traces]
    assert names == ["p measured", "p model 0 (baseline)", "r measured", "r model 0 (baseline)"]
    assert traces[0]["y"] == pytest.approx(record["p"])
    assert traces[0]["x"] == pytest.approx(record["t"])
    answer = page.evaluate("window.dashboard.verification")
    bias = answer["outputs"]["p"]["bias"]
    expected = [y + bias for y in answer["simulation"]["record"]["p"]]
    assert traces[1]["y"] == pytest.approx(expected)
    assert page.is_visible("#verification-table")
    rows = page.eval_on_selector_all(
        "#verification-table tbody tr", "rows => rows.map(r => r.innerText)"
    )
    jrms = created.json()["iterations"][0]["verification"][0]["jrms"]
    assert len(rows) == 1 and rows[0].startswith("0 (baseline)")
    assert jrms >= 0.01 and f"{jrms:.2f} (" in rows[0]  # formatCost: two decimals
    screenshot("dashboard-verification")


def test_the_first_click_after_editing_a_field_is_not_lost(page):
    """Editing a field, then clicking "Create a study from the file": the field's change
    event (on the click's mousedown) starts the Bode redraw, and the click still creates the
    study. It was lost: while any request ran, the page's buttons took no pointer events."""
    wait_for_bode(page, 1)
    csv = {"name": "steady-r.csv", "mimeType": "text/csv", "buffer": STEADY_YAW_RATE_CSV.encode()}
    page.set_input_files("#csv-file", files=[csv])
    page.fill("#param-Cn_r", "-0.1")
    page.click("#upload-button")
    page.wait_for_function("window.dashboard.bodeDrawn >= 2")  # the edit was taken
    page.wait_for_function(
        "window.dashboard.history && window.dashboard.history.length === 1", timeout=15_000
    )
    assert page.evaluate("window.dashboard.study.name") == "steady-r.csv"


def choose_jsbsim_test_point(page, aircraft: str, airspeed_fps: int, altitude_ft: int) -> None:
    """Fill the page's import form: a JSBSim aircraft, its airspeed (ft/s) and altitude (ft)."""
    wait_for_bode(page, 1)
    page.wait_for_function("document.getElementById('jsbsim-aircraft').options.length > 10")
    page.select_option("#jsbsim-aircraft", aircraft)
    page.fill("#jsbsim-airspeed", str(airspeed_fps))
    page.fill("#jsbsim-altitude", str(altitude_ft))


def test_a_jsbsim_aircraft_imported_in_the_page_becomes_the_model(page, screenshot):
    """Issue 24: import in the page, no derivative typed. The fields hold the importer's own
    values (run here in process), the caption and the Bode plots follow the aircraft, and an
    edit is said in the caption."""
    pytest.importorskip("jsbsim")
    from app.importers import import_jsbsim_aircraft

    choose_jsbsim_test_point(page, "t6texan2", airspeed_fps=300, altitude_ft=5000)
    drawn = page.evaluate("window.dashboard.bodeDrawn")
    page.click("#import-button")
    traces = wait_for_bode(page, drawn + 1)
    expected = import_jsbsim_aircraft("t6texan2", airspeed_fps=300.0, altitude_ft=5000.0)
    for name in ("Cn_beta", "Cl_p", "Cn_r", "mass", "V"):
        shown = float(page.input_value(f"#param-{name}"))
        assert shown == pytest.approx(expected[name], rel=1e-12), name
    assert page.inner_text("#model-caption").startswith("JSBSim t6texan2 at 300 ft/s, 5000 ft")
    assert "t6texan2/t6texan2.xml" in page.inner_text("#preset-description")
    assert {t["name"] for t in traces} == {"steady"}  # a whole airframe: no seed unsteady model
    page.fill("#param-Cn_r", "-0.2")
    page.dispatch_event("#param-Cn_r", "change")
    wait_for_bode(page, drawn + 2)
    assert page.inner_text("#model-caption").endswith("(edited)")
    assert "Edited here: Cn_r." in page.inner_text("#preset-description")
    screenshot("dashboard-jsbsim-import")


def test_a_stored_study_opened_from_the_list_brings_its_aircraft_to_section_1(page):
    """Issue 24: a study opened from the list left section 1 on the Navion; its aircraft is
    now the model there, named after the study."""
    wait_for_bode(page, 1)
    page.select_option("#preset-select", "t37")
    wait_for_bode(page, 2)
    csv = {"name": "t37-r.csv", "mimeType": "text/csv", "buffer": STEADY_YAW_RATE_CSV.encode()}
    page.set_input_files("#csv-file", files=[csv])
    page.click("#upload-button")
    page.wait_for_function("window.dashboard.history && window.dashboard.history.length === 1")
    wait_idle(page)
    study_id = page.evaluate("window.dashboard.study.id")
    page.reload()
    wait_for_bode(page, 1)
    assert page.input_value("#param-Cl_beta_wf") != ""  # the Navion again, after the reload
    page.select_option("#study-picker", study_id)
    drawn = page.evaluate("window.dashboard.bodeDrawn")
    page.click("#open-button")
    wait_for_bode(page, drawn + 1)
    assert page.input_value("#param-Cn_dr") == "-0.0365"  # the T-37's, not the Navion's 0
    assert page.locator("#param-Cl_beta_wf").count() == 0  # a whole airframe
    assert page.inner_text("#model-caption").startswith("study “t37-r.csv”")


def test_the_diagnosis_shows_the_services_stages_and_can_be_cancelled(page, screenshot):
    create_sidewash_challenge(page, seed=2)

    # Cancel as soon as it starts (in one turn of the page's script: no race with the answer).
    page.evaluate("""() => {
        document.getElementById("diagnose-button").click();
        document.getElementById("cancel-button").click();
    }""")
    wait_idle(page)
    assert page.inner_text("#diagnosis-explanation").startswith("Diagnosis cancelled")
    assert page.is_hidden("#error-box") and page.is_hidden("#cancel-button")
    assert page.is_hidden("#diagnosis-table")

    # Run to its end: the progress line showed each of the service's stages, in order.
    page.click("#diagnose-button")
    page.wait_for_selector("#add-effect-button:not([disabled])", timeout=60_000)
    staged = [
        re.fullmatch(r"Running the diagnosis.*: (.+) \((\d+) of (\d+)\)", label)
        for label in page.evaluate("window.dashboard.progress")
    ]
    staged = [(m[1], int(m[2]), int(m[3])) for m in staged if m]
    ranked = page.evaluate("window.dashboard.diagnosis.ranking.map(c => c.effect)")
    total = staged[-1][2]  # the selection, the baseline's fit, then a refit per candidate
    run = staged[-total:]
    assert [done for _, done, _ in run] == list(range(1, total + 1))
    tried = {stage.removeprefix("trying ") for stage, _, _ in run if stage.startswith("trying ")}
    assert tried == set(ranked) and total == len(ranked) + 2
    assert page.is_hidden("#cancel-button") and page.is_hidden("#progress-bar")
    screenshot("dashboard-diagnosis-done")


def test_the_import_sets_fuel_and_payload_and_says_the_weight_and_cg(page, screenshot):
    """Issue 24: a test point's weight and balance. The page lists the file's point masses
    after an import; changed, with the fuel, they are the next import's, whose mass and
    inertias are the importer's own at that loading."""
    pytest.importorskip("jsbsim")
    from app.importers import Configuration, import_jsbsim_aircraft

    choose_jsbsim_test_point(page, "J3Cub", airspeed_fps=110, altitude_ft=2000)
    assert page.is_hidden("#jsbsim-payload")
    page.click("#import-button")
    page.wait_for_selector("#jsbsim-payload-0")
    assert page.inner_text("#jsbsim-payload label") == "Pilot"
    assert float(page.input_value("#jsbsim-payload-0")) == pytest.approx(137.22)

    page.fill("#jsbsim-payload-0", "237.22")
    page.fill("#jsbsim-fuel", "0.25")
    drawn = page.evaluate("window.dashboard.bodeDrawn")
    page.click("#import-button")
    wait_for_bode(page, drawn + 1)
    loading = Configuration(fuel_fraction=0.25, payload_lbs={"Pilot": 237.22})
    expected = import_jsbsim_aircraft(
        "J3Cub", airspeed_fps=110.0, altitude_ft=2000.0, configuration=loading
    )
    for name in ("mass", "Ix", "Iz", "Ixz", "alpha0", "Cl_p"):
        assert float(page.input_value(f"#param-{name}")) == pytest.approx(expected[name]), name
    weight = expected["loading"]["weight_lbs"]
    assert page.inner_text("#import-note").startswith(f"Weight {weight:.0f} lbs, CG x ")
    assert "point masses Pilot 237 lbs" in page.inner_text("#import-note")
    assert f"JSBSim J3Cub at 110 ft/s, 2000 ft, {weight:.0f} lbs" in page.inner_text(
        "#model-caption"
    )
    screenshot("dashboard-import-loading")


def test_a_whole_airframe_given_its_fin_shows_the_model_with_and_without_the_unsteady_tail(
    page, screenshot
):
    """Issue 24: "with and without" the unsteady tail for any aircraft that has one. The J3Cub
    import gives its fin's area and arm; given the rest, the tail's lag is an unsteady model
    beside the steady one, equal to it where the lag has died out (docs/model.md (F1):
    D(0) = 0) and apart from it near the Dutch roll."""
    pytest.importorskip("jsbsim")
    choose_jsbsim_test_point(page, "J3Cub", airspeed_fps=110, altitude_ft=2000)
    drawn = page.evaluate("window.dashboard.bodeDrawn")
    page.click("#import-button")
    wait_for_bode(page, drawn + 1)
    note = page.inner_text("#effect-editor")
    assert "No unsteady_tail_sideforce:" in note and "Zv" in note and "Cy_beta_v" in note

    for field, value in {"Zv": "2.5", "tail_chord": "3.0", "Cy_beta_v": "-2.0"}.items():
        drawn = page.evaluate("window.dashboard.bodeDrawn")
        page.fill(f"#param-{field}", value)
        page.dispatch_event(f"#param-{field}", "change")
        page.wait_for_function(f"window.dashboard.bodeDrawn > {drawn}")
    wait_idle(page)
    page.wait_for_selector("#param-unsteady_tail_sideforce-y")
    assert "No unsteady_sidewash: the aircraft's dsigma_dbeta is 0" in page.inner_text(
        "#effect-editor"
    )
    traces = plotted(page, "bode-plot")
    assert {t["name"] for t in traces} == {"steady", "unsteady"}
    assert page.inner_text("#model-caption").endswith("steady and unsteady models (edited)")
    steady = bode_trace(traces, "steady", "r", 0)  # r / delta_a
    unsteady = bode_trace(traces, "unsteady", "r", 0)
    gap = [abs(a - b) for a, b in zip(steady["y"], unsteady["y"], strict=True)]
    slow = [g for w, g in zip(steady["x"], gap, strict=True) if w <= 0.2]
    assert max(slow) < 1e-3 and max(gap) > 30 * max(slow)  # dB: equal at rest, not in motion
    # The unsteady curve is the imported aircraft with the fin typed and the lag's defaults.
    expected = page.evaluate(
        """async omega => {
            const aircraft = {...window.dashboard.imported.aircraft,
                              Zv: 2.5, tail_chord: 3.0, Cy_beta_v: -2.0};
            const answer = await (await fetch("/v1/frequency-response", {
                method: "POST", headers: {"Content-Type": "application/json"},
                body: JSON.stringify({aircraft, frequency: {omega},
                    models: {m: {effects: [{name: "unsteady_tail_sideforce"}]}}})})).json();
            return answer.responses.m.r.magnitude_db;
        }""",
        unsteady["x"],
    )
    assert unsteady["y"] == pytest.approx(expected, abs=1e-9)
    modes = page.eval_on_selector_all("#modes-table tbody tr", "rows => rows.length")
    assert modes == 6  # dutch roll, roll, spiral, of each model
    screenshot("dashboard-whole-airframe-unsteady-tail")

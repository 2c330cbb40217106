"""The dashboard in headless Chromium against a real service: what a person sees and does."""

import pytest

pytestmark = pytest.mark.slow

CHANNELS = ("beta", "p", "r", "phi")


def plotted(page, element_id: str) -> list[dict]:
    """The traces plotly drew in ``element_id``: name, axis and data."""
    return page.evaluate(
        """id => document.getElementById(id).data.map(t => (
               {name: t.name, xaxis: t.xaxis, yaxis: t.yaxis, x: t.x, y: t.y}))""",
        element_id,
    )


def bode_trace(traces: list[dict], model: str, channel: str, row: int) -> dict:
    """The trace of ``model`` in ``channel``'s column, row 0 (magnitude) or 1 (phase)."""
    index = row * len(CHANNELS) + CHANNELS.index(channel) + 1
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


def test_bode_plots_show_the_seed_dutch_roll_and_its_unsteady_peak(page, artifacts):
    traces = wait_for_bode(page, 1)
    assert len(traces) == 2 * 2 * len(CHANNELS)  # steady and unsteady; magnitude and phase
    steady = bode_trace(traces, "steady", "beta", 0)
    unsteady = bode_trace(traces, "unsteady", "beta", 0)
    # MODEL.md: steady Dutch roll 4.892 rad/s, unsteady 4.958 rad/s with less damping, so a
    # higher resonance: beta/delta_a is -3.2 dB (steady) and +0.1 dB (unsteady) at 5 rad/s.
    assert 4.6 < peak_frequency(steady) < 5.2
    assert 4.6 < peak_frequency(unsteady) < 5.2
    assert max(unsteady["y"]) - max(steady["y"]) > 2.0
    page.screenshot(path=artifacts / "dashboard-model.png", full_page=True)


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

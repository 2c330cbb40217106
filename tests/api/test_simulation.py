"""POST /v1/simulate through the ASGI app."""

import numpy as np
import pytest
from scipy import signal

from app.physics.aircraft import NAVION
from app.physics.model import LateralModel

DT = 0.02
T = np.arange(0.0, 10.0, DT) + 50.0
DOUBLET = np.where((T >= 51) & (T < 52), 0.03, np.where((T >= 52) & (T < 53), -0.03, 0.0))
NAVION_MODEL = {"aircraft": {"preset": "navion"}}
UNSTEADY = {**NAVION_MODEL, "effects": [{"name": "unsteady_sidewash"},
                                        {"name": "unsteady_tail_sideforce"}]}  # fmt: skip


def simulate(client, model, **body):
    body = {"model": model, "t": T.tolist(), "delta_a": DOUBLET.tolist(), **body}
    return client.post("/v1/simulate", json=body)


def test_simulate_the_steady_navion_matches_lsim(client):
    response = simulate(client, NAVION_MODEL)
    assert response.status_code == 200
    body = response.json()
    assert body["method"] == "exact"
    assert body["units"]["p"] == "rad/s"
    assert set(body["relative_error"]) == {"beta", "p", "r", "phi", "ay"}
    A, B, C, D = (np.real(m) for m in LateralModel(NAVION).state_space(0.0))
    _, y, _ = signal.lsim((A, B[:, :1], C, D[:, :1]), DOUBLET, T - T[0], interp=False)
    for i, name in enumerate(("beta", "p", "r", "phi", "ay")):
        np.testing.assert_allclose(body["record"][name], y[:, i], rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(body["record"]["t"], T)


def lsim_roll_rate(deflection):
    A, B, C, D = (np.real(m) for m in LateralModel(NAVION).state_space(0.0))
    _, y, _ = signal.lsim((A, B[:, :1], C, D[:, :1]), deflection, T - T[0], interp=False)
    return y[:, 1]


def test_without_a_trim_the_inputs_are_deflections_and_the_answer_says_so(client):
    body = simulate(client, NAVION_MODEL).json()
    assert body["trim"]["delta_a"]["source"] == "none"
    assert body["trim"]["delta_a"]["value"] == 0.0


@pytest.mark.parametrize(
    ("extra", "source"),
    [({"trim": {"delta_a": 0.0116}}, "stated"), ({"remove_input_trim": True}, "quiet_stretch")],
)
def test_a_surface_position_less_its_trim_is_simulated(client, extra, source):
    """A surface recorded as its position (trim 0.0116 rad plus the doublet) simulates as the
    doublet alone, whether the trim is stated or taken from the quiet second before it."""
    noise = 1e-5 * np.random.default_rng(3).standard_normal(T.size)
    position = 0.0116 + DOUBLET + noise
    response = simulate(client, NAVION_MODEL, delta_a=position.tolist(), **extra)
    assert response.status_code == 200
    body = response.json()
    trim = body["trim"]["delta_a"]
    assert trim["source"] == source
    assert abs(trim["value"] - 0.0116) < 1e-5
    expected = lsim_roll_rate(position - trim["value"])
    np.testing.assert_allclose(body["record"]["p"], expected, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(body["record"]["delta_a"], position - trim["value"], atol=1e-15)
    untrimmed = lsim_roll_rate(position)
    assert np.max(np.abs(untrimmed - expected)) > 10 * np.max(np.abs(DOUBLET)) * 0.01


def test_a_trim_for_an_input_not_given_is_refused_at_its_field(client):
    response = simulate(client, NAVION_MODEL, trim={"delta_r": 0.01})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"][:3] == ["body", "trim", "delta_r"]


def test_simulate_an_unsteady_model_by_fft_states_its_error(client):
    response = simulate(client, UNSTEADY, hold="foh")
    assert response.status_code == 200
    body = response.json()
    assert body["method"] == "fft" and body["hold"] == "foh"
    assert "FFT" in body["accuracy"]
    assert max(body["relative_error"].values()) < 1e-4


@pytest.mark.parametrize(
    ("change", "field", "message"),
    [
        ({"t": [0.0, 0.02, 0.05] + [0.06 + 0.02 * k for k in range(497)]}, "t",
         "not uniformly sampled"),
        ({"delta_a": [0.0] * 10}, "delta_a", "delta_a has 10 samples"),
        ({"delta_a": None}, "delta_a", "needs an input"),
        ({"hold": "cubic"}, "hold", ""),
        ({"t": T[:5].tolist(), "delta_a": DOUBLET[:5].tolist()}, "t", "at least 16 samples"),
    ],
)  # fmt: skip
def test_simulate_refuses_bad_inputs_at_their_field(client, change, field, message):
    response = simulate(client, NAVION_MODEL, **change)
    assert response.status_code == 422
    error = response.json()["detail"][0]
    assert error["loc"][:2] == ["body", field]
    assert message in error["msg"]


def test_simulate_refuses_more_samples_than_the_limit(client, monkeypatch):
    monkeypatch.setenv("MAX_SYNTHESIS_SAMPLES", "100")
    from app.config import get_settings

    get_settings.cache_clear()
    try:
        response = simulate(client, NAVION_MODEL)
    finally:
        monkeypatch.delenv("MAX_SYNTHESIS_SAMPLES")
        get_settings.cache_clear()
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "t"]
    assert "MAX_SYNTHESIS_SAMPLES" in response.json()["detail"][0]["msg"]

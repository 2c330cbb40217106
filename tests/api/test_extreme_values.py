"""Values of extreme magnitude that were answered with a 500 or a wrong answer, each now a 422
located at the offending field with its reason, or a 200 whose numbers are right: a fit or a
diagnosis of a model whose derivatives overflow double precision; a simulation of an unsteady
model whose divergence lies beyond the frequencies its growth was sought at; time histories
whose samples underflow the single precision of the estimate."""

import numpy as np
import pytest
from scipy import signal

from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.errors import SingularFrequencyError
from app.physics.model import LateralModel
from app.physics.modes import MAX_GROWTH
from app.schemas.fit_time_domain import EXAMPLE_REQUESTS as TIME_DOMAIN_EXAMPLES
from app.schemas.measurement import measurement_data
from app.schemas.simulation import EXAMPLE_INPUTS
from tests.api.test_last_500s import ESTIMATES, UNSTEADY, assert_finite, estimate, record, refusal

OMEGA = np.logspace(-1, np.log10(20.0), 60)  # rad/s
MEASUREMENT = measurement_data(
    noisy_frequency_response(LateralModel(NAVION), OMEGA, 0.9, 20, seed=4)
)
OVERFLOWING = [{"Cn_da": 1e300}, {"Cn_da": -1e300}, {"Cl_da": 1e200}, {"Cl_p": 1e300},
               {"mass": 1e-300}]  # fmt: skip


# -- fits and diagnoses ----------------------------------------------------------------------------
@pytest.mark.parametrize("url", ["/v1/fit", "/v1/diagnose"])
@pytest.mark.parametrize("aircraft", OVERFLOWING, ids=str)
def test_a_fit_from_a_model_that_overflows_is_refused_at_the_model(client, url, aircraft):
    model = {"aircraft": {"preset": "navion", **aircraft}}
    body = {"model": model, "measurement": MEASUREMENT, "free": ["Cn_r", "Cl_r"]}
    loc, msg = refusal(client.post(url, json=body))
    assert loc == ["body", "model"] and "overflow double precision" in msg, msg


def test_a_free_derivative_of_1e300_starts_from_its_bound(client):
    model = {"aircraft": {"preset": "navion", "Cn_da": 1e300}}
    response = client.post("/v1/fit", json={"model": model, "measurement": MEASUREMENT})
    assert_finite(response)
    assert abs(response.json()["estimates"]["Cn_da"]["value"]) <= 50.0


@pytest.mark.parametrize("aircraft", OVERFLOWING[:2], ids=str)
def test_a_time_domain_fit_from_a_model_that_overflows_is_refused_at_the_model(client, aircraft):
    body = TIME_DOMAIN_EXAMPLES["leveller"]["value"]
    model = {**body["model"], "aircraft": {**body["model"]["aircraft"], **aircraft}}
    loc, msg = refusal(client.post("/v1/fit/time-domain", json={**body, "model": model}))
    assert loc == ["body", "model"] and "overflows double precision" in msg, msg


# -- simulations ---------------------------------------------------------------------------------
@pytest.mark.parametrize("roll_damping", [1e10, 1e20, 1e30])
def test_an_unsteady_divergence_beyond_every_mode_is_refused(client, roll_damping):
    """Cl_p > 0 puts the roll root near +2 Cl_p 1/s: the steady aircraft's exact response (the
    independent reference, scipy's lsim) overflows within the record, so no finite answer is
    right; the unsteady tail moves the root little."""
    aircraft = NAVION.with_values(Cl_p=roll_damping)
    A, B, C, D = (np.real(m) for m in LateralModel(aircraft).state_space(0.0))
    assert np.max(np.linalg.eigvals(A).real) > MAX_GROWTH
    t, u = np.asarray(EXAMPLE_INPUTS["t"]), np.asarray(EXAMPLE_INPUTS["delta_a"])
    with np.errstate(all="ignore"):
        _, y, _ = signal.lsim((A, B[:, :1], C, D[:, :1]), u, t - t[0], interp=False)
    assert not np.all(np.isfinite(y))
    model = {"aircraft": {"preset": "navion", "Cl_p": roll_damping}, "effects": UNSTEADY}
    loc, msg = refusal(client.post("/v1/simulate", json={"model": model, **EXAMPLE_INPUTS}))
    assert loc == ["body", "model"] and "grows faster than" in msg and "too fast" in msg, msg


# -- time histories ------------------------------------------------------------------------------
@pytest.mark.parametrize("url", ESTIMATES)
@pytest.mark.parametrize("scales, signal_name", [((1e-300, 1.0), "delta_a"), ((1.0, 1e-300), "p")])
def test_samples_that_underflow_single_precision_are_refused(client, url, scales, signal_name):
    loc, msg = refusal(estimate(client, url, {"records": [record(*scales)]}))
    assert loc[-3:] == ["records", 0, signal_name], loc
    assert "underflow" in msg and "1.18e-38" in msg and "not excited" not in msg, msg


@pytest.mark.parametrize("scales", [(1e-36, 1.0), (1.0, 1e-36)])
def test_samples_small_but_within_single_precision_give_the_scaled_estimate(client, scales):
    url = ESTIMATES[0]
    plain = estimate(client, url, {"records": [record()]}).json()["measurement"]["channels"]["p"]
    scaled = estimate(client, url, {"records": [record(*scales)]}).json()["measurement"]
    p = scaled["channels"]["p"]
    gain_db = 20.0 * np.log10(scales[1] / scales[0])
    np.testing.assert_allclose(p["magnitude_db"], np.add(plain["magnitude_db"], gain_db), atol=1e-5)
    np.testing.assert_allclose(p["phase_deg"], plain["phase_deg"], atol=1e-4)
    np.testing.assert_allclose(p["coherence"], plain["coherence"], atol=1e-6)


def test_a_pole_met_by_the_simulation_is_refused_at_the_model_not_at_frequency(client, monkeypatch):
    """A simulation takes no frequencies: a singular ``s I - A(s)`` on the FFT's own line is
    the model's to fix, located at ``model`` (it was at ``body.frequency``, no such field)."""

    def singular(self, s):
        raise SingularFrequencyError("s I - A(s) is singular at s = 1j rad/s", field="frequency")

    monkeypatch.setattr(LateralModel, "response", singular)
    model = {"aircraft": {"preset": "navion"}, "effects": [{"name": "unsteady_sidewash"}]}
    response = client.post("/v1/simulate", json={"model": model, **EXAMPLE_INPUTS})

    assert response.status_code == 422, response.text
    error = response.json()["detail"][0]
    assert error["loc"] == ["body", "model"]
    assert "singular" in error["msg"] and "FFT" in error["msg"]


@pytest.mark.parametrize("aircraft", [{"V": 1e155}, {"V": 1e300}, {"Ix": 1e-320}])
@pytest.mark.parametrize("path", ["/v1/models/state-space", "/v1/simulate", "/v1/fit"])
def test_an_aircraft_whose_scales_overflow_is_refused_at_the_aircraft(client, aircraft, path):
    """Found by the hostile fuzz: a speed whose square leaves double precision (a Python
    OverflowError in the dynamic pressure) was a 500 wherever the model was evaluated (fit,
    diagnose, compare, simulate, studies, state space)."""
    body = {"model": {"aircraft": {"preset": "navion", **aircraft}}}
    if path == "/v1/simulate":
        body |= EXAMPLE_INPUTS
    elif path == "/v1/fit":
        body["measurement"] = MEASUREMENT
    response = client.post(path, json=body)

    assert response.status_code == 422, response.text
    error = response.json()["detail"][0]
    assert error["loc"] == ["body", "model", "aircraft"] and "double precision" in error["msg"]

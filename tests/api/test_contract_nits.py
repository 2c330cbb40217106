"""Issue 24's contract nits, each as a user met it: what the API says of itself matches what it
does."""

import json
from pathlib import Path

import numpy as np
import pytest

from app.identification.diagnose import diagnose
from app.identification.relevance import Relevance
from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG
from app.physics.model import LateralModel
from tests.api.test_studies import FREE, MEASUREMENT, START, create

OMEGA = np.logspace(-1, np.log10(20.0), 60)  # rad/s

ROOT = Path(__file__).resolve().parents[2]
OPENAPI = json.loads((ROOT / "openapi" / "openapi.json").read_text())


@pytest.mark.parametrize("path", ["/v1/compare/upload", "/v1/studies/upload"])
def test_the_uploads_are_documented_as_the_multipart_forms_they_take(path):
    assert list(OPENAPI["paths"][path]["post"]["requestBody"]["content"]) == ["multipart/form-data"]


def test_a_model_is_documented_and_refused_as_an_object_not_a_list(client):
    described = OPENAPI["components"]["schemas"]["EffectsSpec"]["description"]
    assert '{"effects": [...]}' in described and "bare list" in described
    answer = client.post(
        "/v1/frequency-response",
        json={"models": {"lagged": [{"name": "actuator_lag"}]}, "frequency": {"omega": [1.0]}},
    )
    assert answer.status_code == 422
    [error] = answer.json()["detail"]
    assert error["loc"] == ["body", "models", "lagged"]
    assert '{"effects": [...]}' in error["msg"]


def test_one_model_gets_one_reduced_chi_square_in_a_study_and_in_a_fit(client, store):
    """A study's iteration 0 and a fit's ``before`` are the same model on the same data: the
    starting model, its parameters given, over every residual (0.705 and 0.714 before)."""
    [first] = create(client)["iterations"]
    fitted = client.post("/v1/fit", json={"model": START, "measurement": MEASUREMENT, "free": FREE})
    assert fitted.status_code == 200, fitted.text
    before = fitted.json()["before"]
    assert before["chi_square"] == pytest.approx(first["costs"]["chi_square"], rel=1e-9)
    assert before["reduced_chi_square"] == pytest.approx(
        first["costs"]["reduced_chi_square"], rel=1e-9
    )


def test_the_readme_says_how_to_serve_on_another_port():
    readme = (ROOT / "README.md").read_text()
    assert "PORT=" in readme and "make serve" in readme


def test_a_model_with_a_significant_candidate_is_not_called_adequate():
    """A 2 ms delay the Navion's model lacks: its misfit is inside the noise band as a whole,
    but the delay's own test is significant. One paragraph said both "adequate within the
    noise" and "p = 1.1e-05"; it now says how both hold."""
    truth = LateralModel(NAVION, (CATALOG["time_delay"]({"tau": 0.002}),))
    measured = noisy_frequency_response(truth, OMEGA, 0.9, 20, seed=1)
    d = diagnose(LateralModel(NAVION), measured, effects=["time_delay", "actuator_lag"])
    assert d.baseline_residual.within_noise and any(c.significant for c in d.ranking)
    assert "adequate" not in d.explanation
    assert "within the noise as a whole" in d.explanation and "p = " in d.explanation


@pytest.mark.parametrize(
    ("percent", "sigma", "resolved"),
    [(300.0, 1.5, False), (210.0, 4.0, False), (5.0, 3.0, True), (12.0, 0.5, True)],
)
def test_a_shift_is_told_in_percent_only_of_a_value_resolved_from_zero(percent, sigma, resolved):
    """``|value| / std = 100 sigma / percent``: Cy_p near zero shifted "by 2.1e+02 %" (a
    value within 2 sigma of zero) is told in sigma, with no percentage in the answer."""
    shift = Relevance(1.0, 5.0, "Cy_p", percent, sigma, (), True)
    assert shift.shift_resolved is resolved

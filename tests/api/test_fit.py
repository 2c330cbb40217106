"""POST /v1/fit through the ASGI app: recovery of known parameters from synthetic data, the
answer's shape, a fitted model that can be posted again, statuses and located 422s."""

from typing import Any

import numpy as np
import pytest

from app.identification.fit import DEFAULT_FREE_DERIVATIVES
from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.model import LateralModel
from app.physics.modes import modes
from app.schemas.measurement import measurement_data

OMEGA = np.logspace(-1, np.log10(20.0), 60)  # rad/s
TRUTH = LateralModel(NAVION)
MEASUREMENT = measurement_data(noisy_frequency_response(TRUTH, OMEGA, 0.9, 20, seed=4))
START = {"aircraft": {"preset": "navion", "Cn_r": -0.12, "Cl_p": -0.40}}
FREE = ["Cn_r", "Cl_p", "Cl_da", "Cn_da"]


def _post(client, **body: Any):
    return client.post("/v1/fit", json={"model": START, "measurement": MEASUREMENT, **body})


def test_fit_recovers_the_truth_and_the_error_falls_to_the_noise(client) -> None:
    response = _post(client, free=FREE)
    assert response.status_code == 200
    body = response.json()
    assert body["status"] == "converged"
    truth = TRUTH.parameter_values()
    for name in FREE:
        estimate = body["estimates"][name]
        assert abs(estimate["value"] - truth[name]) < 4.0 * estimate["std"], name
        assert estimate["std_percent"] == pytest.approx(
            100 * estimate["std"] / abs(estimate["value"])
        )
    dof = body["degrees_of_freedom"]
    assert dof == 4 * 2 * 60 - 4
    assert abs(body["after"]["reduced_chi_square"] - 1.0) < 4.0 * np.sqrt(2.0 / dof)
    truth_J = client.post(
        "/v1/compare",
        json={"model": {"aircraft": {"preset": "navion"}}, "measurement": MEASUREMENT},
    ).json()["overall"]["J"]
    assert body["after"]["J"] < 1.1 * truth_J < 0.2 * body["before"]["J"]  # down to the noise
    assert set(body["after"]["channels"]) == {"beta", "p", "r", "phi"}
    assert body["failing_bands_before"] and not body["failing_bands_after"]
    assert body["correlation"]["names"] == FREE
    assert np.allclose(np.diag(body["correlation"]["matrix"]), 1.0)
    assert body["noise_scale_estimated"] is False and body["prior_tension"] == []


def test_the_fitted_model_posts_again_at_the_optimum(client) -> None:
    first = _post(client, free=FREE).json()
    again = client.post(
        "/v1/fit", json={"model": first["model"], "measurement": MEASUREMENT, "free": FREE}
    )
    assert again.status_code == 200
    body = again.json()
    assert body["before"]["J"] == pytest.approx(first["after"]["J"], rel=1e-9)
    for name in FREE:
        assert body["estimates"][name]["value"] == pytest.approx(
            first["estimates"][name]["value"], abs=1e-3 * first["estimates"][name]["std"]
        )


def test_an_estimate_far_from_its_prior_is_reported(client) -> None:
    body = _post(client, free=FREE, priors={"Cn_r": {"mean": -0.2, "std": 0.01}}).json()
    tension = body["prior_tension"]
    assert [t["parameter"] for t in tension] == ["Cn_r"]
    assert tension[0]["sigma"] == pytest.approx(body["estimates"]["Cn_r"]["prior_tension_sigma"])
    assert tension[0]["sigma"] > 3.0


def test_the_default_free_set_is_used_when_free_is_omitted(client) -> None:
    body = _post(client).json()
    assert list(body["estimates"]) == list(DEFAULT_FREE_DERIVATIVES)


def test_unknown_averages_make_the_noise_scale_estimated(client) -> None:
    measurement = {**MEASUREMENT, "averages": None}
    response = client.post(
        "/v1/fit", json={"model": START, "measurement": measurement, "free": FREE}
    )
    assert response.status_code == 200
    body = response.json()
    assert body["noise_scale_estimated"] is True
    assert body["noise_variance_factor"] == pytest.approx(body["after"]["reduced_chi_square"])


def test_an_iteration_limit_returns_the_best_point_with_its_status(client) -> None:
    response = _post(client, free=FREE, max_iterations=1)
    assert response.status_code == 200
    body = response.json()
    assert body["status"] == "max_iterations"
    assert body["after"]["chi_square"] < body["before"]["chi_square"]


@pytest.mark.parametrize(
    ("body", "loc", "match"),
    [
        ({"free": ["Cn_r", "Cn_x"]}, ["body", "free", 1], "unknown parameter 'Cn_x'"),
        ({"free": ["unsteady_sidewash.F"]}, ["body", "free", 0], "add the effect"),
        ({"free": ["Cn_r", "Cn_r"]}, ["body", "free", 1], "listed twice"),
        ({"free": ["Cn_r"], "priors": {"Cl_p": {"mean": -0.5, "std": 0.1}}},
         ["body", "priors", "Cl_p"], "not free"),
        ({"free": ["Cn_r"], "priors": {"Cn_q": {"mean": -0.5, "std": 0.1}}},
         ["body", "priors", "Cn_q"], "unknown parameter"),
        ({"free": ["Cn_r"], "priors": {"Cn_r": {"mean": -0.1, "std": 0.0}}},
         ["body", "priors", "Cn_r", "std"], "greater than 0"),
        ({"free": ["Cn_r"], "priors": {"Cn_r": {"mean": -0.09, "std": 1e-300}}},
         ["body", "priors", "Cn_r", "std"], "leave it out of free"),
        ({"free": ["Cn_r"], "priors": {"Cn_r": {"mean": 1e200, "std": 1.0}}},
         ["body", "priors", "Cn_r", "mean"], "bounds"),
        ({"free": ["Cn_r"], "priors": {"Cn_r": {"mean": 1e308, "std": 1e-3}}},
         ["body", "priors", "Cn_r", "mean"], "bounds"),
        ({"free": ["Cn_r"], "max_iterations": 0}, ["body", "max_iterations"], "greater than"),
    ],
)  # fmt: skip
def test_bad_free_sets_and_priors_are_422_naming_the_field(client, body, loc, match) -> None:
    response = _post(client, **body)
    assert response.status_code == 422
    errors = response.json()["detail"]
    assert any(e["loc"] == loc and match in e["msg"] for e in errors), errors


def test_the_fitted_modes_come_with_sigma_that_cover_the_truth(client) -> None:
    body = _post(client, free=FREE).json()
    again = client.post("/v1/frequency-response", json={"aircraft": body["model"]["aircraft"],
                                                        "frequency": {"omega": [1.0]}})  # fmt: skip
    assert again.status_code == 200
    bare = {m["name"]: m for m in again.json()["modes"]["steady"]}
    truth = {m.name: m for m in modes(TRUTH)}
    found = {m["name"]: m for m in body["modes"]}
    assert set(found) == set(bare) == {"dutch_roll", "roll", "spiral"}
    for name, mode in found.items():
        for key in ("natural_frequency_rad_s", "damping_ratio", "time_constant_s"):
            expected = bare[name][key]
            assert mode[key] == (None if expected is None else pytest.approx(expected, rel=1e-12))
    dutch_roll, roll = found["dutch_roll"], found["roll"]
    assert dutch_roll["time_constant_std_s"] is None and roll["damping_ratio_std"] is None
    for mode, key, std in [
        (dutch_roll, "natural_frequency_rad_s", "natural_frequency_std_rad_s"),
        (dutch_roll, "damping_ratio", "damping_ratio_std"),
        (roll, "time_constant_s", "time_constant_std_s"),
    ]:
        assert 0 < mode[std] < 0.05 * abs(mode[key])
        assert abs(mode[key] - getattr(truth[mode["name"]], key)) < 3 * mode[std], key
    assert dutch_roll["std_note"] is None

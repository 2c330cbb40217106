"""The fit against what it must do: recover known parameters from synthetic data with H1
scatter, standard errors that match the scatter of estimates over noise realisations, priors
that pull as Gaussian algebra says, honest statuses, bounds, and located errors."""

import numpy as np
import pytest
from scipy import signal

from app.identification.fit import (
    DEFAULT_FREE_DERIVATIVES,
    DERIVATIVE_BOUND,
    Prior,
    default_free,
    fit,
)
from app.identification.measurement import ChannelMeasurement, FrequencyMeasurement
from app.identification.residuals import WeightedData
from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.channels import STATES
from app.physics.effects import CATALOG
from app.physics.errors import ParameterError
from app.physics.model import LateralModel

OMEGA = np.logspace(-1, np.log10(20.0), 100)  # rad/s: 4 channels x 100 frequencies
TRUTH = LateralModel(NAVION)
ELEVEN = [*DEFAULT_FREE_DERIVATIVES, "Cy_beta_v"]
"""The ten default derivatives and the tail slope: every non-aliased derivative of the steady
model."""


def _perturbed(model: LateralModel, names: list[str], fraction: float, seed: int):
    """``model`` with each of ``names`` scaled by a random factor in ``1 +- fraction``."""
    rng = np.random.default_rng(seed)
    values = model.parameter_values()
    return model.with_values({n: values[n] * (1 + rng.uniform(-fraction, fraction)) for n in names})


def _measurement(model: LateralModel, seed: int, *, coherence=0.9, averages=20):
    return noisy_frequency_response(model, OMEGA, coherence, averages, seed)


def test_fit_recovers_eleven_parameters_from_a_30_percent_perturbed_start() -> None:
    start = _perturbed(TRUTH, ELEVEN, 0.3, seed=0)
    result = fit(start, _measurement(TRUTH, seed=1), ELEVEN)
    assert result.status == "converged"
    truth = TRUTH.parameter_values()
    for name, estimate in result.estimates.items():
        assert abs(estimate.value - truth[name]) < 4.0 * estimate.std, name
    assert result.degrees_of_freedom == 800 - 11
    assert abs(result.reduced_chi_square_after - 1.0) < 4.0 * np.sqrt(2.0 / 789)
    assert result.chi_square_before > 10 * result.chi_square_after
    assert result.model.parameter_values()["Cn_r"] == result.estimates["Cn_r"].value


def test_cramer_rao_standard_errors_match_the_scatter_over_100_noise_realisations() -> None:
    """Same truth, 100 seeded noise draws: the sample standard deviation of each estimate is
    within 30 % of the mean Cramer-Rao standard error. The sampling error of a 100-sample
    standard deviation is about 7 % (1 / sqrt(2 * 99)), so 30 % is a 4-sigma band; with 40
    draws (11 %) the first 40 seeds put Cl_da at -30 %, a 2.7-sigma fluctuation shared with
    Cl_p (correlation 0.89)."""
    fits = [fit(TRUTH, _measurement(TRUTH, seed), ELEVEN) for seed in range(100, 200)]
    assert all(f.status == "converged" for f in fits)
    for name in ELEVEN:
        values = np.array([f.estimates[name].value for f in fits])
        predicted = np.mean([f.estimates[name].std for f in fits])
        assert abs(values.std(ddof=1) / predicted - 1.0) < 0.3, name


def _correlated_measurement(seed: int, rho: float, std_db: float, std_deg: float):
    """The truth's response with magnitude and phase errors that follow an AR(1) sequence along
    frequency (lag-one correlation ``rho``), of stated standard deviations ``std_db`` (dB) and
    ``std_deg`` (deg): the error of neighbouring bins of a windowed estimate."""
    rng = np.random.default_rng(seed)
    response = TRUTH.response(1j * OMEGA)[:4, 0]

    def ar1(std: float) -> np.ndarray:
        e = rng.normal(size=OMEGA.size) * np.sqrt(1.0 - rho**2)
        e[0] /= np.sqrt(1.0 - rho**2)
        return signal.lfilter([1.0], [1.0, -rho], e) * std

    channels = {
        name: ChannelMeasurement(
            row * 10.0 ** (ar1(std_db) / 20.0) * np.exp(1j * np.deg2rad(ar1(std_deg))),
            np.ones(OMEGA.size),
            np.full(OMEGA.size, std_db),
            np.full(OMEGA.size, std_deg),
        )
        for name, row in zip(STATES, response, strict=True)
    }
    return FrequencyMeasurement(omega=OMEGA, channels=channels)


def test_standard_errors_cover_errors_correlated_along_frequency() -> None:
    """Errors correlated at 0.6 from one frequency to the next (as neighbouring bins of a
    windowed estimate are) make the Cramer-Rao bound about sqrt((1 + 0.6) / (1 - 0.6)) = 2
    times optimistic for a smooth Jacobian: over 60 seeds the stated standard errors (the
    sandwich with the residuals' own correlation) match the scatter of the estimates within
    30 % (a 60-sample standard deviation is good to 9 %), where the bound would be 50 % low."""
    fits = [fit(TRUTH, _correlated_measurement(seed, 0.6, 0.3, 2.0), ELEVEN)
            for seed in range(300, 360)]  # fmt: skip
    assert all(f.status == "converged" for f in fits)
    assert 0.45 < np.mean([f.residual.correlation for f in fits]) < 0.65
    for name in ELEVEN:
        values = np.array([f.estimates[name].value for f in fits])
        predicted = np.mean([f.estimates[name].std for f in fits])
        assert abs(values.std(ddof=1) / predicted - 1.0) < 0.3, name


def test_unknown_averages_give_the_same_standard_errors_through_the_estimated_scale() -> None:
    known = _measurement(TRUTH, seed=5)
    unknown = FrequencyMeasurement(omega=known.omega, channels=known.channels, averages=None)
    a, b = fit(TRUTH, known, ELEVEN), fit(TRUTH, unknown, ELEVEN)
    assert not a.noise_scale_estimated and b.noise_scale_estimated
    # n_d = 1 weights make the residuals sqrt(20) times too small: chi2 / dof near 1 / 20.
    assert b.noise_variance_factor == pytest.approx(a.reduced_chi_square_after / 20.0, rel=1e-6)
    for name in ELEVEN:
        assert b.estimates[name].value == pytest.approx(a.estimates[name].value, rel=1e-6)
        ratio = b.estimates[name].std / a.estimates[name].std
        assert ratio == pytest.approx(np.sqrt(a.reduced_chi_square_after), rel=1e-6)


def test_a_prior_combines_with_the_data_as_two_gaussians() -> None:
    """One free parameter, nearly linear at this noise: the estimate with a prior is the
    precision-weighted mean of the data-only estimate and the prior mean, and its variance the
    inverse of the summed precisions."""
    measurement = _measurement(TRUTH, seed=7)
    alone = fit(TRUTH, measurement, ["Cn_r"]).estimates["Cn_r"]
    prior = Prior(mean=-0.095, std=2.0 * alone.std)
    pulled = fit(TRUTH, measurement, ["Cn_r"], {"Cn_r": prior}).estimates["Cn_r"]
    w_data, w_prior = alone.std**-2, prior.std**-2
    expected = (w_data * alone.value + w_prior * prior.mean) / (w_data + w_prior)
    assert pulled.value == pytest.approx(expected, abs=0.01 * alone.std)
    # Each fit's information is taken at its own estimate; they differ by 0.2 std, so do the
    # two informations, by a fraction of a percent (the model is not exactly linear).
    assert pulled.std == pytest.approx((w_data + w_prior) ** -0.5, rel=1e-2)
    assert pulled.prior_tension_sigma == pytest.approx((pulled.value - prior.mean) / prior.std)
    assert alone.prior_tension_sigma is None


def test_a_tight_prior_holds_a_parameter_and_reports_its_tension() -> None:
    measurement = _measurement(TRUTH, seed=8)
    result = fit(TRUTH, measurement, ELEVEN, {"Cn_p": Prior(mean=-0.06, std=1e-5)})
    estimate = result.estimates["Cn_p"]
    assert estimate.value == pytest.approx(-0.06, abs=1e-5)
    assert estimate.std < 1e-5
    assert abs(estimate.prior_tension_sigma) < 1.0
    # The data disagree with the held value: far beyond the noise (std of chi2/dof: sqrt(2/dof)).
    assert result.reduced_chi_square_after > 1.0 + 5.0 * np.sqrt(2.0 / result.degrees_of_freedom)


def test_unknown_scale_with_priors_weighs_data_by_the_estimated_noise() -> None:
    known = _measurement(TRUTH, seed=9)
    unknown = FrequencyMeasurement(omega=known.omega, channels=known.channels, averages=None)
    priors = {"Cn_r": Prior(mean=-0.095, std=0.002)}
    a, b = (
        fit(TRUTH, known, ["Cn_r", "Cl_p"], priors),
        fit(TRUTH, unknown, ["Cn_r", "Cl_p"], priors),
    )
    assert b.estimates["Cn_r"].value == pytest.approx(a.estimates["Cn_r"].value, rel=2e-3)
    assert b.estimates["Cn_r"].std == pytest.approx(a.estimates["Cn_r"].std, rel=0.05)


def test_an_iteration_limit_returns_the_best_point_and_says_so() -> None:
    start = _perturbed(TRUTH, ELEVEN, 0.3, seed=0)
    result = fit(start, _measurement(TRUTH, seed=1), ELEVEN, max_iterations=1)
    assert result.status == "max_iterations"
    assert result.iterations == 1
    assert result.chi_square_after < result.chi_square_before
    assert all(np.isfinite(e.value) for e in result.estimates.values())


def test_a_time_limit_returns_the_start_when_nothing_better_was_found() -> None:
    start = _perturbed(TRUTH, ELEVEN, 0.3, seed=0)
    result = fit(start, _measurement(TRUTH, seed=1), ELEVEN, time_limit_s=1e-9)
    assert result.status == "time_limit"
    assert result.chi_square_after == pytest.approx(result.chi_square_before, rel=1e-14)
    assert result.model.parameter_values() == start.parameter_values()


def _actuator_lead() -> tuple[LateralModel, FrequencyMeasurement]:
    """A model with an actuator lag, and exact data from an actuator that leads (tau = -0.02 s,
    outside the physical bounds [0, 1] s)."""
    model = LateralModel(NAVION, (CATALOG["actuator_lag"]({"tau": 0.05}),))
    response = model.response(1j * OMEGA, {"actuator_lag.tau": -0.02})
    channels = {
        c: ChannelMeasurement(response=response[k, 0], coherence=np.full(OMEGA.size, 0.95))
        for k, c in enumerate(STATES)
    }
    return model, FrequencyMeasurement(OMEGA, channels, averages=20)


def test_effect_parameters_stay_inside_their_bounds() -> None:
    model, measurement = _actuator_lead()
    result = fit(model, measurement, ["actuator_lag.tau", "Cl_da", "Cn_da"])
    assert result.status == "converged"
    assert 0.0 <= result.estimates["actuator_lag.tau"].value < 1e-12


def test_derivatives_stay_inside_the_wide_physical_box() -> None:
    """With every default parameter free the derivatives would run away to mimic the lead."""
    model, measurement = _actuator_lead()
    result = fit(model, measurement)
    assert result.estimates["actuator_lag.tau"].value >= 0.0
    assert all(
        abs(e.value) <= DERIVATIVE_BOUND for n, e in result.estimates.items() if "." not in n
    )


def test_aliased_parameters_get_no_standard_error() -> None:
    """In the steady model only ``Cy_beta_v (1 - dsigma_dbeta)`` enters: exactly aliased."""
    result = fit(TRUTH, _measurement(TRUTH, seed=3), ["Cl_p", "Cy_beta_v", "dsigma_dbeta"])
    assert result.estimates["Cy_beta_v"].std is None
    assert result.estimates["dsigma_dbeta"].std is None
    assert result.estimates["Cl_p"].std is not None
    assert np.isnan(result.correlation[1, 2]) and result.correlation[0, 0] == pytest.approx(1.0)


def test_default_free_set_is_the_identifiable_derivatives_and_every_effect_parameter() -> None:
    model = LateralModel(NAVION, (CATALOG["unsteady_sidewash"](),))
    assert default_free(model) == (
        *DEFAULT_FREE_DERIVATIVES,
        "unsteady_sidewash.F",
        "unsteady_sidewash.G",
        "unsteady_sidewash.H",
    )
    assert "Cy_beta_v" not in default_free(TRUTH) and "dsigma_dbeta" not in default_free(TRUTH)


@pytest.mark.parametrize(
    ("free", "priors", "field", "match"),
    [
        (["Cn_r", "Cn_x"], {}, "free.1", "unknown parameter 'Cn_x'"),
        (["unsteady_sidewash.F"], {}, "free.0", "add the effect 'unsteady_sidewash'"),
        (["Cn_r", "Cn_r"], {}, "free.1", "listed twice"),
        (["Cn_r"], {"Cl_p": Prior(-0.5, 0.1)}, "priors.Cl_p", "not free"),
        (["Cn_r"], {"Cn_q": Prior(-0.5, 0.1)}, "priors.Cn_q", "unknown parameter"),
        (["Cn_r"], {"Cn_r": Prior(-0.1, 0.0)}, "priors.Cn_r.std", "must be finite and >="),
    ],
)
def test_bad_free_sets_and_priors_name_the_field(free, priors, field, match) -> None:
    with pytest.raises(ParameterError, match=match) as error:
        fit(TRUTH, _measurement(TRUTH, seed=0), free, priors)
    assert error.value.field == field


def test_a_fit_of_nothing_is_the_model_as_given_with_its_chi_square() -> None:
    """``free = ()``: nothing estimated; the chi-square is the weighted residuals' sum of squares
    of the model as given, computed here from the measurement's own numbers."""
    measurement = _measurement(TRUTH, seed=0)
    wrong = TRUTH.with_values({"Cn_r": TRUTH.parameter_values()["Cn_r"] * 1.2})

    result = fit(wrong, measurement, ())

    data = WeightedData.from_measurement(measurement)
    response = wrong.frequency_response(data.omega).reshape(10, -1)  # PAIRS, output-major
    expected = data.residuals(np.log(response[data.pairs]))
    assert result.estimates == {} and result.model == wrong
    assert result.chi_square_after == pytest.approx(float(expected @ expected), rel=1e-12)
    assert result.chi_square_after == pytest.approx(result.chi_square_before, rel=1e-14)
    assert result.degrees_of_freedom == data.size


def test_more_free_parameters_than_residuals_is_refused() -> None:
    measurement = noisy_frequency_response(TRUTH, OMEGA[:3], 0.9, 20, 0, channels=["p"])
    with pytest.raises(ParameterError, match="need more than 6 residuals") as error:
        fit(TRUTH, measurement, list(DEFAULT_FREE_DERIVATIVES[:6]))
    assert error.value.field == "free"


def test_the_default_derivatives_are_identifiable_and_the_held_tail_slope_is_not() -> None:
    """The reason for the default free set, checked: on the Navion's 4 x 100 points the ten
    default derivatives correlate at most 0.9; freeing Cy_beta_v as well correlates it with
    Cn_beta_wf beyond 0.999."""
    measurement = _measurement(TRUTH, seed=11)
    default = fit(TRUTH, measurement, list(DEFAULT_FREE_DERIVATIVES))
    off_diagonal = default.correlation - np.eye(len(DEFAULT_FREE_DERIVATIVES))
    assert np.max(np.abs(off_diagonal)) < 0.9
    eleven = fit(TRUTH, measurement, ELEVEN)
    assert abs(eleven.correlation[ELEVEN.index("Cy_beta_v"), ELEVEN.index("Cn_beta_wf")]) > 0.999

"""The diagnosis finds hidden effects in synthetic data, names none when none is missing, and
says when an effect cannot be told from the free parameters."""

import numpy as np
import pytest
from scipy import stats

from app.identification.diagnose import compare_model, diagnose
from app.identification.fit import DEFAULT_FREE_DERIVATIVES, fit
from app.identification.signals import multisine
from app.identification.spectra import estimate_frequency_response
from app.identification.synthesize import noisy_frequency_response, noisy_time_histories
from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.model import LateralModel

OMEGA = np.logspace(np.log10(0.3), np.log10(30.0), 100)  # rad/s
MOMENT_DERIVATIVES = ("Cl_p", "Cl_r", "Cl_da", "Cn_p", "Cn_r", "Cn_da", "Cl_beta_wf", "Cn_beta_wf")


def perturbed(model: LateralModel, seed: int, low: float = 0.1, high: float = 0.3):
    """``model`` with each default-free derivative moved by 10-30 % of its value, either way."""
    rng = np.random.default_rng(seed)
    values = model.parameter_values()
    return model.with_values(
        {k: values[k] * (1 + rng.uniform(low, high) * rng.choice([-1, 1]))
         for k in DEFAULT_FREE_DERIVATIVES}
    )  # fmt: skip


def with_effect(name: str, **params: float) -> LateralModel:
    return LateralModel(NAVION, (CATALOG[name](params),))


def test_seed_case_names_an_unsteady_tail_effect_and_the_error_falls_at_every_step():
    truth = LateralModel(NAVION, tuple(CATALOG[n]() for n in SEED_UNSTEADY))
    data = noisy_frequency_response(truth, OMEGA, coherence=0.99, averages=50, seed=3)
    user = perturbed(LateralModel(NAVION), seed=3)

    diagnosis = diagnose(user, data)

    assert diagnosis.missing_effect in SEED_UNSTEADY
    best = diagnosis.ranking[0]
    assert best.effect == diagnosis.missing_effect and best.p_value < 1e-9
    J_baseline = compare_model(user, data).J
    J_fitted = diagnosis.baseline_comparison.J
    J_with_effect = best.comparison.J
    assert J_baseline > J_fitted > J_with_effect
    # The refit with the effect is within the noise: reduced chi-square ~ 1 (its standard
    # deviation is sqrt(2 / dof) ~ 0.07 for 400 residuals).
    assert abs(best.fit.reduced_chi_square_after - 1.0) < 0.25
    assert diagnosis.baseline.reduced_chi_square_after > 2.0


@pytest.mark.parametrize(
    "hidden, params, coherence",
    [
        ("time_delay", {"tau": 0.04}, 0.95),
        ("sideslip_vane_lag", {"tau": 0.05}, 0.95),
        ("wing_body_sideforce", {"Cy_beta_wf": -0.6}, 0.95),
        ("actuator_lag", {"tau": 0.08}, 0.99),
    ],
)
def test_hidden_effect_is_found(hidden, params, coherence):
    """Named from a model whose every default-free derivative is 10-30 % off; its size as the
    user's next step measures it, the effect added and the default derivatives free (the
    diagnosis's own size holds the derivatives its selection left at their given values, and
    names those whose signature the effect's matches, as the actuator lag's matches Cl_p's)."""
    truth = with_effect(hidden, **params)
    data = noisy_frequency_response(truth, OMEGA, coherence=coherence, averages=30, seed=7)
    user = perturbed(LateralModel(NAVION), seed=7)
    diagnosis = diagnose(user, data)
    assert diagnosis.missing_effect == hidden, diagnosis.explanation
    named = diagnosis.ranking[0]
    assert all(n in named.explanation for n in named.held_aliases)
    refit = fit(LateralModel(user.aircraft, (CATALOG[hidden](),)), data)
    for name, value in params.items():
        estimate = refit.estimates[f"{hidden}.{name}"]
        assert abs(estimate.value - value) < 4 * estimate.std


def test_inertia_coupling_is_indistinguishable_while_moment_derivatives_are_free():
    truth = with_effect("inertia_coupling", dIxz=-150.0)
    data = noisy_frequency_response(truth, OMEGA, coherence=0.99, averages=50, seed=11)
    diagnosis = diagnose(
        LateralModel(NAVION), data, free=DEFAULT_FREE_DERIVATIVES, effects=["inertia_coupling"]
    )
    (candidate,) = diagnosis.ranking
    assert not candidate.identifiable
    assert set(candidate.aliases) <= set(MOMENT_DERIVATIVES) and candidate.aliases
    assert diagnosis.missing_effect is None
    assert "not identifiable" in candidate.explanation
    assert all(name in candidate.explanation for name in candidate.aliases)


def test_inertia_coupling_is_found_when_moment_derivatives_are_held_and_ixz_marked_unknown():
    truth = with_effect("inertia_coupling", dIxz=-150.0)
    data = noisy_frequency_response(truth, OMEGA, coherence=0.99, averages=50, seed=11)
    known = diagnose(LateralModel(NAVION), data, free=["Cy_p", "Cy_r"])
    assert "inertia_coupling" not in {c.effect for c in known.ranking}
    assert known.missing_effect != "inertia_coupling"
    assert known.not_tried["inertia_coupling"].startswith("Ixz is stated, so held")
    assert known.kind == "out_of_catalog" and "inertia_coupling (Ixz is stated" in known.explanation
    diagnosis = diagnose(LateralModel(NAVION), data, free=["Cy_p", "Cy_r"], unknown=["Ixz"])
    assert diagnosis.missing_effect == "inertia_coupling", diagnosis.explanation
    estimate = diagnosis.ranking[0].parameters["inertia_coupling.dIxz"]
    assert abs(estimate.value + 150.0) < 4 * estimate.std


def test_an_unknown_ixz_whose_correction_is_not_requested_is_named_before_any_proposal():
    truth = with_effect("inertia_coupling", dIxz=-150.0)
    data = noisy_frequency_response(truth, OMEGA, coherence=0.99, averages=50, seed=11)
    diagnosis = diagnose(
        LateralModel(NAVION), data, free=["Cy_p", "Cy_r"], effects=["time_delay"], unknown=["Ixz"]
    )
    assert diagnosis.kind == "out_of_catalog"
    assert "inertia_coupling (not among the requested effects)" in diagnosis.explanation
    assert "Before any out-of-catalog correction, try inertia_coupling (Ixz)" in (
        diagnosis.findings[0].explanation
    )


@pytest.mark.slow
def test_null_case_names_no_effect_in_at_least_95_percent_of_40_trials():
    grid = np.logspace(np.log10(0.3), np.log10(30.0), 50)
    named = []
    for seed in range(40):
        truth = perturbed(LateralModel(NAVION), seed=100 + seed, low=0.0, high=0.15)
        data = noisy_frequency_response(truth, grid, coherence=0.95, averages=20, seed=seed)
        named.append(diagnose(LateralModel(NAVION), data).missing_effect)
    false_positives = [n for n in named if n is not None]
    assert len(false_positives) <= 2, false_positives


def test_fit_then_add_effect_reaches_the_noise_floor_from_time_limited_diagnosis():
    truth = with_effect("time_delay", tau=0.04)
    data = noisy_frequency_response(truth, OMEGA, coherence=0.95, averages=30, seed=5)
    diagnosis = diagnose(LateralModel(NAVION), data, time_limit_s=1e-9)
    assert diagnosis.status == "time_limit" and diagnosis.untried
    refit = fit(LateralModel(NAVION, (CATALOG["time_delay"](),)), data)
    assert abs(refit.reduced_chi_square_after - 1.0) < 0.25


@pytest.mark.slow
def test_null_case_on_time_histories_names_no_effect_in_at_least_95_percent_of_20_trials():
    """The same null case with the frequency response estimated from noisy time histories
    (4 periods of a multisine, estimated with the period given): the estimate's stated error
    must be honest, or the diagnosis raises false alarms."""
    u = multisine(0.02, (0.5, 20.0), 60.0, 50.0)  # rad; band rad/s; 60 s at 50 Hz
    noise = {"beta": 2e-3, "p": 1e-2, "r": 5e-3, "phi": 2e-3}  # rad, rad/s, rad/s, rad
    named = []
    for seed in range(20):
        truth = perturbed(LateralModel(NAVION), seed=100 + seed, low=0.0, high=0.15)
        records = noisy_time_histories(truth, u, 50.0, noise, seed=seed, records=4)
        data = estimate_frequency_response(records, band_rad_s=(0.5, 20.0), period_s=60.0)
        named.append(diagnose(LateralModel(NAVION), data).missing_effect)
    false_positives = [n for n in named if n is not None]
    assert len(false_positives) <= 1, false_positives


def test_a_sensor_lag_on_one_output_is_out_of_catalog_and_its_proposal_reaches_the_noise():
    """A 30 ms lag on the roll-rate sensor only (no catalog effect acts on p alone), aileron
    and rudder responses measured: the verdict is out_of_catalog, locates it in p, and the
    proposed custom_transfer, added and refitted, brings the reduced chi-square below its 99 %
    noise limit and within a chi-square(2) quantile of the fit of the true structure (the
    hidden lag as a custom_transfer with its tau known: this seed's noise is a low draw, 0.89
    for the true model, so a two-sided band about 1 would test the seed, not the proposal); the
    diagnosis after that names nothing."""
    from app.schemas.model import EffectSpec
    from tests.identification.test_misfit import RUDDER, TAU, hidden, measured

    data = hidden(measured(seed=21), "output:p", 1.0 / (TAU * 1j * OMEGA + 1.0))
    diagnosis = diagnose(LateralModel(RUDDER), data)
    assert diagnosis.kind == "out_of_catalog" and diagnosis.missing_effect is None
    (finding,) = [f for f in diagnosis.findings if f.kind == "out_of_catalog"]
    assert "p alone" in finding.explanation
    assert finding.proposal["settings"]["target"] == "output:p"
    proposed = LateralModel(RUDDER, (EffectSpec.model_validate(finding.proposal).to_effect(),))
    refit = fit(proposed, data)
    dof = refit.degrees_of_freedom
    assert refit.reduced_chi_square_after <= stats.chi2.isf(0.01, dof) / dof
    true_lag = CATALOG["custom_transfer"](
        {"k": 1.0}, target="output:p", numerator=[1.0], denominator=[TAU, 1.0]
    )
    truth = fit(LateralModel(RUDDER, (true_lag,)), data)
    assert refit.chi_square_after - truth.chi_square_after < stats.chi2.isf(0.01, 2)
    assert diagnose(refit.model, data).missing_effect is None


def test_a_candidate_that_makes_the_dutch_roll_real_is_explained_not_a_crash():
    """A refit may put a Dutch-roll root on the real axis (found by make bench: a hidden 0.08 s
    actuator lag, the unsteady sidewash refit's root at +0.0067 1/s), which the explanation once
    formatted as a frequency (a TypeError, a 500 in /v1/diagnose). The candidate here is a
    real diagnosis's, its Dutch roll with the effect replaced by such a root."""
    from dataclasses import replace

    from app.identification.verdict import size_words
    from app.physics.modes import Mode

    truth = LateralModel(NAVION, (CATALOG["actuator_lag"]({"tau": 0.08}),))
    data = noisy_frequency_response(truth, OMEGA, 0.95, 30, seed=4)
    result = diagnose(LateralModel(NAVION), data)
    candidate = next(
        c for c in result.ranking
        if c.dutch_roll_with is not None and CATALOG[c.effect].changes_dynamics
    )  # fmt: skip
    real = Mode("directional", complex(0.0067, 0.0), None, None, -1.0 / 0.0067)
    words = size_words(replace(candidate, dutch_roll_with=real))
    assert "not oscillatory (root 0.0067 1/s) with it" in words
    assert "rad/s, damping ratio" in words  # the Dutch roll without it, as before

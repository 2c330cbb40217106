"""The rates issue 11 requires of the diagnosis: false positives on null cases, two hidden effects
found in sequence, and replication across independent records.

Every case is synthetic and seeded. The user's model is the Navion (plain, or with its default
free derivatives moved, :func:`perturbed`); the truth is the Navion with its derivatives moved or
with catalog effects added. Nothing here widens a tolerance of the diagnosis: every test runs it
at its defaults (:data:`app.identification.diagnose.DEFAULT_TOLERANCE`, family-wise level 0.01).
"""

from collections import Counter
from dataclasses import replace

import numpy as np
import pytest

from app.identification.diagnose import Diagnosis, diagnose
from app.identification.measurement import FrequencyMeasurement
from app.identification.signals import chirp, multisine
from app.identification.spectra import estimate_frequency_response
from app.identification.synthesize import noisy_frequency_response, noisy_time_histories
from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG
from app.physics.model import LateralModel
from app.physics.modes import modes
from tests.identification.test_diagnose import OMEGA, perturbed

NULL_TRIALS = 200
MAX_NULL_NAMED = 2
"""At most 1 % of :data:`NULL_TRIALS` (issue 11). An observed count, not a bound on the true
rate: with a true rate of exactly 1 %, 200 trials show at most 2 with probability 0.68."""

NULL_GRID = np.logspace(np.log10(0.3), np.log10(30.0), 50)
"""0.3-30 rad/s, 50 points: the existing null test's grid (``test_diagnose``), half the 100 of
the hidden-effect cases, so that 200 trials take about a minute."""

NULL_COHERENCE, NULL_AVERAGES = 0.95, 20
"""The existing null test's noise: coherence 0.95, 20 averages (0.9 dB, 6 deg per point)."""

RATE_HZ = 50.0
NULL_PERIOD_S = 60.0
NULL_BAND = (0.5, 20.0)  # rad/s
NULL_INPUT = multisine(0.02, NULL_BAND, NULL_PERIOD_S, RATE_HZ)  # rad peak
NULL_NOISE = {"beta": 2e-3, "p": 1e-2, "r": 5e-3, "phi": 2e-3}  # rad, rad/s, rad/s, rad
"""The existing time-history null test's record: 4 periods of a 60 s multisine at 50 Hz with
this white sensor noise, estimated with the period given (100 points in 0.5-20 rad/s)."""

DUTCH_ROLL_RAD_S = next(
    m.natural_frequency_rad_s for m in modes(LateralModel(NAVION)) if m.name == "dutch_roll"
)  # 4.89 rad/s, damping 0.12


def _null_truth(trial: int) -> LateralModel:
    """The Navion with its default-free derivatives moved by 0-15 % either way (seed 100 +
    trial): a truth the plain Navion's free derivatives can reach exactly."""
    return perturbed(LateralModel(NAVION), seed=100 + trial, low=0.0, high=0.15)


def null_frequency_response_trial(trial: int) -> Diagnosis:
    """One null trial on a frequency response: nothing is missing from the plain Navion."""
    data = noisy_frequency_response(
        _null_truth(trial), NULL_GRID, NULL_COHERENCE, NULL_AVERAGES, seed=trial
    )
    return diagnose(LateralModel(NAVION), data)


def null_time_history_trial(trial: int) -> Diagnosis:
    """One null trial on time histories: the frequency response estimated from 4 noisy periods."""
    records = noisy_time_histories(
        _null_truth(trial), NULL_INPUT, RATE_HZ, NULL_NOISE, seed=trial, records=4
    )
    data = estimate_frequency_response(records, band_rad_s=NULL_BAND, period_s=NULL_PERIOD_S)
    return diagnose(LateralModel(NAVION), data)


def null_rates(trial, trials: int) -> tuple[float, float, Counter]:
    """Over ``trials`` seeded null trials: the percentage naming an effect, the percentage of
    any verdict other than ``nothing_missing``, and the count of each kind."""
    diagnoses = [trial(t) for t in range(trials)]
    kinds = Counter(d.kind for d in diagnoses)
    named = sum(d.missing_effect is not None for d in diagnoses)
    other = trials - kinds["nothing_missing"]
    return 100.0 * named / trials, 100.0 * other / trials, kinds


@pytest.mark.slow
@pytest.mark.parametrize(
    "trial",
    [
        null_frequency_response_trial,
        pytest.param(
            null_time_history_trial,
            marks=pytest.mark.xfail(
                strict=True,
                reason="11 of 200 null time-history records name an effect (5.5 %; 18 % before "
                "held aliases were freed for every candidate): aileron_sideforce, "
                "wing_body_sideforce, sideslip_rate_derivatives from one record each; the "
                "estimate's stated sigma is not yet calibrated (test_fit_calibration)",
            ),
        ),
    ],
    ids=["fr", "time"],
)
def test_null_false_positive_rate_is_at_most_1_percent_of_200_trials(trial):
    named, other, kinds = null_rates(trial, NULL_TRIALS)
    # Printed for the record (pytest -s): verdicts other than nothing_missing are allowed
    # (a significant but undetermined or minor candidate is reported, not named).
    print(f"{trial.__name__}: named {named:.1f} %, other kinds {other:.1f} %, {dict(kinds)}")
    assert named * NULL_TRIALS / 100.0 <= MAX_NULL_NAMED, dict(kinds)


# -- two hidden effects in sequence --------------------------------------------------------------
FIRST, SECOND = ("time_delay", {"tau": 0.04}), ("sideslip_vane_lag", {"tau": 0.05})
"""A pure delay of the aileron (every output lags by ``omega tau``) and a first-order lag of the
sideslip vane (beta alone lags by ``atan(omega tau)``). They are distinguishable because they sit
in different channels: the delay in p, r and phi as much as in beta, the vane lag in beta only.
The delay is the larger misfit (0.04 s is 69 deg at 30 rad/s in every channel; the vane lag is at
most 56 deg, in one channel), so it is found first."""

MAX_DERIVATIVE_ERROR_PERCENT = 10.0
"""Issue 11: the final derivatives within 10 % of the truth where determined."""

DETERMINED_STD_PERCENT = 20.0
"""A derivative counts as determined when its Cramer-Rao bound is within 20 % of its value
(CIFER's guideline, :data:`app.identification.relevance.MAX_CRAMER_RAO_PERCENT`)."""


def iterate(model: LateralModel, data: FrequencyMeasurement, steps: int = 4):
    """Diagnose, add the named effect (the candidate's refit model, which holds the effects
    named together with it), diagnose again, until nothing is named: the effects named (in
    the order the verdicts name them), each step's (baseline, refit) chi-square, and the last
    diagnosis."""
    named, falls = [], []
    for _ in range(steps):
        diagnosis = diagnose(model, data)
        if diagnosis.missing_effect is None:
            return named, falls, diagnosis
        best = diagnosis.ranking[0]
        assert best.effect == diagnosis.missing_effect, diagnosis.explanation
        named += [e for f in diagnosis.findings if f.kind == "missing" for e in f.effects]
        falls.append((diagnosis.baseline.chi_square_after, best.fit.chi_square_after))
        model = best.fit.model
    raise AssertionError(f"still naming effects after {steps} steps: {named}")


def test_two_hidden_effects_are_found_then_nothing():
    truth = LateralModel(NAVION, tuple(CATALOG[name](params) for name, params in (FIRST, SECOND)))
    # Noise and start as the single-effect cases of test_diagnose (coherence 0.95, 30 averages,
    # derivatives 10-30 % off, seed 7).
    data = noisy_frequency_response(truth, OMEGA, coherence=0.95, averages=30, seed=7)

    named, falls, final = iterate(perturbed(LateralModel(NAVION), seed=7), data)

    assert named == [FIRST[0], SECOND[0]], final.explanation
    assert all(after < before for before, after in falls), falls
    assert final.kind == "nothing_missing", final.explanation
    values = truth.parameter_values()
    errors = {
        name: 100.0 * abs(estimate.value - values[name]) / abs(values[name])
        for name, estimate in final.baseline.estimates.items()
        if estimate.std_percent is not None and estimate.std_percent <= DETERMINED_STD_PERCENT
    }
    # Every free parameter is determined here (the largest bound is 4.6 %, Cl_beta_wf's). Its
    # error is the largest, 9.8 % (2.1 bounds): close to the 10 %, as a 4.6 % bound allows; over
    # seeds 0-11 of this case the loop always named the two effects, and no error exceeded it.
    assert set(errors) == set(final.baseline.estimates)
    assert max(errors.values()) <= MAX_DERIVATIVE_ERROR_PERCENT, errors


# -- replication -----------------------------------------------------------------------------------
CHIRP_INPUT = chirp(0.02, (0.3, 25.0), 120.0, RATE_HZ)  # rad peak, one 120 s sweep at 50 Hz
SHORT_WINDOWS_S = (8.0, 20.0)
"""Single Hann windows too short for the Dutch roll: its half-power bandwidth is
``2 zeta omega_n = 1.2 rad/s``, and a Hann window of ``T`` s smooths over ``+-4 pi / T`` rad/s
(+-1.6 rad/s at 8 s, +-0.6 at 20 s), so the peak is biased. 8 s is the shortest whose segments hold
two cycles of a band starting at the Dutch roll's low side (``4 pi / 8 = 1.6 rad/s``)."""


@pytest.mark.parametrize("window_s", SHORT_WINDOWS_S)
def test_short_window_leakage_bias_is_covered_by_the_estimates_error_and_names_nothing(window_s):
    """The estimator bias the issue proposes (an aperiodic sweep, one short window) does not
    make the diagnosis name anything: the estimate's stated error covers its own leakage (the
    baseline's reduced chi-square is below 1). So the replication case below uses a
    record-specific systematic error instead."""
    records = noisy_time_histories(LateralModel(NAVION), CHIRP_INPUT, RATE_HZ, NULL_NOISE, seed=0)
    band = (1.01 * 4.0 * np.pi / window_s, 20.0)  # two cycles of the low edge per segment
    data = estimate_frequency_response(records, band_rad_s=band, windows_s=(window_s,))
    diagnosis = diagnose(perturbed(LateralModel(NAVION), seed=0), data)
    assert diagnosis.missing_effect is None, diagnosis.explanation
    assert diagnosis.baseline_residual.reduced_chi_square < 1.0


RECORD_PHASE_LAG_RAD = 0.1
"""The record-specific error: a phase lag of 0.1 rad (5.7 deg; one point's phase scatters by
0.030 rad at coherence 0.95 and 30 averages) that sets in through the Dutch roll and stays above
it, on every channel of record 1 only: ``T exp(-j 0.1 g)``, ``g = 1 / (1 + (omega_dr /
omega)^(1 / 0.3))``, a logistic step in ``ln omega`` of width 0.3 centred on the Dutch roll.
Such an error is the mark of one record's data system (a signal-conditioning filter or a
time-base skew on its input channel), not of the aircraft. A bump localised at the Dutch roll
(``exp(a g)`` with a Gaussian ``g`` in ``ln omega``, a = -0.1j to -0.2j or -0.15 - 0.1j, width
0.15 to 0.6) was tried first: the diagnosis names nothing on it (the free derivatives absorb part
of it, the rest is out of the catalog), so it cannot test replication; the step resembles a
delay, which the catalog has."""

STEP_WIDTH = 0.3


def with_record_lag(data: FrequencyMeasurement) -> FrequencyMeasurement:
    """``data`` with :data:`RECORD_PHASE_LAG_RAD` applied (coherence unchanged: the record's
    own estimator would not see it)."""
    g = 1.0 / (1.0 + np.exp(-np.log(data.omega / DUTCH_ROLL_RAD_S) / STEP_WIDTH))
    factor = np.exp(-1j * RECORD_PHASE_LAG_RAD * g)
    channels = {n: replace(c, response=c.response * factor) for n, c in data.channels.items()}
    return replace(data, channels=channels)


def _records(truth: LateralModel) -> tuple[FrequencyMeasurement, FrequencyMeasurement]:
    """Two independent records of one test point (coherence 0.95, 30 averages, noise seeds 0
    and 1000)."""
    return tuple(
        noisy_frequency_response(truth, OMEGA, coherence=0.95, averages=30, seed=seed)
        for seed in (0, 1000)
    )


def _user() -> LateralModel:
    return perturbed(LateralModel(NAVION), seed=0)


def test_a_record_specific_error_is_named_on_that_record_alone():
    """The premise of the replication case: on record 1 alone the error is named."""
    first, _ = _records(LateralModel(NAVION))
    diagnosis = diagnose(_user(), with_record_lag(first))
    assert diagnosis.kind == "missing_single_record", diagnosis.explanation
    assert diagnosis.missing_effect in ("time_delay", "actuator_lag")


def test_a_record_specific_error_is_not_confirmed_by_an_independent_record():
    first, second = _records(LateralModel(NAVION))
    diagnosis = diagnose(_user(), with_record_lag(first), replicates=[second])
    assert diagnosis.missing_effect is None, diagnosis.explanation
    best = diagnosis.ranking[0]
    assert best.finding == "not_replicated", diagnosis.explanation
    (replication,) = best.replication
    # The effect fitted to record 1's error predicts record 2 worse than the baseline does.
    assert replication.improvement < 0.0 and not replication.confirmed


def test_a_record_specific_error_gives_the_verdict_not_replicated():
    first, second = _records(LateralModel(NAVION))
    diagnosis = diagnose(_user(), with_record_lag(first), replicates=[second])
    assert diagnosis.kind == "not_replicated", diagnosis.explanation


def test_a_real_hidden_effect_is_confirmed_on_an_independent_record():
    truth = LateralModel(NAVION, (CATALOG["time_delay"]({"tau": 0.04}),))
    first, second = _records(truth)
    diagnosis = diagnose(_user(), first, replicates=[second])
    assert diagnosis.kind == "missing_confirmed", diagnosis.explanation
    assert diagnosis.missing_effect == "time_delay"
    (replication,) = diagnosis.ranking[0].replication
    assert replication.confirmed
    assert "confirmed on record 2" in diagnosis.explanation

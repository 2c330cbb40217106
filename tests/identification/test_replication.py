"""Replication with power: a replicate that could not have shown the effect is inconclusive,
not evidence against it; one that could, and does not, is; the power is what a simulation of
the test gives; a copy of record 1, or a slice of it, is not a replicate."""

from dataclasses import replace

import numpy as np
import pytest
from scipy import stats

from app.identification.diagnose import diagnose
from app.identification.independence import copied_run, same_response
from app.identification.measurement import FrequencyMeasurement, TimeRecord
from app.identification.replication import POWER, effect_size, replicate, replication_power
from app.identification.residuals import WeightedData
from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG
from app.physics.model import LateralModel
from tests.identification.test_diagnose import perturbed

OMEGA = np.logspace(np.log10(0.3), np.log10(30.0), 100)  # rad/s
TURBULENT_OMEGA = np.logspace(np.log10(0.3), np.log10(10.0), 60)
"""A turbulent flight's band: the gusts drown the response above 10 rad/s."""
TURBULENT = {"coherence": 0.6, "averages": 1}
"""Its estimate: coherence 0.6 (the usable limit) from one average, a random error of 0.58
(5 dB, 33 deg) per point against 0.030 of the good records (coherence 0.95, 30 averages)."""
DELAY_S = 0.01
"""The hidden effect: a 10 ms delay (17 deg of phase at 30 rad/s, 6 deg at 10)."""
SKEW_S = 0.01
"""The record-specific error: a 10 ms time skew of record 1's data system, on every channel."""

PLAIN = LateralModel(NAVION)
DELAYED = LateralModel(NAVION, (CATALOG["time_delay"]({"tau": DELAY_S}),))


def good(truth: LateralModel, seed: int) -> FrequencyMeasurement:
    return noisy_frequency_response(truth, OMEGA, coherence=0.95, averages=30, seed=seed)


def turbulent(truth: LateralModel, seed: int) -> FrequencyMeasurement:
    return noisy_frequency_response(truth, TURBULENT_OMEGA, seed=seed, **TURBULENT)


def skewed(data: FrequencyMeasurement) -> FrequencyMeasurement:
    """``data`` with record 1's time skew: ``T exp(-j omega SKEW_S)`` (coherence unchanged)."""
    factor = np.exp(-1j * data.omega * SKEW_S)
    channels = {n: replace(c, response=c.response * factor) for n, c in data.channels.items()}
    return replace(data, channels=channels)


USER = perturbed(PLAIN, seed=0)


# -- the verdicts, through the diagnosis ----------------------------------------------------------
def test_a_turbulent_replicate_of_a_real_effect_is_inconclusive_and_not_counted():
    """The reported failure: a turbulent flight of the test point, on which the baseline is
    within the noise, could not show the delay; it was counted as not replicated."""
    replicate_data = turbulent(DELAYED, seed=1000)
    diagnosis = diagnose(USER, good(DELAYED, seed=0), replicates=[replicate_data])
    best = diagnosis.ranking[0]
    (replication,) = best.replication
    assert replication.verdict == "inconclusive" and not replication.confirmed
    # lambda 0.71: the delay changes the turbulent record's chi-square by less than one point's
    # worth of noise; the test would confirm it 4 % of the time.
    assert replication.expected_improvement < 2.0 and replication.power < 0.1
    assert best.finding == "missing", diagnosis.explanation
    assert diagnosis.missing_effect == "time_delay"
    assert diagnosis.kind == "missing_single_record", diagnosis.explanation
    assert "inconclusive on record 2 (the effect would change its chi-square by " in (
        best.explanation
    )
    assert f"power {replication.power:.2f} to show it)" in best.explanation


def test_a_replicate_of_ample_power_confirms_a_real_effect():
    diagnosis = diagnose(USER, good(DELAYED, seed=0), replicates=[good(DELAYED, seed=1000)])
    (replication,) = diagnosis.ranking[0].replication
    assert replication.verdict == "confirmed" and replication.confirmed
    assert replication.power > 0.999
    # the improvement is the expected one, to within its standard deviation 2 sqrt(lambda)
    lam = replication.expected_improvement
    assert abs(replication.improvement - lam) < 3.0 * 2.0 * np.sqrt(lam)
    assert diagnosis.kind == "missing_confirmed", diagnosis.explanation
    assert "confirmed on record 2" in diagnosis.explanation


def test_an_artefact_of_record_1_is_not_confirmed_by_a_replicate_that_could_show_it():
    first = skewed(good(PLAIN, seed=0))
    diagnosis = diagnose(USER, first, replicates=[good(PLAIN, seed=1000)])
    best = diagnosis.ranking[0]
    assert best.effect == "time_delay"
    (replication,) = best.replication
    assert replication.verdict == "not_confirmed" and replication.power >= POWER
    # predicted worse by about as much as a real effect would have predicted it better
    assert replication.improvement < -0.5 * replication.expected_improvement < 0.0
    assert best.finding == "not_replicated"
    assert diagnosis.kind == "not_replicated" and diagnosis.missing_effect is None
    assert "NOT confirmed on record 2" in diagnosis.explanation
    assert "power 1.00 to show it" in diagnosis.explanation


def test_an_artefact_of_record_1_and_a_turbulent_replicate_stay_a_single_record_finding():
    """A replicate that can tell nothing leaves record 1's finding as it was, alone."""
    first = skewed(good(PLAIN, seed=0))
    alone = diagnose(USER, first)
    diagnosis = diagnose(USER, first, replicates=[turbulent(PLAIN, seed=1000)])
    assert alone.kind == diagnosis.kind == "missing_single_record", diagnosis.explanation
    assert diagnosis.missing_effect == alone.missing_effect
    (replication,) = diagnosis.ranking[0].replication
    assert replication.verdict == "inconclusive"


# -- the power figure -----------------------------------------------------------------------------
MONTE_CARLO_TRIALS = 500
SMALL_DELAY_S = 0.0005
"""A delay whose lambda on a good record is about 11: power about 0.78, near the design power."""


def test_the_power_is_what_a_simulation_of_the_replication_test_gives():
    """Replicates simulated from the model with the effect (the effect real at its size): the
    share the test confirms against the stated power. The stated power is the noncentral
    chi-square's; the out-of-sample improvement is nearer N(lambda, 4 lambda), mean k lower,
    so the simulation confirms a little less often (0.76 against 0.78 over 2000 trials)."""
    effect = LateralModel(NAVION, (CATALOG["time_delay"]({"tau": SMALL_DELAY_S}),))
    results = [
        replicate(PLAIN, effect, 1, [WeightedData.from_measurement(good(effect, seed))])[0]
        for seed in range(MONTE_CARLO_TRIALS)
    ]
    lam = np.mean([r.expected_improvement for r in results])
    power = np.mean([r.power for r in results])
    confirmed = np.mean([r.confirmed for r in results])
    assert 9.0 < lam < 14.0 and 0.65 < power < 0.9
    standard_error = np.sqrt(power * (1.0 - power) / MONTE_CARLO_TRIALS)
    assert abs(confirmed - power) < 0.03 + 3.0 * standard_error, (confirmed, power)
    normal = stats.norm.sf((results[0].threshold - lam) / (2.0 * np.sqrt(lam)))
    assert abs(confirmed - normal) < 3.0 * standard_error, (confirmed, normal)
    # lambda is the mean improvement (the sd of the mean is 2 sqrt(lambda / trials) = 0.3)
    improvement = np.mean([r.improvement for r in results])
    assert abs(improvement - lam) < 3.0 * 2.0 * np.sqrt(lam / MONTE_CARLO_TRIALS)
    assert {r.verdict for r in results if not r.confirmed} <= {"inconclusive", "not_confirmed"}


def test_the_power_is_the_noncentral_chi_square_of_lambda():
    threshold = float(stats.chi2.isf(0.01, 1))
    assert replication_power(0.0, 1, threshold) == pytest.approx(0.01)
    # lambda 11.68 is the non-centrality of power 0.8 at the 1 % level, one parameter
    assert replication_power(11.68, 1, threshold) == pytest.approx(0.80, abs=0.005)
    effect = LateralModel(NAVION, (CATALOG["time_delay"]({"tau": SMALL_DELAY_S}),))
    data = WeightedData.from_measurement(good(effect, seed=0))
    (result,) = replicate(PLAIN, effect, 1, [data])
    # white noise within its distribution: scale 1 (kappa from the residual's correlation)
    assert result.expected_improvement <= effect_size(PLAIN, effect, data)
    assert result.power == pytest.approx(stats.ncx2.sf(threshold, 1, result.expected_improvement))


# -- independence ---------------------------------------------------------------------------------
def _record(seed: int, n: int = 1500) -> TimeRecord:
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.02
    u = 0.02 * np.sin(0.7 * t) * np.sin(0.05 * t)
    outputs = {"p": np.cumsum(u) * 0.02 + 1e-3 * rng.standard_normal(n),
               "r": 0.3 * u + 1e-3 * rng.standard_normal(n)}  # fmt: skip
    return TimeRecord(t, u, outputs)


def _slice(record: TimeRecord, start: int, stop: int, *, rebase: bool = False) -> TimeRecord:
    t = record.t[start:stop]
    outputs = {k: v[start:stop].copy() for k, v in record.outputs.items()}
    assert record.delta_a is not None
    return TimeRecord(t - t[0] if rebase else t, record.delta_a[start:stop].copy(), outputs)


def test_a_copy_or_a_slice_of_a_record_is_found_and_an_independent_record_is_not():
    first = _record(0)
    assert copied_run(first, first) == 0
    assert copied_run(first, _slice(first, 300, 1100)) == 300
    assert copied_run(first, _slice(first, 300, 1100, rebase=True)) == 300
    assert copied_run(first, _record(1)) is None
    # one output a little off (beyond round-off): not a copy
    nudged = _slice(first, 300, 1100)
    nudged.outputs["r"][500] += 1e-4
    assert copied_run(first, nudged) is None
    # written out to 9 digits: still a copy
    printed = _slice(first, 0, 1500)
    printed = TimeRecord(printed.t, np.round(printed.delta_a, 9),
                         {k: np.round(v, 9) for k, v in printed.outputs.items()})  # fmt: skip
    assert copied_run(first, printed) == 0


def test_a_copy_or_a_slice_of_a_frequency_response_is_found_and_another_record_is_not():
    first = good(DELAYED, seed=0)
    assert same_response(first, first) == OMEGA.size
    grid_slice = replace(
        first,
        omega=first.omega[10:70:2],
        channels={
            n: replace(c, response=c.response[10:70:2], coherence=c.coherence[10:70:2])
            for n, c in first.channels.items()
        },
    )
    assert same_response(first, grid_slice) == 30
    assert same_response(first, good(DELAYED, seed=1)) == 0
    assert same_response(first, turbulent(DELAYED, seed=0)) == 0  # another grid

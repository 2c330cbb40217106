"""The diagnosis's rates and time of issue 11: false positives on null cases (frequency response
and time histories), the hidden-effect hit rate of the single-effect cases, and the time of a
full diagnosis of 2 inputs x 5 outputs with replication over two records.

The null trials are those of ``tests/identification/test_diagnosis_rates.py`` (fewer of them: the
test runs 200 of each); the hidden-effect cases are those of ``test_hidden_effect_is_found`` in
``tests/identification/test_diagnose.py``, over more seeds.
"""

from functools import partial

import numpy as np
from scipy import stats

from app.identification.diagnose import diagnose
from app.identification.fit import default_free_derivatives, fit
from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION, Aircraft
from app.physics.channels import PAIRS
from app.physics.effects import CATALOG
from app.physics.model import LateralModel
from harness.report import Row
from harness.timing import best_of
from tests.identification.test_diagnose import OMEGA, perturbed, with_effect
from tests.identification.test_diagnosis_rates import (
    null_frequency_response_trial,
    null_rates,
    null_time_history_trial,
)
from tests.reference import WHOLE_AIRFRAME

NULL_TRIALS = 20
"""Per null case (the test runs 200; 20 keeps this section near a minute)."""

HIT_SEEDS = 10
HIDDEN = (
    ("time_delay", {"tau": 0.04}, 0.95),
    ("sideslip_vane_lag", {"tau": 0.05}, 0.95),
    ("wing_body_sideforce", {"Cy_beta_wf": -0.6}, 0.95),
    ("actuator_lag", {"tau": 0.08}, 0.99),
)
"""The four single-effect cases of ``test_diagnose``: effect, parameters, coherence (30
averages)."""

DIAGNOSIS_GOAL_S = 1.0
REPEATS = 3
TWIN = Aircraft(**WHOLE_AIRFRAME)
TIMED_EFFECT = ("time_delay", {"tau": 0.04})


def null_rows() -> list[Row]:
    """Over 20 seeded null trials each (the test asserts on 200): the truth is the Navion with
    its default free derivatives moved by 0-15 % either way, the user's model the plain Navion.
    Frequency response: 50 points, 0.3-30 rad/s, coherence 0.95, 20 averages. Time histories: 4
    periods of a 60 s multisine at 50 Hz with white sensor noise, estimated with the period
    (100 points, 0.5-20 rad/s). The percentage of trials naming an effect (goal: at most 1 %,
    the diagnosis's family-wise level), and of any verdict other than ``nothing_missing`` (for
    information: a significant candidate reported as minor or not determined)."""
    rows = []
    for label, trial in (
        ("frequency response", null_frequency_response_trial),
        ("time histories", null_time_history_trial),
    ):
        named, other, _ = null_rates(trial, NULL_TRIALS)
        rows.append(Row(f"null, {label}: effect named", named, "%", "<= 1 %", named <= 1.0))
        rows.append(Row(f"null, {label}: verdict not nothing_missing", other, "%"))
    return rows


def hit_rows() -> list[Row]:
    """Over 10 seeds per case (noise seed = seed of the user's start), the percentage of
    diagnoses naming the hidden effect, for the four single-effect cases of ``test_diagnose``:
    truth the Navion with the effect, user's model the Navion with its default free derivatives
    10-30 % off; 100 points, 0.3-30 rad/s, 30 averages, coherence 0.95 (0.99 for the actuator
    lag)."""
    rows = []
    for name, params, coherence in HIDDEN:
        truth = with_effect(name, **params)
        hits = []
        for seed in range(HIT_SEEDS):
            data = noisy_frequency_response(truth, OMEGA, coherence, 30, seed=seed)
            hits.append(diagnose(perturbed(LateralModel(NAVION), seed), data).missing_effect)
        value = ", ".join(f"{k} = {v:g}" for k, v in params.items())
        rate = 100.0 * np.mean([h == name for h in hits])
        rows.append(Row(f"found: {name} {value}; coherence {coherence}", rate, "%"))
    return rows


SENSOR_SEEDS = 5
SENSOR_LAGS = ("output:p", "output:r", "output:beta")
"""A 30 ms lag on one sensor: ``p`` and ``r`` have no catalog effect of their own (out of the
catalog); ``beta``'s is the catalog's ``sideslip_vane_lag`` (in it)."""


def sensor_rows() -> list[Row]:
    """Over 5 seeds per channel: the Navion with rudder derivatives (``test_misfit``), aileron
    and rudder responses of beta, p, r, phi (8 pairs x 100 points, 0.3-30 rad/s, coherence
    0.95, 30 averages), with a hidden 30 ms first-order lag on one sensor. The percentage of
    diagnoses that describe it rightly (``out_of_catalog`` with the proposal on that channel for
    p and r; ``sideslip_vane_lag`` named for beta), and of those whose proposal, added and
    refitted, brings the reduced chi-square within its noise limit (99 % quantile)."""
    from app.schemas.model import EffectSpec
    from tests.identification.test_misfit import RUDDER, TAU, hidden, measured

    rows = []
    for channel in SENSOR_LAGS:
        right, reached = [], []
        for seed in range(SENSOR_SEEDS):
            data = hidden(measured(seed=100 + seed), channel, 1.0 / (TAU * 1j * OMEGA + 1.0))
            d = diagnose(LateralModel(RUDDER), data)
            if channel == "output:beta":
                right.append(d.missing_effect == "sideslip_vane_lag")
                reached.append(d.ranking[0].residual.within_noise)
                continue
            proposal = next((f.proposal for f in d.findings if f.kind == "out_of_catalog"), None)
            ok = proposal is not None and proposal["settings"]["target"] == channel
            right.append(d.kind == "out_of_catalog" and ok)
            if ok:
                effect = EffectSpec.model_validate(proposal).to_effect()
                refit = fit(LateralModel(RUDDER, (effect,)), data)
                limit = stats.chi2.isf(0.01, refit.degrees_of_freedom) / refit.degrees_of_freedom
                reached.append(refit.reduced_chi_square_after <= limit)
            else:
                reached.append(False)
        rows.append(Row(f"30 ms lag on {channel}: described rightly", 100 * np.mean(right), "%"))
        rows.append(
            Row(f"30 ms lag on {channel}: its fix within the noise", 100 * np.mean(reached), "%")
        )
    return rows


def timing_rows() -> list[Row]:
    """Best of 3 (``time.perf_counter``) of a full diagnosis (every applicable catalog effect,
    each a refit and its tests) of the whole-airframe light twin of ``tests/reference.py``, its
    default free derivatives (15 with both inputs and ay) 10-30 % off, against a time delay of
    0.04 s: all 10 pairs (2 inputs x 5 outputs) x 100 points, 0.3-30 rad/s, coherence 0.95, 30
    averages, with a second independent record as replicate. Baseline in the same run: one plain
    ``fit`` of the same start to the same record."""
    truth = LateralModel(TWIN, (CATALOG[TIMED_EFFECT[0]](TIMED_EFFECT[1]),))
    first, second = (
        noisy_frequency_response(truth, OMEGA, 0.95, 30, seed=seed, channels=PAIRS)
        for seed in (0, 1)
    )
    user = _twin_start(seed=0)
    diagnosis = diagnose(user, first, replicates=[second])
    seconds = best_of(partial(diagnose, user, first, replicates=[second]), REPEATS)
    fit_s = best_of(partial(fit, user, first), REPEATS)
    return [
        Row(f"diagnosis, {len(diagnosis.ranking)} candidates, 10 x 100 points, 2 records",
            seconds, "s", f"< {DIAGNOSIS_GOAL_S:g} s", seconds < DIAGNOSIS_GOAL_S),
        Row(f"diagnosis: named {diagnosis.missing_effect} ({diagnosis.kind})",
            float(diagnosis.missing_effect == TIMED_EFFECT[0]), ""),
        Row("baseline: one plain fit, same start and record", fit_s, "s"),
        Row("diagnosis / one fit", seconds / fit_s, "x"),
    ]  # fmt: skip


def _twin_start(seed: int) -> LateralModel:
    """The twin with each default free derivative of the 10 pairs moved by 10-30 %, either
    way."""
    rng = np.random.default_rng(seed)
    model = LateralModel(TWIN)
    values = model.parameter_values()
    return model.with_values(
        {k: values[k] * (1 + rng.uniform(0.1, 0.3) * rng.choice([-1, 1]))
         for k in default_free_derivatives(TWIN, PAIRS)}
    )  # fmt: skip

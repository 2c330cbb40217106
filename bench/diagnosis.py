"""The diagnosis's benchmark (issue 4): its time over the whole catalog, and how often it finds
each hidden effect, or wrongly names one, over seeded trials at two noise levels."""

from functools import partial

import numpy as np

from app.identification.diagnose import diagnose
from app.identification.fit import DEFAULT_FREE_DERIVATIVES
from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.model import LateralModel
from harness.report import Row
from harness.timing import best_of

OMEGA = np.logspace(np.log10(0.3), np.log10(30.0), 100)  # rad/s
DIAGNOSIS_GOAL_S = 3.0
TRIALS = 10
NOISE_LEVELS = ((0.95, 30), (0.8, 10))  # (coherence, averages)
SEED_CASE = "seed: unsteady_sidewash + unsteady_tail_sideforce"
HIDDEN = {
    SEED_CASE: tuple(CATALOG[n]() for n in SEED_UNSTEADY),
    "time_delay tau = 0.04 s": (CATALOG["time_delay"]({"tau": 0.04}),),
    "actuator_lag tau = 0.08 s": (CATALOG["actuator_lag"]({"tau": 0.08}),),
    "sideslip_vane_lag tau = 0.05 s": (CATALOG["sideslip_vane_lag"]({"tau": 0.05}),),
    "wing_body_sideforce -0.6": (CATALOG["wing_body_sideforce"]({"Cy_beta_wf": -0.6}),),
}
"""Truth effects; the user's model is the steady Navion with derivatives 10-30 % off."""


def timing_rows() -> list[Row]:
    """Best of 3 (``time.perf_counter``) of a full diagnosis over the catalog (9 candidates,
    each a refit with the ten default derivatives plus the effect's parameters) of the steady
    Navion, derivatives 10-30 % off, against the seed's unsteady model: 4 channels x 100
    frequencies, 0.3-30 rad/s, coherence 0.95, 30 averages."""
    truth = LateralModel(NAVION, HIDDEN[SEED_CASE])
    data = noisy_frequency_response(truth, OMEGA, 0.95, 30, seed=0)
    user = _user_model(seed=0)
    seconds = best_of(partial(diagnose, user, data), 3)
    return [Row("diagnosis, full catalog, 4 x 100 points", seconds, "s",
                f"< {DIAGNOSIS_GOAL_S:.0f} s", seconds < DIAGNOSIS_GOAL_S)]  # fmt: skip


def rate_rows() -> list[Row]:
    """Over 10 seeded trials per case (noise seed = trial; the user's model re-perturbed per
    trial), the percentage in which the verdict names the hidden effect (for the seed's case:
    either of its two tail effects), and, with no hidden effect (truth = the steady Navion
    with derivatives up to 15 % off), the percentage in which it names any (false positives;
    the diagnosis's family-wise level is 1 %). Grid as above; noise (coherence, averages)
    as stated."""
    rows = []
    for coherence, averages in NOISE_LEVELS:
        noise = f"coherence {coherence}, {averages} averages"
        for label, effects in HIDDEN.items():
            wanted = {e.name for e in effects}
            hits = [
                _named(LateralModel(NAVION, effects), _user_model(t), coherence, averages, t)
                in wanted
                for t in range(TRIALS)
            ]
            rows.append(Row(f"found: {label}; {noise}", 100.0 * np.mean(hits), "%"))
        false = [
            _named(_user_model(100 + t, 0.0, 0.15), LateralModel(NAVION), coherence, averages, t)
            is not None
            for t in range(TRIALS)
        ]
        rows.append(Row(f"false positives, nothing hidden; {noise}", 100.0 * np.mean(false), "%"))
    return rows


def _named(truth, user, coherence: float, averages: float, seed: int) -> str | None:
    data = noisy_frequency_response(truth, OMEGA, coherence, averages, seed=seed)
    return diagnose(user, data).missing_effect


def _user_model(seed: int, low: float = 0.1, high: float = 0.3) -> LateralModel:
    rng = np.random.default_rng(seed)
    values = LateralModel(NAVION).parameter_values()
    return LateralModel(NAVION).with_values(
        {k: values[k] * (1 + rng.uniform(low, high) * rng.choice([-1, 1]))
         for k in DEFAULT_FREE_DERIVATIVES}
    )  # fmt: skip

"""The leveller's gains identified from a synthetic closed-loop record of known gains."""

import numpy as np
import pytest
from scipy import signal

from app.identification.errors import MeasurementError
from app.identification.feedback import describe_fit, identify_feedback
from app.identification.measurement import TimeRecord
from app.physics.closed_loop import Feedback
from app.physics.model import LateralModel
from app.schemas.presets import T37
from tests.identification.leveller import LEVELLER, RATE, leveller_record

TRUTH = LateralModel(T37)
PILOT_NOISE = 2e-4
"""rad: the white driver of the aileron's measurement noise (the states are unaffected), 5 %
of the aileron's RMS on this sweep once coloured."""
CORRELATION_S = 0.1
"""s: the time constant of the aileron noise's first-order colouring (a surface sensor's
filter)."""


def test_gains_of_a_clean_leveller_record_are_exact():
    record = leveller_record(TRUTH, Feedback(k_beta=0.1, k_p=0.2, k_r=-0.3, k_phi=0.5))
    fit = identify_feedback([record], regressors=["beta", "p", "r", "phi"])
    for name, value in {"k_beta": 0.1, "k_p": 0.2, "k_r": -0.3, "k_phi": 0.5}.items():
        assert fit.feedback.gains[name] == pytest.approx(value, abs=1e-9)
    assert fit.r_squared == pytest.approx(1.0, abs=1e-12)


def test_gains_lie_within_their_stated_errors_over_seeds():
    """Aileron noise coloured by a first-order filter (time constant ``CORRELATION_S``), so that
    white-residual errors would be too small: over 100 seeds, z = (fitted - true) / std of
    k_phi has an RMS within the 99 % interval of a unit normal's over 100 draws,
    chi2(100)/100 in [0.70, 1.36] (square root [0.84, 1.17]). One gain only: the four gains'
    errors share each seed's noise and are strongly correlated. (With 0.5 s the stated std is
    14 % below the spread of 200 seeds: docs/estimation.md.)"""
    record = leveller_record(TRUTH, LEVELLER)
    alpha = np.exp(-1.0 / (CORRELATION_S * RATE))
    z, inflation = [], []
    for seed in range(100):
        white = np.random.default_rng(seed).standard_normal(record.t.size) * PILOT_NOISE
        coloured = signal.lfilter([1.0], [1.0, -alpha], white)  # an AR(1) sequence
        noisy = TimeRecord(record.t, record.delta_a + coloured, record.outputs,
                           delta_r=record.delta_r)  # fmt: skip
        fit = identify_feedback([noisy], regressors=["p", "phi"])
        z.append((fit.feedback.k_phi - LEVELLER.k_phi) / fit.std["k_phi"])
        inflation.append(fit.variance_inflation["k_phi"])
    rms = float(np.sqrt(np.mean(np.square(z))))
    assert 0.84 < rms < 1.17, rms
    assert min(inflation) > 2.0  # the white-residual bound would be overconfident


def test_the_statement_names_each_gain_and_the_fit():
    fit = identify_feedback([leveller_record(TRUTH)], regressors=["phi", "p"])
    words = describe_fit(fit, 1)
    assert "(0.2 +- " in words and "(0.5 +- " in words and "R^2 = 1.0000" in words
    assert fit.regressors == ("p", "phi")


def test_a_record_without_the_aileron_is_located():
    record = leveller_record(TRUTH)
    bare = TimeRecord(record.t, None, record.outputs, delta_r=record.delta_r)
    with pytest.raises(MeasurementError, match="no delta_a column") as caught:
        identify_feedback([record, bare])
    assert caught.value.field == "records.1.delta_a"


def test_an_unknown_or_missing_regressor_is_located():
    record = leveller_record(TRUTH)
    with pytest.raises(MeasurementError, match="unknown regressor") as caught:
        identify_feedback([record], regressors=["ay"])
    assert caught.value.field == "feedback"
    outputs = {k: v for k, v in record.outputs.items() if k != "r"}
    lacking = TimeRecord(record.t, record.delta_a, outputs, delta_r=record.delta_r)
    with pytest.raises(MeasurementError) as caught:
        identify_feedback([lacking], regressors=["r"])
    assert caught.value.field == "records.0.r"


def test_collinearity_is_the_variance_inflation_factor_of_each_regressor():
    """Against ``1 / (1 - R_j^2)`` of each state regressed on the others by numpy."""
    record = leveller_record(TRUTH)
    fit = identify_feedback([record], regressors=["beta", "p", "r", "phi"])
    X = np.stack([record.outputs[n] - record.outputs[n].mean() for n in fit.regressors], 1)
    for j, name in enumerate(fit.regressors):
        others = np.delete(X, j, axis=1)
        coef = np.linalg.lstsq(others, X[:, j], rcond=None)[0]
        r2 = 1.0 - np.sum((X[:, j] - others @ coef) ** 2) / np.sum(X[:, j] ** 2)
        assert fit.collinearity[f"k_{name}"] == pytest.approx(1.0 / (1.0 - r2), rel=1e-8)


def test_the_default_subset_leaves_out_states_that_move_with_the_others():
    """All four states of a rudder sweep move together (factors 600-1100 on this record);
    the default keeps a subset whose factors stay within 10, and the gains flown."""
    fit = identify_feedback([leveller_record(TRUTH)])
    assert fit.left_out and max(fit.collinearity.values()) <= 10.0
    assert set(fit.regressors) >= {"p", "phi"}
    assert fit.feedback.k_p == pytest.approx(0.2, abs=1e-9)
    assert fit.feedback.k_phi == pytest.approx(0.5, abs=1e-9)
    assert "left out" in describe_fit(fit, 1)

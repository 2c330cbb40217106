"""The closed loop's responses to the rudder, estimated from a leveller record made with the
service's simulator, against the model's loop closed in the frequency domain; the comparison
with a model closed by the identified or a stated feedback."""

import numpy as np
import pytest

from app.identification.closed_loop import estimate_closed_loop
from app.identification.compare import compare_model
from app.identification.errors import MeasurementError
from app.identification.measurement import TimeRecord
from app.identification.residuals import WeightedData
from app.identification.spectra import estimate_frequency_response
from app.physics.closed_loop import CLOSED_LOOP_OUTPUTS, Feedback, closed_loop_response
from app.physics.model import LateralModel
from app.schemas.presets import T37
from tests.identification.leveller import LEVELLER, leveller_record
from tests.identification.test_output_error import closed_loop_record

TRUTH = LateralModel(T37)
NOISE = {"beta": 0.0005, "p": 0.0005, "r": 0.0005, "phi": 0.0005, "ay": 0.05}
"""Sensor noise, the outputs' units: 1.5-5 % of each output's RMS on this sweep."""


@pytest.fixture(scope="module")
def record() -> TimeRecord:
    return leveller_record(TRUTH, LEVELLER, noise=NOISE, surface_noise=2e-5, seed=1)


def test_closed_loop_responses_lie_within_their_stated_errors(record):
    """Every pair, delta_a/delta_r among them, within its stated error of the truth's loop
    closed by the flown gains: standardized RMS at most 1 (the estimate's stated error is
    never overconfident, docs/estimation.md), no point beyond 4 sigma."""
    estimate = estimate_closed_loop([record], feedback=LEVELLER)
    assert set(estimate.channels) == {f"{o}/delta_r" for o in CLOSED_LOOP_OUTPUTS}
    truth = closed_loop_response(TRUTH, estimate.omega, LEVELLER)
    for name, channel in estimate.channels.items():
        reference = truth[CLOSED_LOOP_OUTPUTS.index(name.split("/")[0])]
        used = channel.coherence >= 0.6
        ratio = channel.response[used] / reference[used]
        z_db = 20 * np.log10(np.abs(ratio)) / channel.std_magnitude_db[used]
        z_deg = np.degrees(np.angle(ratio)) / channel.std_phase_deg[used]
        z = np.concatenate([z_db, z_deg])
        assert used.sum() > 50, name
        assert np.sqrt(np.mean(z**2)) < 1.0 and np.max(np.abs(z)) < 4.0, name


def test_the_model_closed_by_the_identified_feedback_matches(record):
    estimate = estimate_closed_loop([record])
    loop = estimate.estimation.closed_loop
    assert loop.source == "identified"
    assert loop.feedback.k_phi == pytest.approx(0.5, abs=3 * loop.fit.std["k_phi"])
    assert "R^2 = 1.0000" in loop.statement
    comparison = compare_model(TRUTH, estimate)
    assert comparison.J < 50 and not comparison.failing_bands


def test_a_wrong_stated_feedback_fails_where_it_matters(record):
    """Without the bank-angle gain the model's closed loop misses the low-frequency spiral
    and roll response: failing bands, J far above the acceptable 100."""
    estimate = estimate_closed_loop([record], feedback=Feedback(k_p=0.2))
    assert estimate.estimation.closed_loop.source == "stated"
    comparison = compare_model(TRUTH, estimate)
    assert comparison.J > 100 and comparison.failing_bands


def test_the_open_loop_estimate_refuses_a_leveller_record_and_points_here():
    """The output-error test's leveller record, which the open-loop estimate refuses (this
    module's record, 8 s longer at rest, keeps 5 separable points of 72 and is not)."""
    with pytest.raises(MeasurementError, match="conditioning 'closed_loop'"):
        estimate_frequency_response([closed_loop_record(1)])


def test_a_closed_loop_estimate_is_not_fitted_in_the_frequency_domain(record):
    with pytest.raises(MeasurementError, match="fit/time-domain") as caught:
        WeightedData.from_measurement(estimate_closed_loop([record]))
    assert caught.value.field == "conditioning"


def test_a_record_without_a_surface_is_located(record):
    bare = TimeRecord(record.t, None, record.outputs, delta_r=record.delta_r)
    with pytest.raises(MeasurementError) as caught:
        estimate_closed_loop([record, bare])
    assert caught.value.field == "records.1.delta_a"

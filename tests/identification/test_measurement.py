"""A measurement checks itself when it is built, so library callers get the checks that the
HTTP schemas rely on: the grid, the lengths and the values."""

import numpy as np
import pytest

from app.identification.errors import MeasurementError
from app.identification.measurement import ChannelMeasurement, FrequencyMeasurement

OMEGA = np.array([1.0, 2.0, 4.0])
ONES = np.ones(OMEGA.size)


def channel(**changed) -> ChannelMeasurement:
    return ChannelMeasurement(**{"response": ONES + 0.5j, "coherence": ONES, **changed})


@pytest.mark.parametrize(
    ("omega", "field", "match"),
    [
        ([1.0, 4.0, 2.0], "omega_rad_s.2", "must be strictly increasing: 4.0 precedes it"),
        ([1.0, 1.0, 2.0], "omega_rad_s.1", "must be strictly increasing"),
        ([-1.0, 2.0, 4.0], "omega_rad_s.0", "not finite and positive"),
        ([1.0, np.nan, 4.0], "omega_rad_s.1", "not finite and positive"),
    ],
)
def test_measurement_rejects_a_grid_that_is_not_increasing_positive_frequencies(
    omega, field, match
):
    with pytest.raises(MeasurementError, match=match) as caught:
        FrequencyMeasurement(np.array(omega), {"r": channel()})
    assert caught.value.field == field


def test_measurement_rejects_a_channel_of_another_length_than_the_grid():
    short = ChannelMeasurement(np.ones(2, dtype=complex), np.ones(2))
    with pytest.raises(MeasurementError, match="has 2 values, omega_rad_s has 3") as caught:
        FrequencyMeasurement(OMEGA, {"p": short})
    assert caught.value.field == "channels.p.response"


@pytest.mark.parametrize(
    ("changed", "field", "match"),
    [
        ({"coherence": np.ones(2)}, "coherence", "has 2 values, the response has 3"),
        ({"std_phase_deg": np.ones(4)}, "std_phase_deg", "has 4 values"),
        ({"response": np.array([1.0, 0.0, 1.0])}, "response.1", "no finite magnitude in dB"),
        ({"response": np.array([1.0, 1.0, np.inf])}, "response.2", "no finite magnitude"),
        ({"coherence": np.array([1.0, 1.2, 1.0])}, "coherence.1", r"1.2 is not in \[0, 1\]"),
        ({"std_magnitude_db": np.array([1.0, 1.0, 0.0])}, "std_magnitude_db.2", "positive"),
    ],
)
def test_channel_rejects_arrays_of_other_lengths_and_values_without_meaning(changed, field, match):
    with pytest.raises(MeasurementError, match=match) as caught:
        channel(**changed)
    assert caught.value.field == field


def test_measurement_errors_are_value_errors_for_plain_callers():
    with pytest.raises(ValueError):
        channel(coherence=-ONES)

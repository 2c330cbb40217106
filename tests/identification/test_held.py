"""Inputs a record lacks (app.identification.held): found per record, refused where the model
needs them unless held, stated when held."""

import numpy as np
import pytest

from app.identification.errors import MeasurementError
from app.identification.held import (
    check_held_names,
    check_recorded,
    held_statements,
    unrecorded_inputs,
)
from app.identification.measurement import TimeRecord
from app.identification.spectra import estimate_frequency_response

RATE_HZ = 50.0


def _record(seed: int, *, aileron: bool, rudder: bool) -> TimeRecord:
    """White inputs through a first-order roll (p' = -2 p + 10 da + dr), 60 s at 50 Hz."""
    rng = np.random.default_rng(seed)
    t = np.arange(3000) / RATE_HZ
    da = 0.02 * rng.standard_normal(t.size) if aileron else np.zeros(t.size)
    dr = 0.02 * rng.standard_normal(t.size) if rudder else np.zeros(t.size)
    p = np.zeros(t.size)
    for k in range(1, t.size):
        p[k] = p[k - 1] + (-2.0 * p[k - 1] + 10.0 * da[k - 1] + dr[k - 1]) / RATE_HZ
    return TimeRecord(t, da if aileron else None, {"p": p}, delta_r=dr if rudder else None)


RECORDS = [_record(1, aileron=True, rudder=False), _record(2, aileron=False, rudder=True)]


def test_unrecorded_inputs_lists_the_records_without_each_column():
    both = _record(3, aileron=True, rudder=True)

    assert unrecorded_inputs([*RECORDS, both]) == {"delta_r": (0,), "delta_a": (1,)}
    assert unrecorded_inputs([both]) == {}


def test_a_controlled_input_not_held_is_refused_at_the_first_record_lacking_it():
    measured = estimate_frequency_response(RECORDS, band_rad_s=(1.0, 10.0), held=("delta_r",))

    with pytest.raises(MeasurementError, match="no delta_a column") as err:
        check_recorded(measured, ("delta_a", "delta_r"))
    assert err.value.field == "records.1.delta_a"
    check_recorded(measured, ("delta_r",))  # held: accepted


def test_held_naming_an_input_every_record_holds_is_refused_at_held():
    with pytest.raises(MeasurementError, match="every record has its column") as err:
        check_held_names(["delta_a"], {"delta_r": (0,)})
    assert err.value.field == "held"


def test_the_statements_say_which_records_and_whether_the_request_stated_it():
    measured = estimate_frequency_response(RECORDS, band_rad_s=(1.0, 10.0), held=("delta_a",))

    statements = held_statements(measured)

    assert statements["delta_a"].startswith("not recorded in record(s) 1: held at trim")
    assert "as the request states" in statements["delta_a"]
    assert "not stated (held)" in statements["delta_r"]

"""The diagnosis on JSBSim aircraft names nothing they lack (issue 11, "Tests that must exist").

The aircraft are the ``t6texan2`` and the ``T37`` (the two of ``test_jsbsim.py``, whose
importer models match JSBSim's linearisation within 0.1 dB and 0.5 deg), at a cruise and a
slow trim each; the helpers are :mod:`tests.importers.jsbsim_diagnosis`.

- Structure check: the importer's model against JSBSim's own linearisation of the trim
  (10 pairs x 100 points over 0.3-10 rad/s, noise-free, a stated 1 % standard deviation):
  the diagnosis names nothing.
- Clean records: on the composite estimate of a clean aileron and rudder chirp of each aircraft
  (cruise), starting from the coded coefficients, the loop "diagnose, add the named effect,
  refit" ends with no effect the aircraft lacks (a delay of at most 5 ms, JSBSim's
  sample-and-hold, is allowed), the last diagnosis names nothing, and the fit's chi-square
  falls at every step that adds an effect. Also on the clean aileron sweep alone, estimated
  with half-record Hann windows (a larger estimator bias: the issue's "clean aileron chirp").

The report ``python -m reports.jsbsim_diagnosis`` prints
what today's diagnosis says on each case.
"""

import pytest

pytest.importorskip("jsbsim")

from app.identification.diagnose import diagnose  # noqa: E402
from tests.importers.jsbsim_diagnosis import (  # noqa: E402
    CHIRP_TRIMS,
    MAX_DELAY_S,
    TRIMS,
    aileron_measurement,
    chirp_measurement,
    imported_model,
    iterate,
    lacking,
    linearisation_measurement,
    named_effects,
)


@pytest.mark.parametrize("trim", list(TRIMS))
def test_the_structure_check_names_nothing(trim):
    diagnosis = diagnose(imported_model(trim), linearisation_measurement(trim))
    assert diagnosis.missing_effect is None, diagnosis.explanation


def _assert_nothing_lacking(history) -> None:
    """The loop added no effect the aircraft lacks, ended, and the fit's chi-square (the
    history's chart) fell at every accepted step."""
    steps = [
        (s.effect, s.parameters, round(s.J, 3), round(s.reduced_chi_square, 3)) for s in history
    ]
    assert not lacking(history), (f"only a delay <= {MAX_DELAY_S} s is allowed", steps)
    assert history[-1].effect is None, steps  # the loop ended: the last diagnosis names nothing
    assert all(name == "time_delay" for name, _ in named_effects(history)), steps
    falls = [s.reduced_chi_square_after < s.reduced_chi_square for s in history if s.effect]
    assert all(falls), steps


@pytest.mark.parametrize("trim", CHIRP_TRIMS)
def test_the_loop_on_a_clean_chirp_adds_nothing_the_aircraft_lacks(trim):
    """The composite estimate of the clean aileron and rudder sweeps (10 pairs)."""
    _assert_nothing_lacking(iterate(imported_model(trim), chirp_measurement(trim), max_steps=4))


@pytest.mark.parametrize("trim", CHIRP_TRIMS)
def test_the_loop_on_a_half_record_hann_estimate_of_an_aileron_chirp_adds_nothing(trim):
    """The clean aileron sweep alone (5 pairs), estimated with 60 s Hann windows only: an
    estimate whose smoothing bias at the Dutch roll is larger than the composite's (up to
    1 dB / 7 deg at single points, ``test_jsbsim_flights.py``). The diagnosis before issue 11
    named ``sideslip_rate_derivatives`` on both aircraft here (p = 4e-4 and 3e-6), J rising
    when it was added on the t6texan2."""
    measurement = aileron_measurement(trim, windows_s=(60.0,))
    _assert_nothing_lacking(iterate(imported_model(trim), measurement, max_steps=4))

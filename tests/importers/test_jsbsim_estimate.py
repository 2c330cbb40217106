"""The composite estimate of JSBSim sweeps against JSBSim's own linearisation (issue 10).

Each trim flies a clean 120 s aileron sweep and a clean 120 s rudder sweep
(:mod:`tests.importers.jsbsim_flights`); the two records are estimated together (each pair from
the sweep of its input, conditioned on the other input), with the defaults, over 0.3-10 rad/s,
and compared with the frequency response of JSBSim's linearisation of the same trim on every
pair's points of coherence >= 0.9.

Measured (``.venv/bin/python -m pytest tests/importers/test_jsbsim_estimate.py``, RMS over
those points, magnitude dB / phase deg / standardized RMS of both):

- t6texan2 cruise: the flights end at rest. Every pair within 0.02-0.10 dB and 0.25-0.79 deg;
  standardized RMS 0.26-0.63.
- T37 cruise: its spiral (-0.003 1/s) leaves the bank angle drifting at the records' ends, and
  the rudder still moves at the end of its sweep. The aircraft's state has settled there all
  the same (``settled``: beta, p, r and phi keep close to a straight line), so each whole
  record, end-matched, is the composite's longest window: every pair within 0.04-0.08 dB and
  0.34-0.48 deg; standardized RMS 0.24-0.41. With Hann windows only (when only records at rest
  were transformed whole): 0.02-0.16 dB and 0.58-1.63 deg, its worst points at the Dutch roll
  (2.9 rad/s) and, from a long Hann window's bias, at 0.41 rad/s.

The stated standard deviations cover every difference (the issue asks for a standardized RMS of
at most 1.5), and the issue's accuracy goal, 0.15 dB and 1 deg RMS, is met on every pair of
both aircraft.
"""

import pytest

pytest.importorskip("jsbsim")

import numpy as np  # noqa: E402

from app.identification.end_matching import settled  # noqa: E402
from app.identification.measurement import TimeRecord  # noqa: E402
from app.identification.spectra import estimate_frequency_response  # noqa: E402
from tests.importers.jsbsim_flights import OUTPUTS  # noqa: E402
from tests.importers.jsbsim_reference import frequency_response  # noqa: E402
from tests.importers.test_jsbsim_flights import _fly  # noqa: E402

BAND = (0.3, 10.0)  # rad/s
MIN_COHERENCE = 0.9
GOAL_DB, GOAL_DEG = 0.15, 1.0  # the accuracy goal, RMS
COVERAGE = 1.5  # the bound on the standardized RMS of the differences
INPUTS = ("delta_a", "delta_r")


def _estimate(trim: str):
    """The composite estimate of the trim's aileron and rudder sweeps, and the reference."""
    records, reference = [], None
    for inputs in (("delta_a",), ("delta_r",)):
        flight = _fly(trim, inputs)
        reference = flight.reference
        outputs = {o: getattr(flight, o) for o in OUTPUTS}
        records.append(TimeRecord(flight.t, flight.delta_a, outputs, delta_r=flight.delta_r))
    return estimate_frequency_response(records, band_rad_s=BAND), reference


def _differences(trim: str) -> dict[str, tuple[float, float, float]]:
    """Per pair: RMS magnitude (dB) and phase (deg) differences from the linearisation, and
    their standardized RMS, over the points of coherence >= 0.9."""
    measurement, reference = _estimate(trim)
    H = frequency_response(reference.A, reference.B, reference.C, reference.D, measurement.omega)
    out = {}
    for name, channel in measurement.channels.items():
        output, _, input_name = name.partition("/")
        truth = H[OUTPUTS.index(output), INPUTS.index(input_name or "delta_a")]
        high = channel.coherence >= MIN_COHERENCE
        if high.sum() < 3:
            continue
        ratio = channel.response[high] / truth[high]
        db, deg = 20 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))
        z = np.concatenate([db / channel.std_magnitude_db[high], deg / channel.std_phase_deg[high]])
        out[name] = (
            float(np.sqrt(np.mean(db**2))),
            float(np.sqrt(np.mean(deg**2))),
            float(np.sqrt(np.mean(z**2))),
        )
    return out


@pytest.fixture(scope="module", params=["t6texan2-cruise", "T37-cruise"])
def differences(request):
    return _differences(request.param)


def test_every_pair_is_estimated_from_the_two_sweeps(differences):
    assert len(differences) == 10, sorted(differences)


def test_the_stated_standard_deviations_cover_the_differences(differences):
    for name, (_, _, standardized) in differences.items():
        assert standardized <= COVERAGE, (name, differences[name])


def test_every_pair_meets_the_accuracy_goal(differences):
    for name, (db, deg, _) in differences.items():
        assert db <= GOAL_DB and deg <= GOAL_DEG, (name, differences[name])


def test_the_state_settles_at_the_ends_of_every_sweep_though_not_every_output():
    """The T37's bank angle drifts at the records' ends and its lateral acceleration follows
    the rudder still moving at the end of its sweep: its records are not at rest, yet its state
    has settled (a slow drift), as the whole-record window asks."""
    for trim in ("t6texan2-cruise", "T37-cruise"):
        records = []
        for inputs in (("delta_a",), ("delta_r",)):
            flight = _fly(trim, inputs)
            outputs = {o: getattr(flight, o) for o in OUTPUTS}
            records.append(TimeRecord(flight.t, flight.delta_a, outputs, delta_r=flight.delta_r))
        assert settled(records), trim
    ends = np.abs(records[1].outputs["phi"][-10:])  # the T37's rudder sweep
    assert ends.min() > 0.1 * np.max(np.abs(records[1].outputs["phi"])), "phi rests"

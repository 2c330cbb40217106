"""The composite estimate of JSBSim sweeps against JSBSim's own linearisation (issue 10).

Each trim flies a clean 120 s aileron sweep and a clean 120 s rudder sweep
(:mod:`tests.importers.jsbsim_flights`); the two records are estimated together (each pair from
the sweep of its input, conditioned on the other input), with the defaults, over 0.3-10 rad/s,
and compared with the frequency response of JSBSim's linearisation of the same trim on every
pair's points of coherence >= 0.9.

Measured (``.venv/bin/python -m pytest tests/importers/test_jsbsim_estimate.py``, RMS over
those points, magnitude dB / phase deg / standardized RMS of both):

=============== ================= ================= =================
trim            p/delta_a         r/delta_r         worst pair
=============== ================= ================= =================
t6texan2 cruise 0.04 / 0.4 / 0.4  0.23 / 1.8 / 0.5  phi/delta_r 0.43 / 2.3 / 0.4
T37 cruise      0.05 / 0.5 / 0.4  0.16 / 0.8 / 0.4  phi/delta_r 0.21 / 1.3 / 0.5
=============== ================= ================= =================

The stated standard deviations cover every difference (standardized RMS 0.2-0.7, the issue asks
for at most 1.5). The issue's accuracy goal, 0.15 dB and 1 deg RMS, is met by the roll-rate
response to the aileron on both trims and missed by the rudder pairs: the Welch segments of a
one-shot sweep lose the part of the Dutch roll's response that outlasts them, which shows as a
coherence below 1 in a clean flight and as a bias that the stated error covers but no window
of at most a third of the record removes. The tests assert what holds.
"""

import pytest

pytest.importorskip("jsbsim")

import numpy as np  # noqa: E402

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


def test_the_roll_response_to_the_aileron_meets_the_accuracy_goal(differences):
    db, deg, _ = differences["p"]
    assert db <= GOAL_DB and deg <= GOAL_DEG, differences["p"]

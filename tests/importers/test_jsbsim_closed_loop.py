"""A JSBSim rudder sweep flown with a wings-leveller, estimated closed loop, against JSBSim's
own linearisation with its loop closed by the gains flown (python-control's ``feedback``), and
compared with the imported model closed by the identified feedback.

The flight: :func:`tests.importers.jsbsim_leveller_flights.leveller_flight`, the t6texan2 at
300 ft/s, 5000 ft, a 120 s rudder sweep 0.2-12 rad/s of 0.2 deg, ``delta_a = -0.5 phi - 0.2 p``
on the aileron, 100 Hz, 5 % white noise on each output (added to the record, not read by the
leveller) and on the surfaces.

Measured (``pytest tests/importers/test_jsbsim_closed_loop.py``): against the closed
linearisation every pair within 0.13-0.38 dB and 0.72-2.7 deg RMS, standardized RMS 0.59-0.68,
largest 2.6; identified ``k_p`` 0.1995 +- 0.0004, ``k_phi`` 0.499 +- 0.0004 (beta left out);
the imported model closed by them J = 1.89 with no failing band. (At 1 deg of rudder ``p`` and
``phi`` depart from the linearisation by 0.3 dB near the Dutch roll, standardized RMS 1.6: the
flight's nonlinearity, not the estimate's.)
"""

import pytest

pytest.importorskip("jsbsim")

import control  # noqa: E402
import numpy as np  # noqa: E402

from app.identification.closed_loop import estimate_closed_loop  # noqa: E402
from app.identification.compare import compare_model  # noqa: E402
from app.physics.closed_loop import CLOSED_LOOP_OUTPUTS, Feedback  # noqa: E402
from tests.importers.jsbsim_diagnosis import imported_model, reference  # noqa: E402
from tests.importers.jsbsim_leveller_flights import (  # noqa: E402
    LEVELLER,
    NOISE_FRACTION,
    TRIM,
    leveller_flight,
    record_of,
)

FLOWN = Feedback(k_phi=LEVELLER[0], k_p=LEVELLER[1])
ATTENUATION = 4 * NOISE_FRACTION**2
"""Largest relative error of a gain beyond its stated std: noise on a regressor the leveller
did not read biases its gain towards zero by about (noise / RMS)^2 (errors in variables,
0.25 % here), not in the stated std; four times that."""


@pytest.fixture(scope="module")
def estimate():
    return estimate_closed_loop([record_of(leveller_flight(0.2)[1])])


@pytest.mark.slow
def test_closed_loop_pairs_lie_within_their_errors_of_the_closed_linearisation(estimate):
    ref = reference(TRIM)
    gain = np.zeros((2, 5))
    gain[0] = FLOWN.row  # the aileron's row: delta_a = -K y
    loop = control.feedback(control.ss(ref.A, ref.B, ref.C, ref.D), gain, sign=-1)
    y = control.frequency_response(loop, estimate.omega).frdata[:, 1]
    truth = np.concatenate([y, (-FLOWN.row @ y)[None]])
    for name, channel in estimate.channels.items():
        used = channel.coherence >= 0.6
        ratio = channel.response[used] / truth[CLOSED_LOOP_OUTPUTS.index(name.split("/")[0])][used]
        z = np.concatenate([20 * np.log10(np.abs(ratio)) / channel.std_magnitude_db[used],
                            np.degrees(np.angle(ratio)) / channel.std_phase_deg[used]])  # fmt: skip
        assert used.sum() > 50, name
        assert np.sqrt(np.mean(z**2)) < 1.0 and np.max(np.abs(z)) < 4.0, name


@pytest.mark.slow
def test_the_identified_feedback_is_the_flown_one_and_closes_the_imported_model(estimate):
    loop = estimate.estimation.closed_loop
    assert "beta" in loop.fit.left_out
    for name in ("k_p", "k_phi"):
        flown = FLOWN.gains[name]
        error = abs(loop.feedback.gains[name] - flown)
        assert error < 3 * loop.fit.std[name] + ATTENUATION * flown, name
    comparison = compare_model(imported_model(TRIM), estimate)
    assert comparison.J < 50 and not comparison.failing_bands

"""The input design flown in JSBSim (issue 22, item 8): :func:`jsbsim_flights.fly_design` and
the claims of ``bench/input_design_flight.py``.

The slow tests fly the t6texan2 design and a chirp of the same duration and peak, open loop
and with a wings-leveller, and assert the two claims of the issue: the realised scatter of
each targeted derivative (200 fits to the one clean flight with new noise) within a factor
:data:`~bench.input_design_flight.RATIO_GOAL` of the predicted Cramer-Rao bound, and below the
chirp's. The sample standard deviation of 200 fits has a 5 % relative error, so the factor 1.5
is not met by chance; the measured ratios are 0.93-1.09 (``python -m bench``).
"""

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from bench.input_design_flight import (  # noqa: E402
    FREE,
    LEVELLER,
    RATIO_GOAL,
    RUDDER_FREE,
    SAMPLE_RATE_HZ,
    TRIM,
    flown,
    t6_design,
)
from tests.importers.jsbsim_diagnosis import TRIMS, _conditions  # noqa: E402
from tests.importers.jsbsim_flights import SurfaceHistory, fly_design  # noqa: E402


def test_periodic_interpolation_is_the_harmonic_itself():
    """A cosine at a harmonic of the record, sampled at 25 Hz, comes back on the 1000 Hz grid
    as the analytic cosine (the band-limited interpolant is exact below Nyquist)."""
    n, fs, k = 250, 25.0, 40
    omega = 2 * np.pi * fs * 17 / n  # rad/s, harmonic 17 of a 10 s record
    samples = 0.01 * np.cos(omega * np.arange(n) / fs + 0.3)
    history = SurfaceHistory.of({"delta_r": samples}, fs, "periodic")
    t = np.arange(n * k + 1) / (fs * k)
    fine = history(t)
    np.testing.assert_allclose(fine["delta_r"], 0.01 * np.cos(omega * t + 0.3), atol=1e-12)
    np.testing.assert_array_equal(fine["delta_a"], 0.0)
    assert history.inputs == ("delta_r",)


def test_surface_history_refuses_what_it_cannot_fly():
    with pytest.raises(ValueError, match="surfaces"):
        SurfaceHistory.of({"delta_e": np.zeros(4)}, 25.0, "periodic")
    with pytest.raises(ValueError, match="interpolation"):
        SurfaceHistory.of({"delta_a": np.zeros(4)}, 25.0, "hold")
    with pytest.raises(ValueError, match="equal lengths"):
        SurfaceHistory.of({"delta_a": np.zeros(4), "delta_r": np.zeros(5)}, 25.0, "linear")


def test_fly_design_records_the_designed_surfaces():
    """The recorded surface positions are the designed history at every sample: the FCS
    inverse map holds through the t6texan2 aileron's kink at the trim (0.34 / 0.255 rad per
    unit command below / above it), both signs of both surfaces being flown."""
    design = t6_design().design.inputs[:, :250]  # the first 10 s of the design, rad
    flight = fly_design(
        TRIMS[TRIM][0], {"delta_a": design[0], "delta_r": design[1]},
        sample_rate_hz=SAMPLE_RATE_HZ, **_conditions(TRIM),
    )  # fmt: skip
    assert flight.t.size == 251 and flight.t[-1] == pytest.approx(10.0)
    assert flight.inputs_flown == ("delta_a", "delta_r")
    for i, surface in enumerate(("delta_a", "delta_r")):
        np.testing.assert_allclose(getattr(flight, surface)[:-1], design[i], atol=1e-12)


def _claims(leveller, names):
    own = t6_design(("delta_r",), RUDDER_FREE) if leveller else t6_design()
    flights = {e: flown(e, leveller, names) for e in ("design", "chirp")}
    for label, f in flights.items():
        # open loop: the design's own bound; leveller: the bound of the surfaces that moved
        predicted = getattr(own, label).std if leveller is None else f.predicted
        for p in names:
            ratio = f.realised[p] / predicted[p]
            assert 1 / RATIO_GOAL <= ratio <= RATIO_GOAL, (label, p, ratio)
    for p in names:
        assert flights["design"].realised[p] < flights["chirp"].realised[p], p


@pytest.mark.slow
def test_design_flown_open_loop_meets_its_bounds_and_beats_the_chirp():
    _claims(None, FREE)


@pytest.mark.slow
def test_design_flown_with_a_leveller_meets_its_bounds_and_beats_the_chirp():
    _claims(LEVELLER, RUDDER_FREE)

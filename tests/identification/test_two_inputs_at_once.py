"""Both surfaces swept at once in one record (issue 22, item 2): the inputs' separability is
judged from a coherence with enough averages to mean something.

The record: 150 s at 50 Hz of the whole-airframe light twin (``tests/identification/flights.py``,
simulated by python-control), an aileron sweep from 0.1 up to 12 rad/s and a rudder sweep from
12 down to 0.1 rad/s flown at the same time, small white sensor noise. The sweeps cross at
``sqrt(0.1 * 12) = 1.1`` rad/s: there both pass the same frequency at the same moment, and no
segment or neighbouring line tells them apart; elsewhere they pass each frequency tens of
seconds apart, and Welch segments of 10 s see them nearly incoherent (scipy). The reference is
the sampled system's exact response (``control.frequency_response``).
"""

import numpy as np
import pytest
from scipy import signal

from app.identification.errors import MeasurementError
from app.identification.measurement import DB_PER_NEPER, TimeRecord
from app.identification.spectra import estimate_frequency_response
from tests.identification.flights import DT, OUTPUTS, RATE_HZ, simulate, truth

SWEEP_S = 140.0
QUIET_S = 5.0
TAPER_S = 6.0
AMPLITUDE = 0.02
"""Peak deflection of each sweep, rad."""
SENSOR_NOISE = np.array([4e-5, 1e-4, 1e-4, 1e-4, 3e-3])
"""White noise per output (rad, rad/s, rad/s, rad, ft/s^2): about a hundredth of each output's
standard deviation."""

COHERENT = 0.9
"""The points compared: coherence at least this (the issue's acceptance)."""
DB_LIMIT, DEG_LIMIT = 0.6, 4.0
"""Largest RMS error of a pair over its compared points (the issue's acceptance): measured
0.07-0.24 dB and 0.65-1.54 deg over the 9 pairs with 22-47 such points (phi/delta_r keeps
one, 0.85 dB and 3.1 deg off, within its stated 0.97 dB)."""
STANDARDIZED_LIMIT = 1.5
"""Largest standardized RMS of a pair (error over stated standard deviation): measured
0.28-0.88."""


def sweep(low: float, high: float) -> np.ndarray:
    """A logarithmic sweep from ``low`` to ``high`` rad/s over ``SWEEP_S``, cosine-tapered over
    ``TAPER_S`` at each end, with ``QUIET_S`` of trim before and after, rad."""
    t = np.arange(int(SWEEP_S * RATE_HZ)) * DT
    rate = np.log(high / low) / SWEEP_S
    taper = np.ones(t.size)
    m = int(TAPER_S * RATE_HZ)
    taper[:m] = 0.5 * (1.0 - np.cos(np.pi * np.arange(m) / m))
    taper[t.size - m :] = taper[:m][::-1]
    quiet = np.zeros(int(QUIET_S * RATE_HZ))
    swept = AMPLITUDE * taper * np.sin(low * (np.exp(rate * t) - 1.0) / rate)
    return np.concatenate([quiet, swept, quiet])


def record(delta_a: np.ndarray, delta_r: np.ndarray, seed: int) -> TimeRecord:
    rng = np.random.default_rng(seed)
    y = simulate(delta_a, delta_r) + SENSOR_NOISE[:, None] * rng.standard_normal((5, delta_a.size))
    t = np.arange(delta_a.size) * DT
    return TimeRecord(t, delta_a, dict(zip(OUTPUTS, y, strict=True)), delta_r)


@pytest.fixture(scope="module")
def crossing_sweeps() -> TimeRecord:
    return record(sweep(0.1, 12.0), sweep(12.0, 0.1), seed=1)


def test_the_crossing_sweeps_are_nearly_incoherent_in_welch_segments(crossing_sweeps):
    """The premise, from scipy: 10 s Welch segments see the two sweeps at a coherence of at
    most 0.3 over 0.3-10 rad/s (0.07 measured)."""
    u = crossing_sweeps.inputs
    f, coherence = signal.coherence(u["delta_a"], u["delta_r"], fs=RATE_HZ, nperseg=500)
    band = (2.0 * np.pi * f >= 0.3) & (2.0 * np.pi * f <= 10.0)
    assert coherence[band].max() < 0.3


def test_two_sweeps_flown_at_once_give_all_ten_pairs_within_their_stated_error(crossing_sweeps):
    """Before, the whole record (one transform, one line per point) showed an input coherence
        of exactly 1 at every point and vetoed every window: a 422, "too correlated at all but 0
        points". Now every pair is estimated; the points left out are near the crossing (0.4-2.2
    rad/s), and a few up to 3.6 rad/s that only the whole record's lines reach (one line each:
    too few to solve for two inputs)."""
    measurement = estimate_frequency_response([crossing_sweeps])

    names = [f"{o}{s}" for o in OUTPUTS for s in ("", "/delta_r")]
    assert sorted(measurement.channels) == sorted(names)
    left_out = measurement.estimation.inseparable_omega
    assert left_out.size and np.all((left_out > 0.3) & (left_out < 4.0)), left_out
    assert measurement.omega.size >= 2 * left_out.size
    assert np.all(measurement.estimation.input_coherence <= COHERENT)
    reference = truth(measurement.omega, names)
    for name, exact in zip(names, reference, strict=True):
        channel = measurement.channels[name]
        compared = channel.coherence >= COHERENT
        assert compared.any(), name
        error = np.log(channel.response[compared] / exact[compared])
        std = np.asarray(channel.std_magnitude_db)[compared] / DB_PER_NEPER
        standardized = np.concatenate([error.real / std, error.imag / std])
        assert np.sqrt(np.mean(standardized**2)) <= STANDARDIZED_LIMIT, name
        if compared.sum() >= 3:  # an RMS over fewer says nothing
            assert DB_PER_NEPER * np.sqrt(np.mean(error.real**2)) <= DB_LIMIT, name
            assert np.degrees(np.sqrt(np.mean(error.imag**2))) <= DEG_LIMIT, name


def test_a_rudder_that_follows_the_aileron_is_still_refused_with_what_the_record_gives():
    """``delta_r = 0.5 delta_a`` plus 1 % of independent noise (input coherence 0.9996): the
    refusal stands, and says which estimate the record gives and how to ask for it."""
    aileron = sweep(0.1, 12.0)
    rng = np.random.default_rng(2)
    rudder = 0.5 * aileron + 0.01 * 0.5 * np.std(aileron) * rng.standard_normal(aileron.size)
    following = record(aileron, rudder, seed=3)

    with pytest.raises(MeasurementError) as raised:
        estimate_frequency_response([following])

    assert raised.value.field == "records"
    message = str(raised.value)
    assert "too correlated" in message and "'single_input'" in message, message
    assert "each input moves alone" in message, message
    coordinated = estimate_frequency_response([following], conditioning="single_input")
    assert coordinated.estimation.conditioning == "single_input"
    assert np.all(coordinated.estimation.input_coherence > 0.99)

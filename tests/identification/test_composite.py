"""Composite windows against the single window that covers the band, on noisy chirps (issue 10).

The records are :mod:`tests.identification.flights` chirps (0.2-12 rad/s over 120 s, quiet
before and after, 50 Hz) of the whole-airframe twin through python-control, with 5 % output
noise; the error of an estimate is the RMS over its points and pairs of ``|ln(H / T)|`` (log
magnitude and phase together) against the exact response ``T`` of the same discrete system.

Measured over the 8 seeds (the error of the composite over that of the longest Hann window
alone, the only single window that serves the whole band, each on its own points): 0.46 to
0.61, median 0.57. The chirp's state settles at the record's ends (quiet before and after), so
the composite's first window is the whole record, end-matched, and its points are that
window's bins: 81 from 0.44 rad/s, against the Hann window's 44 from 0.59 rad/s. (On the
Hann window's points, before the whole record counted for a chirp that drifts at its end:
0.68 to 0.78, median 0.73.) What the composite wins is random error and the lowest octave.
"""

import numpy as np
import pytest

from app.identification.composite import _inseparable
from app.identification.spectra import estimate_frequency_response
from tests.identification import flights

BAND = (0.4, 10.0)  # rad/s
SEEDS = range(8)
MEDIAN_RATIO = 0.8
"""The stated margin: the composite's error, median over the seeds, at most 80 % of the single
window's (20 % less)."""


def log_error(measurement) -> float:
    """RMS over points and pairs of ``|ln(H / T)|``."""
    names = list(measurement.channels)
    truth = flights.truth(measurement.omega, names)
    errors = [np.log(measurement.channels[n].response / truth[i]) for i, n in enumerate(names)]
    return float(np.sqrt(np.mean(np.abs(np.concatenate(errors)) ** 2)))


@pytest.fixture(scope="module")
def ratios() -> list[float]:
    out = []
    for seed in SEEDS:
        record = flights.flight("chirp", seed, flights.NOISY)
        composite = estimate_frequency_response([record], band_rad_s=BAND)
        duration = record.t.size * (record.t[1] - record.t[0])  # s
        # the longest Hann window (the composite's first is the whole record, end-matched)
        longest = next(w for w in composite.estimation.windows_s if w < 0.99 * duration)
        single = estimate_frequency_response([record], band_rad_s=BAND, windows_s=[longest])
        assert composite.omega[0] <= single.omega[0] and composite.omega.size >= single.omega.size
        out.append(log_error(composite) / log_error(single))
    return out


def test_composite_windows_beat_the_single_window_by_the_stated_margin(ratios):
    assert np.median(ratios) <= MEDIAN_RATIO, ratios


def test_composite_windows_are_never_worse_than_the_single_window(ratios):
    assert max(ratios) < 1.0, ratios


def test_a_bin_between_the_veto_windows_lines_takes_the_verdict_of_either_side():
    """The veto window (half the record) holds lines in bins 10, 12 and 14 only, the inputs
    together (pooled coherence 0.98 of 25 averages) at 10 and 12, apart (0.5) at 14. Bins 11
    and 13 lie between its lines: each is left out when the inputs are together on either
    side, as 13 is beside 12; bins beyond its first and last lines are not its to judge.
    Before, only the bins it held were vetoed, and the whole record's bins between them were
    kept: two sweeps flown at once on the t6texan2 kept a point 61 deg off
    (``tests/importers/test_jsbsim_two_chirps.py``)."""
    held = np.array([10, 12, 14])
    separability = np.array([[0.98, 0.98, 0.5], [25.0, 25.0, 25.0]])
    bins = np.arange(8, 17)

    vetoed = _inseparable((held, separability), bins)

    expected = [False, False, True, True, True, True, False, False, False]
    np.testing.assert_array_equal(vetoed, expected)
    assert not _inseparable((held[:0], separability[:, :0]), bins).any()

"""The excited band (issue 22, item 4), against what the inputs are known to contain: a sweep's
instantaneous frequencies, a white input's flat spectrum."""

import numpy as np

from app.identification.excitation import excited_band
from app.identification.measurement import TimeRecord
from app.identification.segment_plans import TOP_OF_BAND
from app.identification.spectra import estimate_frequency_response
from tests.identification.flights import DT, OUTPUTS, RATE_HZ, simulate
from tests.identification.test_two_inputs_at_once import SENSOR_NOISE, TAPER_S, sweep

BIN = 10.0 ** (1.0 / 20.0)
"""One bin of the rule's auto-spectra (1/20 decade, 12 %)."""
SPREAD = 2.0 * np.pi / TAPER_S
"""The spread of a sweep's spectrum beyond its end frequencies, rad/s: the bandwidth of its
cosine taper (1.05 rad/s)."""


def reach(end: float) -> float:
    """Where a sweep ending at ``end`` rad/s may be found to excite up to, rad/s: its taper's
    spread and one bin beyond its end."""
    return (end + SPREAD) * BIN


def flown(delta_a: np.ndarray, delta_r: np.ndarray | None = None, seed: int = 0) -> TimeRecord:
    rng = np.random.default_rng(seed)
    held = np.zeros(delta_a.size) if delta_r is None else delta_r
    y = simulate(delta_a, held) + SENSOR_NOISE[:, None] * rng.standard_normal((5, delta_a.size))
    return TimeRecord(np.arange(delta_a.size) * DT, delta_a, dict(zip(OUTPUTS, y, strict=True)),
                      delta_r)  # fmt: skip


def test_a_sweep_excites_up_to_its_end_frequency_within_one_bin():
    u = sweep(0.1, 12.0)
    record = TimeRecord(np.arange(u.size) * DT, u, {"p": u})

    low, high = excited_band([record], ["delta_a"])

    assert 12.0 / BIN <= high <= reach(12.0), high
    assert low <= 0.1


def test_a_white_input_excites_up_to_nyquist():
    u = np.random.default_rng(1).standard_normal(7500)
    record = TimeRecord(np.arange(u.size) * DT, u, {"p": u})

    low, high = excited_band([record], ["delta_a"])

    assert high == np.pi * RATE_HZ
    assert low <= 2.0 * np.pi / 150.0 * 2.0  # the lowest bins hold no line


def test_the_default_band_ends_where_the_sweep_does_and_is_stated():
    """Before, a 12 rad/s sweep at 50 Hz had points up to 15.7 rad/s (lines above 1e-4 of the
    strongest in the taper's and the short windows' leakage, the band's top 62.8 rad/s)."""
    measurement = estimate_frequency_response([flown(sweep(0.1, 12.0))])

    estimation = measurement.estimation
    assert estimation.band[1] == estimation.excited_band[1] <= reach(12.0)
    assert measurement.omega.max() <= estimation.band[1]
    assert estimation.band[0] >= estimation.excited_band[0]


def test_a_given_band_is_used_and_the_excited_band_still_stated():
    measurement = estimate_frequency_response([flown(sweep(0.1, 12.0))], band_rad_s=(0.5, 20.0))

    assert measurement.estimation.band == (0.5, 20.0)
    assert measurement.estimation.excited_band[1] <= reach(12.0)
    assert 2.0 * np.pi * TOP_OF_BAND * RATE_HZ > 20.0


def test_the_excited_band_of_two_inputs_is_what_both_excite():
    record = flown(sweep(0.1, 12.0), sweep(0.5, 6.0), seed=2)

    low, high = excited_band([record], ["delta_a", "delta_r"])

    aileron, rudder = (excited_band([record], [name]) for name in ("delta_a", "delta_r"))
    assert (low, high) == (max(aileron[0], rudder[0]), min(aileron[1], rudder[1]))
    assert 6.0 / BIN <= high <= reach(6.0), high
    assert low < 0.5 < 6.0 < aileron[1]

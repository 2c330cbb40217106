"""An input's trim (app.identification.trim): the quiet stretch's mean is within its stated
standard error as often as a standard error promises, and a verification with it is closer to
the one with the true trim than one with the first sample."""

import numpy as np
import pytest

from app.identification.measurement import TimeRecord
from app.identification.trim import input_trim, input_trims
from app.identification.verification import verify
from app.physics.aircraft import NAVION
from app.physics.channels import OUTPUTS
from app.physics.model import LateralModel
from app.physics.simulation import simulate

DT = 0.02  # s
T = np.arange(0.0, 30.0, DT) + 100.0  # any start
TRIM = 0.011633  # rad
NOISE = 0.0005  # rad
QUIET_S = 5.0
SEEDS = 400


def three_two_one_one() -> np.ndarray:
    """A 3-2-1-1 of 0.03 rad from 5 s, deflection from trim, rad."""
    s = T - T[0] - QUIET_S
    return 0.03 * (((s >= 0) & (s < 1.5)) * 1.0 - ((s >= 1.5) & (s < 2.5))
                   + ((s >= 2.5) & (s < 3)) - ((s >= 3) & (s < 3.5)))  # fmt: skip


def noise(seed: int, rho: float = 0.0) -> np.ndarray:
    """Stationary AR(1) noise of standard deviation :data:`NOISE` and lag-one correlation
    ``rho`` (white for 0), rad."""
    e = np.random.default_rng(seed).standard_normal(T.size)
    n = np.empty_like(e)
    n[0] = e[0]
    for k in range(1, T.size):
        n[k] = rho * n[k - 1] + np.sqrt(1.0 - rho**2) * e[k]
    return NOISE * n


def z_scores(rho: float) -> np.ndarray:
    """(estimate - truth) / stated standard error, over :data:`SEEDS` noisy records."""
    z = []
    for seed in range(SEEDS):
        trim = input_trim(T, TRIM + three_two_one_one() + noise(seed, rho))
        assert trim.source == "quiet_stretch", trim.note
        assert trim.std_error is not None and trim.window_s is not None
        assert trim.window_s[1] < T[0] + QUIET_S  # never into the excitation
        z.append((trim.value - TRIM) / trim.std_error)
    return np.array(z)


def test_the_quiet_stretch_mean_is_within_two_standard_errors_95_percent_of_the_time():
    """White noise: binomial 95 % +- 3 sigma over 400 seeds is [0.917, 0.983]."""
    z = z_scores(0.0)

    assert 0.917 <= np.mean(np.abs(z) < 2.0) <= 0.983
    assert 0.9 < np.sqrt(np.mean(z**2)) < 1.1
    assert abs(np.mean(z)) < 3.0 / np.sqrt(SEEDS)  # unbiased


def test_correlated_noise_widens_the_standard_error_to_about_its_true_size():
    """AR(1) noise of lag-one correlation 0.8 (28 effective samples in 250): the white-noise
    s / sqrt(n) would be 3 times too small (about 50 % within 2 SE); corrected, the share is
    that of a t statistic with the correlation estimated (92.5 % measured)."""
    z = z_scores(0.8)

    assert np.mean(np.abs(z) < 2.0) > 0.88
    assert np.sqrt(np.mean(z**2)) < 1.2


def test_a_stated_trim_is_used_as_stated():
    trim = input_trim(T, TRIM + three_two_one_one() + noise(1), stated=0.0116)

    assert (trim.value, trim.source, trim.std_error) == (0.0116, "stated", None)


def test_a_noise_free_record_gives_the_trim_exactly_up_to_the_excitation():
    trim = input_trim(T, TRIM + three_two_one_one())

    assert trim.value == pytest.approx(TRIM, abs=1e-15)
    assert trim.std_error is not None and trim.std_error < 1e-15
    assert trim.window_s == pytest.approx((T[0], T[0] + QUIET_S - DT))


def test_a_held_input_is_quiet_throughout():
    trim = input_trim(T, TRIM + noise(2))

    assert trim.window_s == (T[0], T[-1])
    assert abs(trim.value - TRIM) < 3.0 * trim.std_error  # type: ignore[operator]


def test_without_a_quiet_stretch_the_record_mean_is_taken_and_said():
    s = T - T[0]
    sweep = 0.02 * np.sin(0.5 * s + 0.4 * s**2 / 2.0)  # under way from the first sample

    trim = input_trim(T, TRIM + sweep + noise(3))

    assert trim.source == "record_mean" and trim.std_error is None
    assert "no quiet stretch" in trim.note


def test_every_quiet_stretch_ends_where_the_first_input_moves():
    """A rudder chirp from 2 s and an aileron that follows it slowly (a leveller's response,
    0.3 noise standard deviations per second, inside the 5-sigma band for over a second): the
    aileron's own stretch runs into the manoeuvre; taken to the rudder's onset it does not, and
    over 200 seeds its error is within 2 stated standard errors in at least 90 % of them."""
    rate, noise, trim = 50.0, 1e-4, 0.01
    t = np.arange(0.0, 10.0, 1 / rate)
    moving = t >= 2.0
    inside, own_late = 0, 0
    for seed in range(200):
        rng = np.random.default_rng(seed)
        rudder = np.where(moving, 0.02 * np.sin(3.0 * (t - 2.0)), 0.0)
        rudder = rudder + noise * rng.standard_normal(t.size)
        aileron = trim + np.where(moving, 0.3 * noise * (t - 2.0), 0.0)
        aileron = aileron + noise * rng.standard_normal(t.size)
        found = input_trims(t, {"delta_a": aileron, "delta_r": rudder})["delta_a"]
        alone = input_trim(t, aileron)
        assert found.source == "quiet_stretch" and found.window_s[1] <= 2.0 + 1 / rate
        own_late += alone.window_s[1] > 2.2
        inside += abs(found.value - trim) < 2 * found.std_error
    assert own_late > 100  # the aileron alone looks quiet well past the rudder's onset
    assert inside >= 180


def test_verification_with_the_quiet_stretch_is_closer_to_the_true_trims_than_one_sample():
    """Noisy aileron (0.0005 rad) on the Navion's 3-2-1-1; the outputs exact plus 1 % noise:
    over 20 seeds, TIC of phi and Jrms with the estimated trim are nearer those with the
    true trim than with the first sample (as POST /v1/verify took it before)."""
    model = LateralModel(NAVION)
    y = simulate(model, DT, np.stack([three_two_one_one(), np.zeros(T.size)])).outputs
    errors: dict[str, list[float]] = {"quiet": [], "first": []}
    jrms: dict[str, list[float]] = {"quiet": [], "first": []}
    for seed in range(20):
        rng = np.random.default_rng(100 + seed)
        outputs = {o: y[i] + 0.01 * y[i].std() * rng.standard_normal(T.size)
                   for i, o in enumerate(OUTPUTS)}  # fmt: skip
        aileron = TRIM + three_two_one_one() + noise(seed)
        record = TimeRecord(T, aileron, outputs)
        true = verify(model, record, trim={"delta_a": TRIM})
        for name, trim in (("quiet", None), ("first", {"delta_a": float(aileron[0])})):
            found = verify(model, record, trim=trim)
            errors[name].append(abs(found.outputs["phi"].tic - true.outputs["phi"].tic))
            jrms[name].append(abs(found.jrms - true.jrms))

    assert np.mean(errors["quiet"]) < 0.2 * np.mean(errors["first"])
    assert np.mean(jrms["quiet"]) < 0.2 * np.mean(jrms["first"])

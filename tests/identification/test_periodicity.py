"""Period detection: repeated multisines found to the sample, with and without input noise and
in records that are not whole periods; one-shot inputs (a sweep, a 3-2-1-1, a doublet train,
white noise) not detected; and the period found turning a biased Welch estimate of a periodic
input into one whose truth has a reduced chi-square near 1."""

import numpy as np
import pytest

from app.identification import signals
from app.identification.measurement import TimeRecord
from app.identification.periodicity import MAX_RESIDUAL, detect_period
from app.identification.residuals import WeightedData
from app.identification.spectra import estimate_frequency_response
from app.identification.synthesize import noisy_time_histories, periodic_response
from app.physics.aircraft import NAVION
from app.physics.channels import OUTPUTS, STATES
from app.physics.model import LateralModel

RATE_HZ = 50.0
PERIOD_S = 30.0
PERIOD = int(PERIOD_S * RATE_HZ)
BAND = (0.5, 20.0)
NOISE = {"beta": 2e-3, "p": 1e-2, "r": 5e-3, "phi": 2e-3}
"""Output sensor noise, rad and rad/s (as in the estimation tests)."""


def record(delta_a: np.ndarray | None, delta_r: np.ndarray | None = None, seed: int = 0):
    """A record of the inputs at ``RATE_HZ`` with a white-noise output (never looked at)."""
    size = (delta_a if delta_a is not None else delta_r).size
    rng = np.random.default_rng(seed)
    t = np.arange(size) / RATE_HZ
    return TimeRecord(t, delta_a, {"p": rng.standard_normal(size)}, delta_r)


def repeated(u: np.ndarray, periods: float, noise: float = 0.0, seed: int = 0) -> np.ndarray:
    """``periods`` repetitions of ``u`` (a fraction ends the record part-way through a period),
    plus white noise of ``noise`` times the RMS of ``u``."""
    x = np.tile(u, int(np.ceil(periods)))[: int(round(periods * u.size))]
    return x + noise * np.std(u) * np.random.default_rng(seed).standard_normal(x.size)


def multisine(band=BAND, period_s=PERIOD_S) -> np.ndarray:
    return signals.multisine(0.02, band, period_s, RATE_HZ)


@pytest.mark.parametrize("periods", [3, 4])
@pytest.mark.parametrize("noise", [0.0, 0.05])
def test_a_repeated_multisine_gives_its_period_to_the_sample(periods, noise):
    found = detect_period([record(repeated(multisine(), periods, noise))])
    assert found is not None
    assert found.samples == PERIOD and found.period_s == pytest.approx(PERIOD_S)
    assert found.periods == periods and found.inputs == ("delta_a",)
    # the residual is what the input noise leaves: rho^2 / (1 + rho^2)
    assert found.residual == pytest.approx(noise**2 / (1 + noise**2), rel=0.1, abs=1e-12)


def test_a_record_that_ends_inside_a_period_still_gives_the_period():
    found = detect_period([record(repeated(multisine(), 3.5, noise=0.03))])
    assert found is not None and found.samples == PERIOD and found.periods == 3


def test_the_fundamental_is_found_and_not_a_multiple():
    # a short period in a long record: 2P, 3P... repeat as well, the first repeat is the period
    found = detect_period([record(repeated(multisine(band=(2.0, 20.0), period_s=5.0), 12, 0.05))])
    assert found is not None and found.samples == 250 and found.periods == 12


def test_input_noise_beyond_the_stated_level_is_not_a_repetition():
    # the threshold is the residual of 20 % input noise, e = 0.038: 15 % (e = 0.022) passes,
    # 30 % (e = 0.083) does not
    assert 0.15**2 / (1 + 0.15**2) < MAX_RESIDUAL < 0.3**2 / (1 + 0.3**2)
    assert detect_period([record(repeated(multisine(), 4, noise=0.15))]).samples == PERIOD
    assert detect_period([record(repeated(multisine(), 4, noise=0.3))]) is None


def test_both_inputs_periodic_with_one_period_give_it():
    aileron = repeated(multisine(), 4, noise=0.02, seed=1)
    rudder = repeated(multisine(band=(0.3, 10.0))[::-1].copy(), 4, noise=0.02, seed=2)
    found = detect_period([record(aileron, rudder)])
    assert found is not None and found.samples == PERIOD
    assert found.inputs == ("delta_a", "delta_r")


def test_every_input_that_moves_must_repeat():
    aileron = repeated(multisine(), 4)
    rudder = 0.01 * np.random.default_rng(3).standard_normal(aileron.size)  # moves, at random
    assert detect_period([record(aileron, rudder)]) is None
    held = 1e-5 * np.random.default_rng(3).standard_normal(aileron.size)  # sensor noise only
    assert detect_period([record(aileron, held)]).samples == PERIOD


def test_every_record_must_repeat_at_the_period():
    periodic = record(repeated(multisine(), 4))
    other = record(signals.chirp(0.02, BAND, 4 * PERIOD_S, RATE_HZ))
    assert detect_period([periodic, periodic]).periods == 8
    assert detect_period([periodic, other]) is None


def test_records_of_one_period_each_are_not_detected():
    # the synthesizer's records: equal inputs in every record do not show that the outputs are
    # in their steady state (the period must be given)
    records = noisy_time_histories(LateralModel(NAVION), multisine(), RATE_HZ, NOISE, 1, records=4)
    assert detect_period(records) is None


def steps(widths_s, signs, start_s: float, duration_s: float) -> np.ndarray:
    """Pulses of ``widths_s`` (s) and ``signs`` one after the other from ``start_s``, at rest
    elsewhere: 0.02 rad."""
    u = np.zeros(int(duration_s * RATE_HZ))
    i = int(start_s * RATE_HZ)
    for width, sign in zip(widths_s, signs, strict=True):
        k = int(width * RATE_HZ)
        u[i : i + k] = 0.02 * sign
        i += k
    return u


def doublet_train(duration_s: float) -> np.ndarray:
    """Doublets of 4, 2, 1, 0.5 and 0.25 s half-widths, 5 s of rest between them."""
    widths, signs, at = [], [], 5.0
    for width in (4.0, 2.0, 1.0, 0.5, 0.25):
        widths += [width, width, 5.0]
        signs += [1, -1, 0]
    return steps(widths, signs, at, duration_s)


@pytest.mark.parametrize("kind", ["chirp", "3211", "doublets", "white"])
@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_one_shot_inputs_are_not_detected(kind, noise):
    duration = 4 * PERIOD_S
    rng = np.random.default_rng(5)
    u = {
        "chirp": lambda: signals.chirp(0.02, BAND, duration, RATE_HZ),  # one sweep over it all
        "3211": lambda: steps([3, 2, 1, 1], [1, -1, 1, -1], 5.0, duration),
        "doublets": lambda: doublet_train(duration),
        "white": lambda: 0.02 * rng.standard_normal(int(duration * RATE_HZ)),
    }[kind]()
    u = u + noise * np.std(u) * rng.standard_normal(u.size)
    assert detect_period([record(u), record(u[::-1].copy())]) is None


@pytest.mark.parametrize("kind", ["random walk", "low-passed noise"])
def test_a_slowly_wandering_input_is_not_a_repetition(kind):
    # samples 16 apart are alike (residual below the threshold) inside the correlation's main
    # lobe; past it nothing repeats
    rng = np.random.default_rng(6)
    noise = rng.standard_normal(6400)
    u = (
        np.cumsum(noise[:6000])
        if kind == "random walk"
        else np.convolve(noise, np.hanning(400), "valid")[:6000]
    )
    assert detect_period([record(1e-3 * u)]) is None


def test_a_million_samples_are_searched():
    u = signals.multisine(1.0, (0.5, 200.0), 100.0, 1000.0)
    found = detect_period([record(repeated(u, 10, noise=0.03))])
    assert found is not None and found.samples == 100_000


# -- detected, then estimated --------------------------------------------------------------------
def chi_square(measurement, model: LateralModel) -> tuple[float, int]:
    """The truth's reduced chi-square as the fit weighs it, and its degrees of freedom."""
    truth = model.frequency_response(measurement.omega)[: len(STATES), 0]
    residuals = WeightedData.from_measurement(measurement).residuals(np.log(truth))
    return float(np.mean(residuals**2)), residuals.size


def steady_records(model: LateralModel, count: int = 4, periods: float = 3.5, seed: int = 7):
    """``count`` records of ``periods`` periods of the truth's periodic steady state under a
    multisine, the aileron with 2 % sensor noise, the states with ``NOISE``; each record's
    first half period carries a transient (a decaying offset), which no estimate looks at."""
    u = multisine()
    steady = periodic_response(model, u, RATE_HZ)
    size = int(round(periods * u.size))
    t = np.arange(size) / RATE_HZ
    transient = 0.05 * np.exp(-t / 2.0) * (t < PERIOD_S / 2)
    rng = np.random.default_rng(seed)
    records = []
    for _ in range(count):
        delta_a = repeated(u, periods, noise=0.02, seed=int(rng.integers(1 << 30)))
        outputs = {
            c: repeated(steady[OUTPUTS.index(c)], periods)
            + transient
            + NOISE[c] * rng.standard_normal(size)
            for c in STATES
        }
        records.append(TimeRecord(t, delta_a, outputs))
    return records


def test_the_detected_period_gives_the_exact_estimate_the_truth_fits():
    model = LateralModel(NAVION)
    records = steady_records(model)
    found = detect_period(records)
    assert found is not None and found.samples == PERIOD and found.periods == 12
    exact = estimate_frequency_response(records, band_rad_s=BAND, period_s=found.period_s)
    value, dof = chi_square(exact, model)
    assert abs(value - 1.0) < 4.0 * np.sqrt(2.0 / dof), (value, dof)
    detected = estimate_frequency_response(records, band_rad_s=BAND)  # told nothing
    assert detected.estimation.period_detected
    np.testing.assert_array_equal(detected.omega, exact.omega)

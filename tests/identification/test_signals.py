"""Input signals: spectra, peaks and sweeps checked against their definitions."""

import numpy as np
import pytest
from scipy import signal as scipy_signal

from app.identification import signals


def test_multisine_excites_exactly_the_harmonics_inside_the_band_with_equal_amplitudes():
    u = signals.multisine(0.05, (1.0, 6.0), 10.0, 20.0)
    spectrum = np.abs(np.fft.rfft(u))
    omega = 2 * np.pi * np.arange(spectrum.size) / 10.0
    inside = (omega >= 1.0) & (omega <= 6.0)
    assert u.size == 200
    np.testing.assert_allclose(spectrum[inside], spectrum[inside][0], rtol=1e-12)
    assert np.max(spectrum[~inside]) < 1e-12 * spectrum[inside][0]
    assert np.max(np.abs(u)) == pytest.approx(0.05, rel=1e-12)


def test_multisine_is_the_schroeder_sum_of_cosines():
    """Schroeder (1970): phi_k = -pi k (k - 1) / K, summed directly in time."""
    u = signals.multisine(1.0, (0.7, 5.0), 9.0, 10.0)
    t = np.arange(90) / 10.0
    harmonics = [h for h in range(1, 46) if 0.7 <= 2 * np.pi * h / 9.0 <= 5.0]
    K = len(harmonics)
    direct = sum(
        np.cos(2 * np.pi * h * t / 9.0 - np.pi * k * (k - 1) / K)
        for k, h in enumerate(harmonics, start=1)
    )
    np.testing.assert_allclose(u, direct / np.max(np.abs(direct)), atol=1e-12)


@pytest.mark.parametrize("sweep", ["linear", "logarithmic"])
def test_chirp_has_zero_mean_its_peak_and_its_energy_in_the_band(sweep):
    u = signals.chirp(0.03, (1.0, 10.0), 40.0, 50.0, sweep=sweep)
    power = np.abs(np.fft.rfft(u)) ** 2
    omega = 2 * np.pi * np.arange(power.size) / 40.0
    in_band = (omega >= 0.5) & (omega <= 15.0)  # a finite sweep spreads past its edges
    assert abs(u.mean()) < 1e-15
    assert np.max(np.abs(u)) == pytest.approx(0.03, rel=1e-12)
    assert power[in_band].sum() > 0.99 * power.sum()
    # the tapers make the periodic extension continuous: no jump from the last sample to the first
    assert abs(u[0] - u[-1]) < 0.01 * np.max(np.abs(np.diff(u)))


@pytest.mark.parametrize(("sweep", "omega_mid"), [("linear", 5.5), ("logarithmic", np.sqrt(10.0))])
def test_chirp_instantaneous_frequency_at_mid_record(sweep, omega_mid):
    """Hilbert-transform phase rate at t = T/2: the mean (linear) or geometric mean (log)."""
    u = signals.chirp(1.0, (1.0, 10.0), 60.0, 100.0, sweep=sweep)
    phase = np.unwrap(np.angle(scipy_signal.hilbert(u)))
    mid = u.size // 2
    rate = (phase[mid + 50] - phase[mid - 50]) / 1.0  # rad over 1 s
    assert rate == pytest.approx(omega_mid, rel=0.01)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"amplitude": -0.1}, "amplitude_rad"),
        ({"amplitude": float("nan")}, "amplitude_rad"),
        ({"band": (3.0, 2.0)}, "band_rad_s"),
        ({"band": (1.0, 70.0)}, "band_rad_s"),  # Nyquist of 20 Hz: 62.8 rad/s
        ({"band": (0.1, 5.0)}, "band_rad_s"),  # one cycle per 10 s record: 0.628 rad/s
        ({"duration": 0.5}, "duration_s"),
        ({"sample_rate": 0.0}, "sample_rate_hz"),
    ],
)
@pytest.mark.parametrize("make", [signals.multisine, signals.chirp])
def test_signals_reject_bad_recipes_naming_the_field(make, kwargs, field):
    recipe = {"amplitude": 0.02, "band": (1.0, 10.0), "duration": 10.0, "sample_rate": 20.0}
    with pytest.raises(signals.SignalError) as raised:
        make(**{**recipe, **kwargs})
    assert raised.value.field == field


def test_multisine_rejects_a_band_with_too_few_harmonics():
    with pytest.raises(signals.SignalError, match="harmonics") as raised:
        signals.multisine(0.02, (1.0, 1.5), 10.0, 20.0)  # spacing 0.628 rad/s: one harmonic
    assert raised.value.field == "band_rad_s"


def test_chirp_rejects_an_unknown_sweep():
    with pytest.raises(signals.SignalError, match="sweep"):
        signals.chirp(0.02, (1.0, 10.0), 10.0, 20.0, sweep="quadratic")  # type: ignore[arg-type]

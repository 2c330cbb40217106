"""H1 estimation against independent references: python-control's time simulation and
frequency response of the steady model and of a lightly damped mode, analytic coherence of a
known signal-to-noise ratio, the Monte Carlo scatter of repeated estimates, and the chi-square
distribution that the truth's residuals over the stated standard deviations must follow."""

import re

import control
import numpy as np
import pytest
from scipy import signal as scipy_signal

from app.identification import end_matching, half_rate, signals
from app.identification.errors import MeasurementError
from app.identification.half_rate import HALF_BAND_PASS, HALF_RATE_SAMPLES, half_band
from app.identification.measurement import DB_PER_NEPER, TimeRecord
from app.identification.residuals import WeightedData
from app.identification.segment_plans import TARGET_SEGMENTS, plan_segments
from app.identification.spectra import estimate_frequency_response
from app.identification.synthesize import noisy_time_histories
from app.physics.aircraft import NAVION
from app.physics.channels import STATES
from app.physics.effects import CATALOG
from app.physics.model import LateralModel

RATE_HZ = 50.0
NOISE = {"beta": 2e-3, "p": 1e-2, "r": 5e-3, "phi": 2e-3}
"""Sensor noise, rad and rad/s: random errors mostly above the 1 % floor of the stated
standard deviation, so that the chi-square is bounded from below too."""


def steady_system() -> control.StateSpace:
    """The steady Navion as a python-control state space, input ``delta_a``, outputs the states
    ``beta, p, r, phi``."""
    A, B, _, _ = LateralModel(NAVION).state_space(0j)
    return control.ss(A.real, B.real[:, :1], np.eye(4), np.zeros((4, 1)))


def sampled_system() -> control.StateSpace:
    """The steady Navion's exact discretisation for an input held over each sample (zero-order
    hold): its frequency response is the reference of data simulated with it."""
    return control.c2d(steady_system(), 1.0 / RATE_HZ, "zoh")


def with_noise(t, u, y, std, rng) -> TimeRecord:
    """A record of outputs ``y`` (channels in state order) plus white noise of ``std[c]``."""
    return TimeRecord(t, u, {c: y[i] + std[c] * rng.standard_normal(t.size)
                             for i, c in enumerate(STATES)})  # fmt: skip


def flight_records(count: int = 8, duration: float = 60.0, noise: float = 0.05, seed: int = 1):
    """Manoeuvres of white-noise aileron (0.02 rad) simulated by ``forced_response`` (the
    sampled system), each output with white sensor noise of ``noise`` times its standard
    deviation. Records are short because the Navion's spiral diverges (+0.026 1/s)."""
    system = sampled_system()
    t = np.arange(int(duration * RATE_HZ)) / RATE_HZ
    rng = np.random.default_rng(seed)
    records = []
    for _ in range(count):
        u = 0.02 * rng.standard_normal(t.size)
        y = control.forced_response(system, t, u).outputs
        std = {c: noise * np.std(y[i]) for i, c in enumerate(STATES)}
        records.append(with_noise(t, u, y, std, rng))
    return records


def periodic_records(u: np.ndarray, count: int = 4, seed: int = 2) -> list[TimeRecord]:
    """``count`` records of one period of the sampled Navion's steady state flying ``u``
    periodically, simulated by ``forced_response`` from the periodic initial state
    ``x0 = (I - A^N)^-1 x_N`` (``x_N``: the state after one period from rest; the spiral
    diverges, so no transient would die out), with sensor noise ``NOISE``."""
    system = sampled_system()
    t = np.arange(u.size + 1) / RATE_HZ
    after_one = control.forced_response(system, t, np.append(u, 0.0)).states[:, -1]
    x0 = np.linalg.solve(np.eye(4) - np.linalg.matrix_power(system.A, u.size), after_one)
    y = control.forced_response(system, t[:-1], u, X0=x0).outputs
    rng = np.random.default_rng(seed)
    return [with_noise(t[:-1], u, y, NOISE, rng) for _ in range(count)]


def chi_square(measurement, truth: np.ndarray) -> tuple[float, int]:
    """The truth's reduced chi-square as the fit weighs it (usable points, stated standard
    deviations), and its degrees of freedom; ``truth``: the response on the grid of each measured
    channel, ``(C, n)`` in the measurement's pair order (the states' order for these records)."""
    residuals = WeightedData.from_measurement(measurement).residuals(np.log(truth))
    return float(np.mean(residuals**2)), residuals.size


def within_chi_square_bounds(value: float, dof: int) -> bool:
    """Inside 4 standard deviations of the reduced chi-square distribution, ``sqrt(2/dof)``."""
    return abs(value - 1.0) < 4.0 * np.sqrt(2.0 / dof)


def white_record(n: int = 4096, gain: float = 2.0, noise: float = 4.0, seed: int = 0):
    """``y = gain x + n``, ``x`` and ``n`` white: H = gain, coherence = 1 / (1 + noise / gain^2)
    with ``noise`` the variance ratio of ``n`` to ``x``."""
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n)
    y = gain * x + np.sqrt(noise) * rng.standard_normal(n)
    return TimeRecord(np.arange(n) / 10.0, x, {"p": y})


def test_estimate_recovers_the_simulated_response_where_coherence_is_high():
    records = flight_records()
    measurement = estimate_frequency_response(records, band_rad_s=(0.5, 20.0))
    truth = control.frequency_response(sampled_system(), measurement.omega)
    for i, name in enumerate(STATES):
        ch = measurement.channels[name]
        high = ch.coherence >= 0.9
        assert high.sum() >= 20, name
        ratio = ch.response[high] / truth.complex[i, 0][high]
        z_db = 20 * np.log10(np.abs(ratio)) / ch.std_magnitude_db[high]
        z_deg = np.degrees(np.angle(ratio)) / ch.std_phase_deg[high]
        # the errors are what the stated random error says: within 4.5 sigma at every point
        assert np.abs(z_db).max() < 4.5 and np.abs(z_deg).max() < 4.5, name
        assert np.sqrt(np.mean(z_db**2)) < 1.5 and np.sqrt(np.mean(z_deg**2)) < 1.5, name


def test_coherence_and_gain_match_a_known_signal_to_noise_ratio():
    measurement = estimate_frequency_response([white_record(n=65536)], points=30)
    ch = measurement.channels["p"]
    # gamma^2 = 4 / (4 + 4) = 0.5. The estimate's bias (1 - gamma^2)^2 / n_d and scatter are
    # small only with many averages: the upper bins, which merge hundreds of lines.
    averages = (1 - ch.coherence) / (2 * ch.coherence * (ch.std_magnitude_db / 8.686) ** 2)
    many = averages > 100
    # the coherence's random error at 0.5 is sqrt(2) (1 - gamma^2) / (gamma sqrt(n_d)) (Bendat
    # and Piersol eq. 9.80): their mean, weighted by n_d, is 0.5 within 3 of its standard errors
    weight = averages[many]
    mean = np.sum(weight * ch.coherence[many]) / np.sum(weight)
    assert abs(mean - 0.5) < 3.0 * np.sqrt(2.0) * 0.5 / np.sqrt(0.5) / np.sqrt(np.sum(weight))
    # the gain, averaged over every point by its stated variance, is 2 within its own error
    weight = (DB_PER_NEPER / ch.std_magnitude_db) ** 2
    log_gain = np.sum(weight * np.log(np.abs(ch.response) / 2)) / np.sum(weight)
    assert abs(log_gain) < 3.0 / np.sqrt(np.sum(weight))
    # every point, within 4.5 of its stated standard deviations of H = 2
    assert np.all(np.abs(20 * np.log10(np.abs(ch.response) / 2)) < 4.5 * ch.std_magnitude_db)
    assert np.all(np.abs(np.degrees(np.angle(ch.response))) < 4.5 * ch.std_phase_deg)


def test_stated_random_error_matches_the_scatter_of_repeated_estimates():
    estimates = [
        estimate_frequency_response([white_record(gain=1.0, noise=0.25, seed=s)], points=40)
        for s in range(200)
    ]
    magnitude_db = np.array([20 * np.log10(np.abs(m.channels["p"].response)) for m in estimates])
    phase_deg = np.array([np.degrees(np.angle(m.channels["p"].response)) for m in estimates])
    stated_db = np.sqrt(np.mean([m.channels["p"].std_magnitude_db ** 2 for m in estimates], 0))
    stated_deg = np.sqrt(np.mean([m.channels["p"].std_phase_deg ** 2 for m in estimates], 0))
    # per point the equivalent number of averages corrects for overlap and merged lines
    assert np.mean(magnitude_db.std(0) / stated_db) == pytest.approx(1.0, abs=0.1)
    assert np.mean(phase_deg.std(0) / stated_deg) == pytest.approx(1.0, abs=0.1)


def test_records_are_summed_by_their_segments():
    # A record given twice: the same spectra ratios, twice the averages (the noise power, and
    # with it the coherence, is pooled over half as many bins of twice the degrees of freedom)
    record = white_record()
    nperseg = plan_segments([record]).nperseg
    once = estimate_frequency_response([record], nperseg=nperseg)
    twice = estimate_frequency_response([record, record], nperseg=nperseg)
    np.testing.assert_allclose(twice.channels["p"].response, once.channels["p"].response)
    assert twice.averages == pytest.approx(2 * once.averages)


def test_default_band_runs_from_two_cycles_per_segment_to_a_fifth_of_the_sample_rate():
    record = white_record(n=8192)
    plan = plan_segments([record])
    assert sum(plan.segments) >= TARGET_SEGMENTS
    assert plan.band[0] == pytest.approx(2 * 2 * np.pi * 10.0 / plan.nperseg)
    assert plan.band[1] == pytest.approx(2 * np.pi * 0.2 * 10.0)
    measurement = estimate_frequency_response([record])
    assert plan.band[0] <= measurement.omega[0] and measurement.omega[-1] <= plan.band[1]
    assert np.all(np.diff(measurement.omega) > 0)


def test_the_half_band_filter_passes_the_band_and_stops_its_mirror():
    """The filter a long window's records are halved with: a gain of 1 within 1e-7 up to a
    fifth of the sample rate, below 1e-7 from 0.3 of it (where the halved rate folds the band
    back onto itself), and zero at the even offsets but the centre."""
    odd = half_band()
    taps = np.zeros(4 * odd.size - 1)
    centre = 2 * odd.size - 1
    taps[centre] = 0.5
    taps[centre + np.arange(1, 2 * odd.size, 2)] = odd
    taps[centre - np.arange(1, 2 * odd.size, 2)] = odd
    frequency, gain = scipy_signal.freqz(taps, worN=1 << 16, fs=1.0)
    assert np.max(np.abs(np.abs(gain[frequency <= HALF_BAND_PASS]) - 1.0)) < 1e-7
    assert np.max(np.abs(gain[frequency >= 0.5 - HALF_BAND_PASS])) < 1e-7


def test_long_windows_transformed_at_half_the_rate_move_the_estimate_by_round_off_only(
    monkeypatch,
):
    """The default windows of a record of 30,000 samples at 100 Hz: the two longest (64.8 and
    22.5 s) are cut from the record filtered and halved. The same estimate with every window
    at the full rate (Welch's spectra of every sample) differs by single-precision round-off:
    3e-6 at most here, relative, in the response and the stated error, 1e-6 in the coherence."""
    model = LateralModel(NAVION)
    u = 0.02 * np.random.default_rng(0).standard_normal(30_000)
    records = noisy_time_histories(
        model, u - u.mean(), 100.0, {"beta": 1e-4, "p": 1e-3, "r": 3e-4, "phi": 3e-4}, seed=1
    )
    halved = estimate_frequency_response(records)
    windows = halved.estimation.windows_s
    assert sum(w * 100.0 >= HALF_RATE_SAMPLES for w in windows) == 2
    monkeypatch.setattr(half_rate, "HALF_RATE_SAMPLES", 10**12)  # every window at the full rate
    full = estimate_frequency_response(records)

    np.testing.assert_allclose(halved.omega, full.omega, rtol=1e-8)
    assert not np.array_equal(halved.channels["p"].response, full.channels["p"].response)
    for name, channel in full.channels.items():
        np.testing.assert_allclose(halved.channels[name].response, channel.response, rtol=2e-5)
        np.testing.assert_allclose(halved.channels[name].coherence, channel.coherence, atol=1e-5)
        np.testing.assert_allclose(
            halved.channels[name].std_magnitude_db, channel.std_magnitude_db, rtol=2e-5
        )


def test_low_coherence_points_are_kept_and_counted_as_dropped():
    records = flight_records(count=4, noise=0.3)
    measurement = estimate_frequency_response(records, band_rad_s=(0.5, 20.0))
    for name, ch in measurement.channels.items():
        assert measurement.dropped_points[name] == np.count_nonzero(ch.coherence < 0.6)
    assert measurement.dropped_points["phi"] > 0  # phi rolls off as 1/omega^2 into its noise


# -- the stated error is the error: the truth's chi-square --------------------------------------
def test_truth_chi_square_against_welch_estimates_of_simulated_white_noise_is_in_bounds():
    records = flight_records(noise=0.2)
    measurement = estimate_frequency_response(records, band_rad_s=(0.5, 20.0))
    truth = control.frequency_response(sampled_system(), measurement.omega).complex[:, 0]
    value, dof = chi_square(measurement, truth)
    assert within_chi_square_bounds(value, dof), (value, dof)


@pytest.mark.parametrize("kind", ["multisine", "chirp"])
def test_truth_chi_square_against_whole_periods_simulated_by_python_control_is_in_bounds(kind):
    make = signals.multisine if kind == "multisine" else signals.chirp
    records = periodic_records(make(0.02, (0.5, 20.0), 60.0, RATE_HZ))
    measurement = estimate_frequency_response(records, band_rad_s=(0.5, 20.0), period_s=60.0)
    assert measurement.averages == 4  # one period per record, independent at every harmonic
    truth = control.frequency_response(sampled_system(), measurement.omega).complex[:, 0]
    value, dof = chi_square(measurement, truth)
    assert within_chi_square_bounds(value, dof), (value, dof)


@pytest.mark.parametrize("kind", ["multisine", "chirp"])
@pytest.mark.parametrize("scale", [1.0, 10.0])
def test_truth_chi_square_against_a_synthesized_recipe_with_a_sensor_lag_is_in_bounds(kind, scale):
    """The recipe of the end-to-end test (4 records of 60 s, noise beta 2e-4, p 1e-3, r 5e-4,
    phi 2e-4, hidden vane lag) and ten times its noise. At its own noise most random errors
    are below the 1 % floor, so the chi-square is only bounded from above."""
    truth = LateralModel(NAVION, (CATALOG["sideslip_vane_lag"]({"tau": 0.06}),))
    make = signals.multisine if kind == "multisine" else signals.chirp
    noise = {c: scale * std / 10.0 for c, std in NOISE.items()}
    u = make(0.02, (0.5, 20.0), 60.0, RATE_HZ)
    records = noisy_time_histories(truth, u, RATE_HZ, noise, seed=21, records=4)
    measurement = estimate_frequency_response(records, band_rad_s=(0.5, 20.0), period_s=60.0)
    value, dof = chi_square(measurement, truth.frequency_response(measurement.omega)[:4, 0])
    assert value < 1.0 + 4.0 * np.sqrt(2.0 / dof), (value, dof)
    if scale > 1.0:
        assert within_chi_square_bounds(value, dof), (value, dof)


def test_a_lightly_damped_mode_in_coarse_bins_stays_within_its_stated_error():
    """A 5 %-damped mode at 2 rad/s (half-power width 0.2 rad/s) on 30 bins over 0.4-10 rad/s
    (11 % wide: 0.22 rad/s at the mode): merging a whole bin's lines would flatten the peak by
    about 5 %, many times the random error of the hundreds of averages merged."""
    rate, duration = 20.0, 4000.0
    system = control.c2d(control.tf([4.0], [1.0, 0.2, 4.0]), 1.0 / rate, "zoh")
    t = np.arange(int(duration * rate)) / rate
    rng = np.random.default_rng(4)
    records = []
    for _ in range(4):
        u = rng.standard_normal(t.size)
        y = control.forced_response(system, t, u).outputs
        records.append(TimeRecord(t, u, {"p": y + np.std(y) * rng.standard_normal(t.size)}))
    measurement = estimate_frequency_response(records, band_rad_s=(0.4, 10.0), points=30)
    truth = control.frequency_response(system, measurement.omega).complex.ravel()
    value, dof = chi_square(measurement, truth[None, :])  # the one channel, p
    assert within_chi_square_bounds(value, dof), (value, dof)


def test_lines_the_input_does_not_excite_are_left_out():
    records = periodic_records(signals.multisine(0.02, (1.0, 8.0), 60.0, RATE_HZ))
    measurement = estimate_frequency_response(records, band_rad_s=(0.5, 20.0), period_s=60.0)
    assert measurement.omega[0] >= 1.0 - 1e-9 and measurement.omega[-1] <= 8.0 + 1e-9


# -- refusals ------------------------------------------------------------------------------------
def record(n: int = 2000, **changes) -> TimeRecord:
    rng = np.random.default_rng(3)
    fields = {"t": np.arange(n) / 10.0, "delta_a": rng.standard_normal(n)}
    fields["outputs"] = {"p": fields["delta_a"] + 0.1 * rng.standard_normal(n)}
    fields.update(changes)
    return TimeRecord(**fields)


def test_signals_of_different_lengths_are_refused():
    with pytest.raises(MeasurementError, match="delta_a has 1999 samples, t has 2000") as err:
        estimate_frequency_response([record(delta_a=np.zeros(1999))])
    assert err.value.field == "records.0.delta_a"


def test_a_gap_is_refused_naming_its_samples():
    p = record().outputs["p"].copy()
    p[100:120] = np.nan
    with pytest.raises(MeasurementError, match=r"samples 100 to 119 \(t = 10 s\)") as err:
        estimate_frequency_response([record(), record(outputs={"p": p})])
    assert err.value.field == "records.1.p"


def test_non_uniform_time_is_refused_naming_the_first_bad_index():
    t = np.arange(2000) / 10.0
    t[700:] += 0.05
    with pytest.raises(MeasurementError, match="first bad index 700") as err:
        estimate_frequency_response([record(t=t)])
    assert err.value.field == "records.0.t"


def test_records_at_different_sample_rates_are_refused():
    with pytest.raises(MeasurementError, match="records.1 is sampled at 20 Hz") as err:
        estimate_frequency_response([record(), record(t=np.arange(2000) / 20.0)])
    assert err.value.field == "records.1.t"


def test_records_with_different_outputs_are_refused_saying_what_they_share():
    p = record().outputs["p"]
    both = record(outputs={"p": p, "r": 0.5 * p})
    with pytest.raises(MeasurementError, match="every record must hold the same outputs") as err:
        estimate_frequency_response([both, record()])
    assert err.value.field == "records.1"
    assert "Estimate the outputs they share (['p'])" in str(err.value)


def test_the_order_of_a_records_columns_does_not_matter():
    p = record().outputs["p"]
    forward = record(outputs={"p": p, "r": 0.5 * p})
    backward = record(outputs={"r": 0.5 * p, "p": p})
    pooled = estimate_frequency_response([forward, backward])
    alone = estimate_frequency_response([forward, forward])
    assert list(pooled.channels) == list(alone.channels) == ["p", "r"]
    np.testing.assert_allclose(pooled.channels["r"].response, alone.channels["r"].response)


@pytest.mark.parametrize("band", [(0.001, 1.0), (0.5, 40.0)])
def test_a_band_outside_what_the_record_resolves_is_refused(band):
    # 200 s at 10 Hz: from one cycle per record, 0.0314 rad/s, to Nyquist, 31.4 rad/s
    with pytest.raises(MeasurementError, match="outside what the records can resolve") as err:
        estimate_frequency_response([record()], band_rad_s=band)
    assert err.value.field == "band_rad_s"


def test_a_record_too_short_for_the_band_is_refused():
    # 0.1 rad/s needs segments of 2 cycles = 126 s, and the 200 s record holds only one
    with pytest.raises(MeasurementError, match="too short for the band") as err:
        estimate_frequency_response([record()], band_rad_s=(0.1, 10.0))
    assert err.value.field == "records.0.t"


def test_a_record_whose_only_pair_has_no_coherence_is_refused_naming_the_pair():
    noise = {"p": np.random.default_rng(9).standard_normal(2000)}
    with pytest.raises(MeasurementError, match=r"p/delta_a \([0-2] of \d+ points") as err:
        estimate_frequency_response([record(outputs=noise)])
    assert err.value.field == "records.0.p"


def test_a_channel_without_coherence_is_left_out_and_said_so():
    """One input, two outputs: ``r`` is noise, so its only pair is dropped and ``p`` kept."""
    outputs = {**record().outputs, "r": np.random.default_rng(9).standard_normal(2000)}

    measurement = estimate_frequency_response([record(outputs=outputs)])

    assert set(measurement.channels) == {"p"} and set(measurement.dropped_points) == {"p"}
    [(channel, reason)] = measurement.estimation.dropped_pairs.items()
    assert channel == "r" and re.fullmatch(
        r"[0-2] of \d+ points with coherence >= 0.6: r not excited by delta_a in this band", reason
    )


@pytest.mark.parametrize(
    ("options", "field", "words"),
    [
        ({"period_s": 0.105}, "period_s", "whole number of samples"),
        ({"period_s": 150.0}, "period_s", r"1 whole period\(s\) of 150 s in all; at least 2"),
        ({"period_s": 20.0, "nperseg": 200}, "nperseg", "not both"),
    ],
)
def test_a_period_the_records_cannot_hold_is_refused(options, field, words):
    # 200 s at 10 Hz: 0.105 s is 1.05 samples; a 150 s period fits once
    with pytest.raises(MeasurementError, match=words) as err:
        estimate_frequency_response([record()], **options)
    assert err.value.field == field


def test_an_end_matched_record_drifting_in_a_slow_mode_transforms_to_h_u_within_lambda_over_w():
    """``y[n+1] = a y[n] + b u[n]`` (a slow mode: ``lambda = -0.01`` 1/s, ``a = e^{lambda T_s}``)
    kicked by a doublet and still drifting at the record's end (``y(T)`` a sixth of its peak).
    Its plain transform is ``H U`` plus the transient ``z (y_0 - y_N) / (z - a)``; end-matched,
    what is left of the transient is at most ``|lambda / (j w - lambda)|`` of it, as
    :func:`end_matching.end_matched` states, at every line of 0.3-10 rad/s."""
    lam, ts, n = -0.01, 0.01, 12_000
    a, t = np.exp(lam * ts), np.arange(n) * ts
    b = 1.0 - a
    u = np.where((t >= 5) & (t < 7), 1.0, 0.0) - np.where((t >= 7) & (t < 9), 0.5, 0.0)
    y = np.zeros(n + 1)
    for k in range(n):
        y[k + 1] = a * y[k] + b * u[k]
    omega = 2 * np.pi * np.fft.rfftfreq(n, ts)
    band = (omega >= 0.3) & (omega <= 10.0)
    z = np.exp(1j * omega[band] * ts)
    exact = b / (z - a) * np.fft.rfft(u)[band]
    transient = np.abs(z * y[n] / (z - a))
    assert y[n] > 0.1 * y.max()  # still drifting

    plain = np.abs(np.fft.rfft(y[:n])[band] - exact)
    matched = end_matching.end_matched(np.vstack([u, y[:n]]), int(end_matching.REST_FRACTION * n))
    left = np.abs(np.fft.rfft(matched[1])[band] - exact)

    np.testing.assert_allclose(plain, transient, rtol=1e-6)
    assert np.all(left <= 1.01 * np.abs(lam / (1j * omega[band] - lam)) * transient)
    assert left.max() < 0.04 * transient.max()


def test_an_end_matched_record_of_a_held_step_transforms_to_h_u_exactly():
    """The same recursion with a fast mode (``lambda = -2`` 1/s), its input stepped to 1 at 5 s
    and held: the record ends at the new equilibrium, ``y(T) = H(1) u(T)``. Its plain transforms
    leave ``(H - H(1)) u(T) z / (z - 1)``-sized transients; end-matched, input and output alike,
    ``Y = H U`` to round-off, as :func:`end_matching.end_matched` states."""
    lam, ts, n = -2.0, 0.01, 12_000
    a, t = np.exp(lam * ts), np.arange(n) * ts
    b = 1.0 - a
    u = np.where(t >= 5.0, 1.0, 0.0)
    y = np.zeros(n + 1)
    for k in range(n):
        y[k + 1] = a * y[k] + b * u[k]
    omega = 2 * np.pi * np.fft.rfftfreq(n, ts)
    band = (omega >= 0.3) & (omega <= 10.0)
    H = b / (np.exp(1j * omega[band] * ts) - a)
    assert abs(y[n] - 1.0) < 1e-12  # at its equilibrium

    plain = np.abs(np.fft.rfft(y[:n])[band] - H * np.fft.rfft(u)[band])
    matched = end_matching.end_matched(np.vstack([u, y[:n]]), int(end_matching.REST_FRACTION * n))
    U, Y = (np.fft.rfft(row)[band] for row in matched)

    assert plain.min() > 1.0  # the held step's transient, in DFT units
    np.testing.assert_allclose(Y, H * U, rtol=1e-9, atol=1e-9 * np.abs(H * U).max())

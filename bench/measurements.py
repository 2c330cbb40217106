"""Measurement benchmarks (issue 3): frequency responses estimated from long time histories (one
input, and both inputs at once beside scipy's ``csd`` of the same data), period detection, and
the latency of ``POST /v1/compare``."""

import time

import httpx
import numpy as np
from scipy import signal

from app.identification.compare import compare
from app.identification.measurement import FrequencyMeasurement, TimeRecord
from app.identification.periodicity import detect_period
from app.identification.segment_plans import OVERLAP
from app.identification.signals import multisine
from app.identification.spectra import estimate_frequency_response
from app.identification.synthesize import noisy_time_histories, periodic_response
from app.physics.aircraft import NAVION
from app.physics.channels import INPUTS, OUTPUTS, STATES, pair_name
from app.physics.model import LateralModel
from app.physics.modes import modes
from app.schemas.measurement import FrequencyResponseMeasurement
from bench.core import NAVION_WITH_RUDDER
from harness.report import Row
from harness.server import loopback_server
from harness.timing import best_of, percentile_ms

SAMPLES, RATE_HZ = 1_000_000, 100.0  # one record: aileron and four outputs, 10,000 s
NOISE = {"beta": 1e-4, "p": 1e-3, "r": 3e-4, "phi": 3e-4}  # rad, rad/s
ESTIMATE_GOAL_S = 1.0
ESTIMATE_REPEATS = 5

TWO_INPUT_CASES = (1_000_000, 200_000)  # samples of one record, both inputs moving at once
TWO_INPUT_GOALS_S = {1_000_000: 1.0, 200_000: 0.3}
TWO_INPUT_REPEATS = {1_000_000: 3, 200_000: 5}
INPUT_STD = 0.02  # rad, each input (independent white noise)
NOISE_TWO_INPUTS = {**NOISE, "ay": 3e-2}  # ay in ft/s^2

PERIOD_SAMPLES = 100_000  # the period detected: 10 periods of 1,000 s in the record
DETECT_GOAL_S = 0.2
DETECT_REPEATS = 5

COMPARE_OMEGA = np.geomspace(0.3, 30.0, 200)  # 4 channels x 200 frequencies
COMPARE_REQUESTS, WARMUP_REQUESTS = 200, 20
COMPARE_GOAL_MS = 20.0


# -- estimation ---------------------------------------------------------------------------------
def estimation() -> list[Row]:
    """One record of 1,000,000 samples of aileron and four outputs (white-noise aileron flown
    periodically by the steady Navion, the periodic steady state computed exactly by FFT, plus
    sensor noise; 100 Hz), estimated with the default options: the composite of the default
    Hann windows (5 lengths, the longest worth 8 independent segments, 80 % overlap; their
    lengths in the last row), conditioned (one input moves: H1), 100 log bins in the default
    band, after the period detection (which finds none: the record is one period of white
    noise); the first call, then the median and best of 5. The largest standardised error of
    the estimate against the model (points of coherence >= 0.9) checks that the timed call
    computes the right thing: the stated standard deviations include the smoothing bias on the
    Dutch-roll peak, so it should stay about 3, the largest of some hundreds of standard normal
    errors (it is shown, not judged)."""
    model = LateralModel(NAVION)
    u = 0.02 * np.random.default_rng(0).standard_normal(SAMPLES)
    records = noisy_time_histories(model, u - u.mean(), RATE_HZ, NOISE, seed=1)
    start = time.perf_counter()
    measurement = estimate_frequency_response(records)
    first = time.perf_counter() - start
    times = [
        best_of(lambda: estimate_frequency_response(records), 1) for _ in range(ESTIMATE_REPEATS)
    ]
    median = float(np.median(times))
    return [
        Row("estimation, 1,000,000 samples x 5 channels, first call", first, "s"),
        Row(
            f"estimation, 1,000,000 samples x 5 channels, median of {ESTIMATE_REPEATS}",
            median, "s", f"< {ESTIMATE_GOAL_S:g} s", median < ESTIMATE_GOAL_S,
        ),
        Row(f"estimation, best of {ESTIMATE_REPEATS}", min(times), "s"),
        Row("largest error / stated sigma, coherence >= 0.9", _largest_z(model, measurement), ""),
        _windows_row(measurement),
    ]  # fmt: skip


def _windows_row(measurement: FrequencyMeasurement) -> Row:
    """The number of windows combined, their lengths in the label."""
    assert measurement.estimation is not None
    windows = measurement.estimation.windows_s
    lengths = ", ".join(f"{w:.4g}" for w in windows)
    return Row(f"windows combined (lengths {lengths} s)", len(windows), "")


def _largest_z(model: LateralModel, measurement: FrequencyMeasurement) -> float:
    """Largest |error| / stated sigma (magnitude or phase) where the coherence is >= 0.9, over
    every pair measured (``beta`` is ``beta/delta_a``)."""
    response = model.frequency_response(measurement.omega)  # (outputs, inputs, frequencies)
    worst = 0.0
    for name, ch in measurement.channels.items():
        assert ch.std_magnitude_db is not None and ch.std_phase_deg is not None
        output, input_name = pair_name(name).split("/")
        truth = response[OUTPUTS.index(output), INPUTS.index(input_name)]
        good = ch.coherence >= 0.9
        ratio = ch.response[good] / truth[good]
        z_db = 20 * np.log10(np.abs(ratio)) / ch.std_magnitude_db[good]
        z_deg = np.degrees(np.angle(ratio)) / ch.std_phase_deg[good]
        worst = max(worst, float(np.abs(z_db).max()), float(np.abs(z_deg).max()))
    return worst


# -- estimation, both inputs, beside scipy's csd -------------------------------------------------
def two_input_estimation() -> list[Row]:
    """Conditioned (multiple-input) composite estimates with the default options
    (``estimate_frequency_response(records)``: the period detection, which finds none, then 5
    Hann window lengths, 80 % overlap, the longest worth 8 independent segments, ``G_xx^-1
    G_xy`` per point, 100 log bins in the default band) of one record of 1,000,000 and one of
    200,000 samples (100 Hz) of both inputs and all 5 outputs: independent white-noise aileron
    and rudder (0.02 rad each) moving at once, flown periodically by the steady Navion with
    rudder derivatives (the periodic steady state computed exactly by FFT, the two inputs'
    responses summed), plus sensor noise. Best of 3 (1,000,000) and 5 (200,000) repeats
    (``time.perf_counter``), beside scipy's ``signal.csd`` of the same data in the same run:
    the spectra a conditioned estimate needs in two vectorised calls (the 2 inputs against the
    2 inputs and 5 outputs broadcast, 2 x 7: the 2 x 2 input matrix and the 2 x 5 cross
    spectra; then the 5 outputs against themselves: their auto spectra; faster on this
    machine than 18 separate calls or one call on 18 stacked pairs), one Welch window (Hann,
    the composite's longest nperseg, given in the row, its 80 % overlap, scipy's constant
    detrend); "composite / scipy csd" is how many times longer the estimate takes. The
    largest standardised error against the model over the 10 pairs (coherence >= 0.9) checks
    that the timed call computes the right thing (shown, not judged)."""
    model = LateralModel(NAVION_WITH_RUDDER)
    rows = []
    for samples in TWO_INPUT_CASES:
        records = _two_input_records(model, samples, seed=3)
        size, goal, repeats = f"{samples:,}", TWO_INPUT_GOALS_S[samples], TWO_INPUT_REPEATS[samples]
        start = time.perf_counter()
        measurement = estimate_frequency_response(records)
        first = time.perf_counter() - start
        assert measurement.estimation is not None and measurement.estimation.period_s is None
        estimate_s = best_of(lambda records=records: estimate_frequency_response(records), repeats)
        nperseg = int(round(measurement.estimation.windows_s[0] * RATE_HZ))
        x, y = _csd_signals(records[0])
        csd_s = best_of(lambda x=x, y=y, n=nperseg: _csd(x, y, n), repeats)
        rows += [
            Row(f"composite, {size} samples x 2 inputs x 5 outputs, first call", first, "s"),
            Row(f"composite, {size} samples x 2 inputs x 5 outputs, best of {repeats}",
                estimate_s, "s", f"< {goal:g} s", estimate_s < goal),
            Row(f"scipy csd, 2 x 7 and 5 auto, nperseg {nperseg:,}, {size} samples, "
                f"best of {repeats}",
                csd_s, "s"),
            Row(f"composite / scipy csd, {size} samples", estimate_s / csd_s, "x"),
            Row(f"largest error / stated sigma, coherence >= 0.9, {size} samples",
                _largest_z(model, measurement), ""),
            _windows_row(measurement),
        ]  # fmt: skip
    return rows


def _two_input_records(model: LateralModel, samples: int, seed: int) -> list[TimeRecord]:
    """One record of both inputs (independent white noise, zero mean) and the 5 outputs."""
    rng = np.random.default_rng(seed)
    inputs = {name: INPUT_STD * rng.standard_normal(samples) for name in INPUTS}
    inputs = {name: u - u.mean() for name, u in inputs.items()}
    x = sum(periodic_response(model, u, RATE_HZ, surface=name) for name, u in inputs.items())
    outputs = {
        c: x[i] + NOISE_TWO_INPUTS[c] * rng.standard_normal(samples) for i, c in enumerate(OUTPUTS)
    }
    t = np.arange(samples) / RATE_HZ
    return [TimeRecord(t, inputs["delta_a"], outputs, delta_r=inputs["delta_r"])]


def _csd_signals(record: TimeRecord) -> tuple[np.ndarray, np.ndarray]:
    """The inputs ``(2, N)`` and the outputs ``(5, N)`` of a record, stacked."""
    inputs = np.stack([record.inputs[name] for name in INPUTS])
    return inputs, np.stack([record.outputs[c] for c in OUTPUTS])


def _csd(inputs: np.ndarray, outputs: np.ndarray, nperseg: int) -> tuple[np.ndarray, np.ndarray]:
    """scipy's spectra of a conditioned estimate: the inputs against inputs and outputs, ``(2,
    7, F)`` (the 2 x 2 input matrix and the 2 x 5 cross spectra, broadcast in one call), and
    the outputs' auto spectra, ``(5, F)``."""
    options = {"fs": RATE_HZ, "window": "hann", "nperseg": nperseg,
               "noverlap": int(OVERLAP * nperseg)}  # fmt: skip
    both = np.concatenate([inputs, outputs])
    _, cross = signal.csd(inputs[:, None, :], both[None, :, :], **options)
    _, auto = signal.csd(outputs, outputs, **options)
    return cross, auto


# -- period detection ---------------------------------------------------------------------------
def period_detection() -> list[Row]:
    """One record of 1,000,000 samples whose aileron is a Schroeder multisine (0.1 to 30 rad/s,
    0.02 rad) repeated 10 times, with sensor noise of 3 % of its RMS (100 Hz): ``detect_period``
    (the FFT autocorrelation residual at every lag up to half the record, the refinement and
    the check in double precision), the first call, then the median of 5. The period found
    must be the multisine's to the sample."""
    u = np.tile(multisine(0.02, (0.1, 30.0), PERIOD_SAMPLES / RATE_HZ, RATE_HZ), 10)
    u = u + 0.03 * np.std(u) * np.random.default_rng(2).standard_normal(u.size)
    records = [TimeRecord(np.arange(u.size) / RATE_HZ, u, {})]
    start = time.perf_counter()
    found = detect_period(records)
    first = time.perf_counter() - start
    if found is None or found.samples != PERIOD_SAMPLES:
        raise RuntimeError(f"detect_period found {found}, not {PERIOD_SAMPLES} samples")
    median = float(
        np.median([best_of(lambda: detect_period(records), 1) for _ in range(DETECT_REPEATS)])
    )
    return [
        Row("period detection, 1,000,000 samples, first call", first, "s"),
        Row(f"period detection, 1,000,000 samples, median of {DETECT_REPEATS}", median, "s",
            f"< {DETECT_GOAL_S:g} s", median < DETECT_GOAL_S),
        Row("residual at the period (3 % input noise: 0.0009)", found.residual, ""),
    ]  # fmt: skip


# -- compare ------------------------------------------------------------------------------------
def compare_latency() -> list[Row]:
    """``POST /v1/compare`` of the steady Navion against a measurement of 4 channels x 200
    log-spaced frequencies (0.3 to 30 rad/s; the Navion with Cn_r = -0.12, coherence 0.9, 30
    averages), on the uvicorn server of the HTTP section (one worker, loopback, one keep-alive
    httpx client, one request at a time, after a warm-up). The in-process ``compare`` (J,
    residuals, failing bands, no HTTP, modes given) is shown for context."""
    measurement = _compare_measurement()
    body = {"model": {"aircraft": {"preset": "navion"}}, "measurement": measurement}
    with (
        loopback_server(log_level="warning") as server,
        httpx.Client(base_url=server.url, timeout=30.0) as client,
    ):
        for _ in range(WARMUP_REQUESTS):
            _post(client, body)
        latencies = [_post(client, body) for _ in range(COMPARE_REQUESTS)]
    p50 = percentile_ms(latencies, 50)
    return [
        Row("POST /v1/compare p50, 4 x 200", p50, "ms", f"< {COMPARE_GOAL_MS:g} ms",
            p50 < COMPARE_GOAL_MS),
        Row("POST /v1/compare p99, 4 x 200", percentile_ms(latencies, 99), "ms"),
        Row("compare() in process, 4 x 200", _in_process_ms(), "ms"),
    ]  # fmt: skip


def _compare_measurement() -> dict:
    truth = LateralModel(NAVION.with_values(Cn_r=-0.12))
    response = truth.frequency_response(COMPARE_OMEGA)[:, 0]
    return {
        "kind": "frequency_response",
        "omega_rad_s": COMPARE_OMEGA.tolist(),
        "channels": {
            c: {
                "magnitude_db": (20 * np.log10(np.abs(response[i]))).tolist(),
                "phase_deg": np.degrees(np.angle(response[i])).tolist(),
                "coherence": [0.9] * COMPARE_OMEGA.size,
            }
            for i, c in enumerate(STATES)
        },
        "averages": 30,
    }


def _post(client: httpx.Client, body: dict) -> float:
    start = time.perf_counter()
    response = client.post("/v1/compare", json=body)
    seconds = time.perf_counter() - start
    if response.status_code != 200 or not response.json()["failing_bands"]:
        raise RuntimeError(
            f"POST /v1/compare answered {response.status_code}: {response.text[:300]}"
        )
    return seconds


def _in_process_ms() -> float:
    measurement = FrequencyResponseMeasurement.model_validate(_compare_measurement())
    data = measurement.to_measurement()
    model = LateralModel(NAVION)
    response = dict(zip(OUTPUTS, model.frequency_response(data.omega)[:, 0], strict=True))
    found = modes(model)
    return best_of(lambda: compare(response, data, found), 20) * 1e3

"""Conditioned (multiple-input) frequency-response estimates against independent references
(issue 10).

The flights are simulated by python-control: the whole airframe of ``tests/reference.py``
(state-space matrices written out from docs/model.md's equations; inputs ``delta_a, delta_r``,
outputs ``beta, p, r, phi, ay``) discretised for an input held over each sample
(``control.c2d(..., "zoh")``) and driven by ``control.forced_response``; the reference is
``control.frequency_response`` of the same discrete system on the estimate's grid, which the
sampled data follow exactly. The spectra are checked against ``scipy.signal.csd`` / ``welch``
on the same data, the coherences against Bendat and Piersol's formulas (*Random Data*, 4th ed.,
ch. 7) computed from those scipy spectra.

A *standardized error* of a pair is ``ln(H_est / H_exact) / std``, its real part (log magnitude)
and its imaginary part (phase, rad) each divided by the stated standard deviation
``std_magnitude_db / 8.686 = radians(std_phase_deg)``, at the usable points (coherence >= 0.6).
"""

import control
import numpy as np
import pytest
from scipy import signal

from app.identification.errors import MeasurementError
from app.identification.half_rate import HALF_RATE_SAMPLES
from app.identification.measurement import DB_PER_NEPER, TimeRecord
from app.identification.spectra import estimate_frequency_response
from app.identification.synthesize import periodic_response
from app.physics.aircraft import NAVION
from app.physics.model import LateralModel
from tests.reference import WHOLE_AIRFRAME, written_out_state_space

RATE_HZ = 50.0
OUTPUTS = ("beta", "p", "r", "phi", "ay")
INPUTS = ("delta_a", "delta_r")
SYSTEM = control.c2d(control.ss(*written_out_state_space(WHOLE_AIRFRAME)), 1.0 / RATE_HZ, "zoh")
NOISE = np.array([4e-4, 1e-3, 1e-3, 1e-3, 3e-2])
"""Absolute white sensor noise per output (rad, rad/s, rad/s, rad, ft/s^2), a tenth of each
output's standard deviation for 0.02 rad inputs or less: most random errors lie above the 1 %
floor of the stated standard deviation, so the standardized RMS is bounded from below too."""

AILERON = 0.02
"""Standard deviation of the white aileron input, rad."""
MIXING = 0.6
"""The partially correlated rudder: ``MIXING * aileron`` plus an independent white part of
``INDEPENDENT`` rad, so that the cross-spectral ratios ``G_ar / G_aa`` and ``G_ra / G_rr`` both
expect 0.6 and the inputs' coherence expects ``0.36 / (0.36 + 0.64) = 0.36``."""
INDEPENDENT = 0.016

USABLE = 0.6
SINGLE_PRECISION = 1e-4
"""Relative agreement with scipy's double-precision spectra: the estimator transforms its
segments in single precision, whose error is a few 1e-7 of a record's strongest line, so up to
1e-5 of a line 30 dB weaker (the weakest of these points)."""
RMS_BOUNDS = (0.6, 1.4)
"""Standardized RMS of one pair, over its ``n`` usable points (two components each). With
independent unit normals it would be 1 within ``1 / (2 sqrt(2n))``: 0.06 for the fewest points
here (about 25); neighbouring points share spectral lines and windows, which leaves a third to
a half as many independent ones, ~0.1. The composite's stated standard deviation also holds
a smoothing-bias term and a 1 % floor, which make it larger than the scatter: over 8 seeds of
these flights the RMS of a pair is 0.84 on average (0.93 with a single 30 s window, 0.89 with
the aileron alone: not a matter of the second input), 0.56 to 1.16. Hence 0.6 from below
(about 2.5 of those 0.1 below the mean) and 1.4 from above (a stated error 30 % too small)."""
POOLED_BOUNDS = (0.75, 1.25)
"""Standardized RMS of all ten pairs together (~1000 components, of which a few hundred
independent: within ~0.05 of its mean): between 0.83 and 0.91 over the seeds tried."""
MAX_Z = 5.0
"""Largest standardized error of any component: over ~80 points x 2 components x 10 pairs,
an |z| of 5 has a chance of 1e-3 for unit normals."""


# -- flights -------------------------------------------------------------------------------------
def simulate(aileron, rudder, rng, *, noise=1.0, aileron_column=True) -> TimeRecord:
    """One record flown with ``aileron`` and ``rudder`` (None: held at trim and not recorded),
    the outputs with ``noise`` times the sensor noise ``NOISE``; with ``aileron_column`` False
    the aileron column is left out (it must then be zero)."""
    size = (aileron if aileron is not None else rudder).size
    t = np.arange(size) / RATE_HZ
    held = np.zeros(size)
    u = np.vstack([held if aileron is None else aileron, held if rudder is None else rudder])
    y = control.forced_response(SYSTEM, t, u).outputs
    y = y + noise * NOISE[:, None] * rng.standard_normal(y.shape)
    return TimeRecord(t, aileron if aileron_column else None, dict(zip(OUTPUTS, y, strict=True)),
                      delta_r=rudder)  # fmt: skip


def dual_input_records(
    count: int, seconds: float = 120.0, seed: int = 0, noise: float = 1.0
) -> list[TimeRecord]:
    """Records of white aileron and the partially correlated rudder (``MIXING``) at once."""
    rng = np.random.default_rng(seed)
    size = int(seconds * RATE_HZ)
    records = []
    for _ in range(count):
        aileron = AILERON * rng.standard_normal(size)
        rudder = MIXING * aileron + INDEPENDENT * rng.standard_normal(size)
        records.append(simulate(aileron, rudder, rng, noise=noise))
    return records


def channel(output: str, input_name: str) -> str:
    return output if input_name == "delta_a" else f"{output}/{input_name}"


def exact(omega: np.ndarray) -> np.ndarray:
    """The discrete system's response, ``(outputs, inputs, frequencies)``."""
    return np.asarray(control.frequency_response(SYSTEM, omega).complex)


def standardized(measurement, name: str, truth: np.ndarray) -> np.ndarray:
    """Standardized errors of channel ``name`` against ``truth`` (on the grid), at the usable
    points: log magnitude then phase."""
    ch = measurement.channels[name]
    std = np.asarray(ch.std_magnitude_db) / DB_PER_NEPER
    np.testing.assert_allclose(np.radians(ch.std_phase_deg), std, rtol=1e-12)
    error = np.log(ch.response / truth)
    ok = ch.coherence >= USABLE
    return np.concatenate([error.real[ok] / std[ok], error.imag[ok] / std[ok]])


def rms(z: np.ndarray) -> float:
    return float(np.sqrt(np.mean(z**2)))


def errors_by_pair(measurement) -> dict[str, tuple[float, float, int, float]]:
    """Per pair: the standardized RMS, the largest |z|, the number of usable points and the
    frequency of the largest |z|, rad/s."""
    truth = exact(measurement.omega)
    out = {}
    for c, output in enumerate(OUTPUTS):
        for i, input_name in enumerate(INPUTS):
            name = channel(output, input_name)
            z = standardized(measurement, name, truth[c, i])
            at = measurement.omega[measurement.channels[name].coherence >= USABLE]
            worst = int(np.argmax(np.abs(z)))
            out[name] = (rms(z), float(np.abs(z[worst])), z.size // 2, float(at[worst % at.size]))
    return out


def assert_within_stated_std(measurement, *, least_points: int = 20) -> None:
    figures = errors_by_pair(measurement)
    for name, (value, largest, points, _) in figures.items():
        assert points >= least_points, (name, figures)
        assert RMS_BOUNDS[0] <= value <= RMS_BOUNDS[1], (name, figures)
        assert largest < MAX_Z, (name, figures)
    pooled = np.sqrt(sum(v**2 * n for v, _, n, _ in figures.values()) /
                     sum(n for _, _, n, _ in figures.values()))  # fmt: skip
    assert POOLED_BOUNDS[0] <= pooled <= POOLED_BOUNDS[1], (pooled, figures)


# -- 1. the same numbers as scipy on the same data -------------------------------------------------
NPERSEG = 200
"""4 s segments: 59 (50 % overlap) or 146 (80 %) segments in a 120 s record, equivalent to 56
or 61 independent ones, so each single-line point's noise power has more than 100 degrees of
freedom of its own and is not pooled with its neighbours' (binning.NOISE_DOF)."""
SINGLE_LINE_BAND = (2.0 * 2.0 * np.pi * RATE_HZ / NPERSEG, 60.0)  # two cycles per segment
SCIPY_NOISE = 0.02
"""Sensor noise of the flights compared with scipy, a fiftieth of ``NOISE``: with 4 s segments
every channel keeps usable points (beta's aileron response falls to -73 dB at 60 rad/s), and
the coherences still spread from ~0.1 to ~1."""
SINGLE_LINE_POINTS = 200
"""Log bins of at most 1.5 % width: at most one line (1.57 rad/s apart) below 60 rad/s."""


def single_line_frequencies() -> tuple[np.ndarray, np.ndarray]:
    """The lines of an ``NPERSEG`` segment that are alone in their log bin, and their indices."""
    k = np.arange(NPERSEG // 2 + 1)
    lines = 2.0 * np.pi * RATE_HZ * k / NPERSEG
    low, high = SINGLE_LINE_BAND
    inside = (lines >= low * (1 - 1e-9)) & (lines <= high)
    edges = np.geomspace(low, high, SINGLE_LINE_POINTS + 1)
    bins = np.clip(np.searchsorted(edges, lines[inside], side="right") - 1, 0, None)
    alone = np.bincount(bins)[bins] == 1
    return lines[inside][alone], k[inside][alone]


def welch_segments(size: int, overlap: float) -> float:
    """Independent segments equivalent to the Hann segments of one record (Welch 1967):
    ``K / (1 + 2 sum_j (1 - j/K) rho_j)``, ``rho_j`` the squared normalised overlap of the
    window with itself ``j`` steps later."""
    w = signal.get_window("hann", NPERSEG)
    noverlap = int(overlap * NPERSEG)
    step = NPERSEG - noverlap
    count = (size - noverlap) // step
    rho = [
        (np.sum(w[j * step :] * w[: NPERSEG - j * step]) / np.sum(w**2)) ** 2
        for j in range(1, -(-NPERSEG // step))
    ]
    return count / (1.0 + 2.0 * sum((1.0 - j / count) * r for j, r in enumerate(rho, 1)))


def unbiased(gamma2: np.ndarray, fitted: int, segments: float) -> np.ndarray:
    """The coherence as the estimator states it: Bendat and Piersol's ``gamma^2`` with the
    residual power ``(1 - gamma^2) G_yy`` unbiased for ``fitted`` responses fitted to
    ``segments`` independent segments (divided by ``1 - fitted / segments``)."""
    return gamma2 / (gamma2 + (1.0 - gamma2) / (1.0 - fitted / segments))


def scipy_spectra(signals: dict[str, np.ndarray], overlap: float) -> dict[tuple, np.ndarray]:
    """``scipy.signal.csd(a, b)`` of every ordered pair of ``signals`` (conj(A) B)."""
    options = {"fs": RATE_HZ, "window": "hann", "nperseg": NPERSEG,
               "noverlap": int(overlap * NPERSEG), "detrend": "constant"}  # fmt: skip
    return {
        (a, b): signal.csd(signals[a], signals[b], **options)[1] for a in signals for b in signals
    }


@pytest.mark.parametrize("overlap", [0.5, 0.8])
def test_a_single_input_estimate_is_scipys_csd_over_welch_at_single_line_points(overlap):
    rng = np.random.default_rng(1)
    aileron = AILERON * rng.standard_normal(6000)
    record = simulate(aileron, None, rng, noise=SCIPY_NOISE)
    omega, k = single_line_frequencies()

    measurement = estimate_frequency_response(
        [record], band_rad_s=SINGLE_LINE_BAND, points=SINGLE_LINE_POINTS, nperseg=NPERSEG,
        overlap=overlap,
    )  # fmt: skip

    assert measurement.estimation.inputs == ("delta_a",)
    np.testing.assert_allclose(measurement.omega, omega, rtol=1e-12)  # every bin: one line
    spectra = scipy_spectra({"x": aileron, **record.outputs}, overlap)
    gxx = np.real(signal.welch(aileron, fs=RATE_HZ, window="hann", nperseg=NPERSEG,
                               noverlap=int(overlap * NPERSEG), detrend="constant")[1])  # fmt: skip
    np.testing.assert_allclose(gxx, spectra["x", "x"].real, rtol=1e-12)
    segments = welch_segments(aileron.size, overlap)
    for name in OUTPUTS:
        expected = spectra["x", name][k] / gxx[k]
        np.testing.assert_allclose(
            measurement.channels[name].response, expected, rtol=SINGLE_PRECISION
        )
        ordinary = np.abs(spectra["x", name][k]) ** 2 / (gxx[k] * spectra[name, name][k].real)
        np.testing.assert_allclose(
            measurement.channels[name].coherence,
            unbiased(ordinary, 1, segments),
            rtol=SINGLE_PRECISION,
        )


@pytest.mark.parametrize("overlap", [0.5, 0.8])
def test_a_dual_input_estimate_solves_scipys_input_matrix_at_single_line_points(overlap):
    """``H`` solves ``G_xx H = G_xy`` with ``G_xx[i, j] = csd(x_i, x_j)`` and ``G_xy[i] =
    csd(x_i, y)`` (scipy's ``csd(x, y) = conj(X) Y``); the partial coherence of ``y`` with
    ``x_i`` given ``x_j`` is ``|G_iy.j|^2 / (G_ii.j G_yy.j)`` with ``G_ab.j = G_ab - G_aj G_jb /
    G_jj``, the multiple coherence ``G_xy^H G_xx^-1 G_xy / G_yy`` (Bendat and Piersol, eqs.
    7.35, 7.41 and 7.43). Roll angle is left out: its rudder response, 40 to 80 dB below the
    aileron's, has no usable partial coherence in 4 s segments of one record."""
    [flown] = dual_input_records(1, seed=2, noise=SCIPY_NOISE)
    outputs = [name for name in OUTPUTS if name != "phi"]
    record = TimeRecord(flown.t, flown.delta_a, {name: flown.outputs[name] for name in outputs},
                        delta_r=flown.delta_r)  # fmt: skip
    omega, k = single_line_frequencies()

    measurement = estimate_frequency_response(
        [record], band_rad_s=SINGLE_LINE_BAND, points=SINGLE_LINE_POINTS, nperseg=NPERSEG,
        overlap=overlap,
    )  # fmt: skip

    assert measurement.estimation.inputs == INPUTS
    np.testing.assert_allclose(measurement.omega, omega, rtol=1e-12)
    G = {key: value[k] for key, value in scipy_spectra(
        {"delta_a": record.delta_a, "delta_r": record.delta_r, **record.outputs}, overlap
    ).items()}  # fmt: skip
    gxx = np.moveaxis(np.array([[G[a, b] for b in INPUTS] for a in INPUTS]), -1, 0)  # (L, 2, 2)
    np.testing.assert_allclose(
        measurement.estimation.input_coherence,
        np.abs(G["delta_a", "delta_r"]) ** 2
        / (G["delta_a", "delta_a"].real * G["delta_r", "delta_r"].real),
        rtol=SINGLE_PRECISION,
    )
    segments = welch_segments(record.t.size, overlap)
    for name in outputs:
        gxy = np.stack([G[a, name] for a in INPUTS], axis=-1)  # (L, 2)
        expected = np.linalg.solve(gxx, gxy[..., None])[..., 0]
        multiple = np.real(np.sum(gxy.conj() * expected, axis=-1)) / G[name, name].real
        np.testing.assert_allclose(
            measurement.estimation.multiple_coherence[name], unbiased(multiple, 2, segments),
            rtol=SINGLE_PRECISION,
        )  # fmt: skip
        for i, (x, other) in enumerate((INPUTS, INPUTS[::-1])):
            pair = measurement.channels[channel(name, x)]
            np.testing.assert_allclose(pair.response, expected[:, i], rtol=SINGLE_PRECISION)

            def given(a, b, j=other):
                return G[a, b] - G[a, j] * G[j, b] / G[j, j]

            partial = np.abs(given(x, name)) ** 2 / (given(x, x).real * given(name, name).real)
            np.testing.assert_allclose(
                pair.coherence, unbiased(partial, 2, segments), rtol=SINGLE_PRECISION
            )


HALF_RATE_NPERSEG = 2400
"""48 s segments, in steps of 480 samples at 80 % overlap: at least ``HALF_RATE_SAMPLES``, so
transformed from the records filtered and halved, on a band to 60 rad/s (below a fifth of the
sample rate, 62.8 rad/s)."""


def test_a_window_transformed_at_half_the_rate_solves_scipys_spectra_at_single_line_points():
    """As above, for a window cut from the halved records: 16 records of 120 s, 128 segments,
    and 4,000 bins from 0.26 to 60 rad/s, narrower than the lines' spacing (0.13 rad/s), so
    that every point is one line. ``H`` solves scipy's ``G_xx H = G_xy`` of the full-rate
    records (no detrending within segments: the estimate removes each record's mean) within
    single precision, as the windows at the full rate do. Roll angle is left out, as above."""
    assert HALF_RATE_NPERSEG >= HALF_RATE_SAMPLES
    records = dual_input_records(16, seed=4, noise=SCIPY_NOISE)
    low = 2.0 * 2.0 * np.pi * RATE_HZ / HALF_RATE_NPERSEG

    measurement = estimate_frequency_response(
        records, band_rad_s=(low, 60.0), points=4000, nperseg=HALF_RATE_NPERSEG, overlap=0.8
    )

    k = np.round(measurement.omega * HALF_RATE_NPERSEG / (2.0 * np.pi * RATE_HZ)).astype(int)
    np.testing.assert_allclose(measurement.omega, 2.0 * np.pi * RATE_HZ * k / HALF_RATE_NPERSEG,
                               rtol=1e-12)  # fmt: skip
    assert k.size == k[-1] - k[0] + 1  # every line in the band, each alone in its bin
    options = {"fs": RATE_HZ, "window": "hann", "nperseg": HALF_RATE_NPERSEG,
               "noverlap": int(0.8 * HALF_RATE_NPERSEG), "detrend": False}  # fmt: skip
    signals = [{"delta_a": r.delta_a, "delta_r": r.delta_r, **r.outputs} for r in records]
    G = {
        (a, b): sum(signal.csd(s[a] - s[a].mean(), s[b] - s[b].mean(), **options)[1][k]
                    for s in signals)
        for a in signals[0] for b in signals[0]
    }  # fmt: skip
    gxx = np.moveaxis(np.array([[G[a, b] for b in INPUTS] for a in INPUTS]), -1, 0)
    np.testing.assert_allclose(
        measurement.estimation.input_coherence,
        np.abs(G["delta_a", "delta_r"]) ** 2
        / (G["delta_a", "delta_a"].real * G["delta_r", "delta_r"].real),
        rtol=SINGLE_PRECISION,
    )
    for name in (name for name in OUTPUTS if name != "phi"):
        gxy = np.stack([G[a, name] for a in INPUTS], axis=-1)
        expected = np.linalg.solve(gxx, gxy[..., None])[..., 0]
        for i, x in enumerate(INPUTS):
            np.testing.assert_allclose(measurement.channels[channel(name, x)].response,
                                       expected[:, i], rtol=SINGLE_PRECISION)  # fmt: skip


# -- 2. and 3. a dual-input flight: conditioned against naive ------------------------------------
@pytest.fixture(scope="module")
def dual_flights() -> list[TimeRecord]:
    """4 records of 120 s with the aileron and the partially correlated rudder at once."""
    return dual_input_records(4)


@pytest.fixture(scope="module")
def long_dual_flights() -> list[TimeRecord]:
    """8 records of 120 s of the same: half the random error of the same biases."""
    return dual_input_records(8)


def test_a_dual_input_flight_gives_both_inputs_exact_responses_within_their_stated_std(
    dual_flights,
):
    measurement = estimate_frequency_response(dual_flights)

    estimation = measurement.estimation
    assert estimation.conditioning == "multi_input" and estimation.inputs == INPUTS
    assert estimation.sources == {"delta_a": (0, 1, 2, 3), "delta_r": (0, 1, 2, 3)}
    assert set(measurement.channels) == {channel(o, i) for o in OUTPUTS for i in INPUTS}
    # the inputs' coherence is the mixing's 0.36 within its estimation scatter (larger at the
    # lowest points, of the fewest averages), separable everywhere
    coherence = estimation.input_coherence
    assert coherence.shape == measurement.omega.shape and np.all(coherence < 0.9)
    assert abs(np.median(coherence) - 0.36) < 0.05, np.median(coherence)
    assert estimation.inseparable_omega.size == 0
    assert_within_stated_std(measurement)


def test_a_longer_dual_input_flight_is_within_its_stated_std_down_to_its_lowest_point(
    long_dual_flights,
):
    """8 records of 120 s: 8 independent segments would make the longest window the whole
    record, one Hann segment per record, whose lowest point (two cycles, 0.105 rad/s) the
    airframe's spiral (+0.0083 1/s, a time constant of 120 s) biases by up to 8 stated
    standard deviations; the longest window is held to half the record."""
    measurement = estimate_frequency_response(long_dual_flights)

    assert measurement.estimation.windows_s[0] <= 60.0
    assert_within_stated_std(measurement)


def leaning_pairs(omega: np.ndarray) -> dict[str, float]:
    """Pairs whose naive ratio leaks the other input's response by at least half its own: the
    median over the grid of ``|MIXING H_other / H_own|`` (the ratio expects ``H_own + MIXING
    H_other``, both cross-spectral ratios expecting ``MIXING``)."""
    truth = exact(omega)
    lean = {}
    for c, output in enumerate(OUTPUTS):
        for i, input_name in enumerate(INPUTS):
            ratio = np.median(np.abs(MIXING * truth[c, 1 - i] / truth[c, i]))
            if ratio >= 0.5:
                lean[channel(output, input_name)] = float(ratio)
    return lean


def test_the_naive_single_input_ratio_of_the_same_flight_is_many_stated_stds_off(
    long_dual_flights,
):
    """The naive ratio's bias does not shrink with more data, its stated std does: 8 records."""
    naive = estimate_frequency_response(long_dual_flights, conditioning="single_input")
    conditioned = estimate_frequency_response(long_dual_flights)

    assert naive.estimation.conditioning == "single_input"
    lean = leaning_pairs(naive.omega)
    assert {"beta", "r", "p/delta_r", "phi/delta_r", "ay", "ay/delta_r"} <= set(lean), lean
    naive_errors, conditioned_errors = errors_by_pair(naive), errors_by_pair(conditioned)
    for name in lean:
        value, _, points, _ = naive_errors[name]
        if points >= 10:
            assert value > 3.0, (name, naive_errors[name], conditioned_errors[name])
            assert value > 3.0 * conditioned_errors[name][0], (name, conditioned_errors[name])
        else:  # the other input's leak dominates: counted as noise, it sinks the coherence
            assert points < 0.25 * naive.omega.size, (name, naive_errors[name])
    # what the naive ratio measures instead: the own response plus the other's leaked through
    # the inputs' correlation, within its stated std where it has enough usable points
    truth = exact(naive.omega)
    for c, output in enumerate(OUTPUTS):
        for i, input_name in enumerate(INPUTS):
            name = channel(output, input_name)
            z = standardized(naive, name, truth[c, i] + MIXING * truth[c, 1 - i])
            if z.size >= 2 * 20:
                assert rms(z) < 1.4 and np.max(np.abs(z)) < MAX_Z, (name, rms(z))


# -- 4. records exciting one input each, pooled ------------------------------------------------
def test_records_exciting_one_input_each_are_pooled_into_all_ten_pairs():
    rng = np.random.default_rng(4)
    size = int(120.0 * RATE_HZ)
    records = []
    for k in range(3):  # aileron alone: the rudder column absent, or recorded at trim
        aileron = AILERON * rng.standard_normal(size)
        records.append(simulate(aileron, np.zeros(size) if k == 2 else None, rng))
    for k in range(3):  # rudder alone: the aileron column at trim, or absent
        rudder = AILERON * rng.standard_normal(size)
        records.append(simulate(np.zeros(size), rudder, rng, aileron_column=k != 2))
    assert records[5].delta_a is None and records[0].delta_r is None

    measurement = estimate_frequency_response(records)

    estimation = measurement.estimation
    assert estimation.inputs == INPUTS
    assert estimation.sources == {"delta_a": (0, 1, 2), "delta_r": (3, 4, 5)}
    assert set(measurement.channels) == {channel(o, i) for o in OUTPUTS for i in INPUTS}
    assert np.all(estimation.input_coherence < 1e-20)  # never moved together
    assert_within_stated_std(measurement)


# -- 5. inseparable inputs -----------------------------------------------------------------------
def test_exactly_coordinated_inputs_are_refused_as_inseparable():
    rng = np.random.default_rng(5)
    records = []
    for _ in range(4):
        aileron = AILERON * rng.standard_normal(6000)
        records.append(simulate(aileron, 0.5 * aileron, rng))

    with pytest.raises(MeasurementError) as raised:
        estimate_frequency_response(records)

    assert raised.value.field == "records"
    assert "too correlated" in str(raised.value)


NOTCH = (3.0, 6.0)
"""rad/s: the band where the rudder's independent part is stopped (4th-order Butterworth band
stop, forward and backward: 40 dB or more from 3.3 to 5.5 rad/s), so that there the rudder is
``MIXING`` times the aileron, coherence ~1."""


def notch_flights(seed: int) -> list[TimeRecord]:
    """Four records whose rudder is ``MIXING`` times the aileron plus an independent part
    band-stopped over ``NOTCH``: inseparable inputs there, separable elsewhere."""
    rng = np.random.default_rng(seed)
    stop = signal.butter(4, np.divide(NOTCH, 2.0 * np.pi), btype="bandstop", fs=RATE_HZ,
                         output="sos")  # fmt: skip
    records = []
    for _ in range(4):
        aileron = AILERON * rng.standard_normal(6000)
        independent = signal.sosfiltfilt(stop, AILERON * rng.standard_normal(6000))
        records.append(simulate(aileron, MIXING * aileron + independent, rng))
    return records


def test_frequencies_where_the_inputs_move_together_are_left_out_and_listed():
    records = notch_flights(6)
    measurement = estimate_frequency_response(records)

    left_out = measurement.estimation.inseparable_omega
    assert left_out.size >= 3, left_out
    assert np.all((left_out > NOTCH[0]) & (left_out < NOTCH[1])), left_out
    # no estimate at the frequencies left out: the grid skips them, every channel follows it
    assert not np.isin(left_out, measurement.omega).any()
    for name, ch in measurement.channels.items():
        assert ch.response.shape == measurement.omega.shape, name
    # the longest window's input coherence there, from scipy, is above 0.9 at the nearest line
    longest = int(round(measurement.estimation.windows_s[0] * RATE_HZ))
    options = {"fs": RATE_HZ, "window": "hann", "nperseg": longest,
               "noverlap": int(0.8 * longest), "detrend": "constant"}  # fmt: skip
    sums = {
        key: sum(signal.csd(getattr(r, key[0]), getattr(r, key[1]), **options)[1] for r in records)
        for key in (("delta_a", "delta_a"), ("delta_r", "delta_r"), ("delta_a", "delta_r"))
    }
    inputs_coherence = np.abs(sums["delta_a", "delta_r"]) ** 2 / np.real(
        sums["delta_a", "delta_a"] * sums["delta_r", "delta_r"]
    )
    lines = np.rint(left_out / (2.0 * np.pi * RATE_HZ / longest)).astype(int)
    assert np.all(inputs_coherence[lines] > 0.9), inputs_coherence[lines]
    # where it is kept, the estimate is separable and matches both inputs' exact responses
    assert np.all(measurement.estimation.input_coherence <= 0.9)
    assert_within_stated_std(measurement)


def test_no_window_separates_inputs_a_longer_window_sees_move_together():
    """Ten seeds of the notch flights: inside 3-6 rad/s the rudder follows the aileron, and a
    short window's wide main lobe mixes in independent rudder power from beside the band (seed
    9 at 3.49 rad/s: input coherence 0.850 in the 10.8 s window, 0.987 and 0.999 in the 25.6 s
    and 60 s ones; its estimate, used alone, was 5.6 dB off, 9.8 stated standard deviations).
    A point a longer window finds inseparable is inseparable for the shorter ones: every point
    left out lies in the band, and no pair's largest error exceeds MAX_Z (largest 3.5 over
    the seeds; 9.8, 7.2 and 5.3 before)."""
    for seed in range(6, 16):
        measurement = estimate_frequency_response(notch_flights(seed))
        left_out = measurement.estimation.inseparable_omega
        assert np.all((left_out > NOTCH[0]) & (left_out < NOTCH[1])), (seed, left_out)
        for name, (value, largest, _, at) in errors_by_pair(measurement).items():
            assert largest < MAX_Z, (seed, name, largest, at)
            assert value <= RMS_BOUNDS[1], (seed, name, value)


def test_a_point_no_window_reaches_within_its_error_is_still_estimated():
    """Seed 7 of the notch flights: at 3.14 rad/s the longest window is inseparable and the
    next one's estimate, moved to the point along its slope, moves by more than its random
    error. The point is kept (other pairs have windows there), and this pair's estimate is that
    window's, with the move stated as bias: before, no window was left and the response was
    NaN (a 500 through the API)."""
    measurement = estimate_frequency_response(notch_flights(7))

    truth = exact(measurement.omega)
    for c, output in enumerate(OUTPUTS):
        for i, input_name in enumerate(INPUTS):
            ch = measurement.channels[channel(output, input_name)]
            assert np.all(np.isfinite(ch.response)) and np.all(np.isfinite(ch.std_magnitude_db))
            z = standardized(measurement, channel(output, input_name), truth[c, i])
            assert rms(z) <= RMS_BOUNDS[1], channel(output, input_name)


def test_a_weak_pair_beside_a_strong_one_is_not_spoiled_by_its_slope():
    """The Navion's roll to rudder lies 20 dB below its roll to aileron, whose slope across a
    point's lines leaks into it through the inputs' sample cross-spectrum; the first-order
    term is subtracted (binning._merge_error). Independent white inputs, 2,000 s at 100 Hz,
    flown periodically (the exact periodic steady state): its stated errors cover its errors
    (standardized RMS 1.84, largest 5.75 without the correction; 0.66 and 2.0 with it), and no
    pair's largest error exceeds MAX_Z."""
    model = LateralModel(NAVION.with_values(Cy_dr=0.144, Cl_dr=0.0107, Cn_dr=-0.072))
    rate, size = 100.0, 200_000
    rng = np.random.default_rng(3)
    inputs = {name: AILERON * rng.standard_normal(size) for name in INPUTS}
    inputs = {name: u - u.mean() for name, u in inputs.items()}
    y = sum(periodic_response(model, u, rate, surface=name) for name, u in inputs.items())
    noise = np.array([1e-4, 1e-3, 3e-4, 3e-4, 3e-2])[:, None] * rng.standard_normal(y.shape)
    outputs = dict(zip(OUTPUTS, y + noise, strict=True))
    record = TimeRecord(
        np.arange(size) / rate, inputs["delta_a"], outputs, delta_r=inputs["delta_r"]
    )

    measurement = estimate_frequency_response([record])

    truth = model.frequency_response(measurement.omega)
    for c, output in enumerate(OUTPUTS):
        for i, input_name in enumerate(INPUTS):
            name = channel(output, input_name)
            if name not in measurement.channels:
                continue
            z = standardized(measurement, name, truth[c, i])
            assert np.abs(z).max() < MAX_Z, name
            if name == "phi/delta_r":
                assert rms(z) <= RMS_BOUNDS[1], rms(z)


# -- 6. through the HTTP API ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def client():
    from app.main import app
    from tests.api.conftest import ASGIClient

    return ASGIClient(app)


def test_a_dual_input_record_through_the_api_answers_all_ten_channels_and_how(client):
    records = dual_input_records(2, seconds=120.0, seed=7, noise=0.5)
    body = {
        "kind": "time_history",
        "records": [
            {"t": r.t.tolist(), "delta_a": r.delta_a.tolist(), "delta_r": r.delta_r.tolist(),
             **{name: v.tolist() for name, v in r.outputs.items()}}
            for r in records
        ],
    }  # fmt: skip

    response = client.post("/v1/measurements/estimate", json=body)

    assert response.status_code == 200, response.text
    answer = response.json()
    channels = answer["measurement"]["channels"]
    assert set(channels) == {channel(o, i) for o in OUTPUTS for i in INPUTS}
    omega = np.array(answer["measurement"]["omega_rad_s"])
    estimation = answer["estimation"]
    assert estimation["conditioning"] == "multi_input"
    assert estimation["inputs"] == list(INPUTS)
    assert estimation["records_by_input"] == {"delta_a": [0, 1], "delta_r": [0, 1]}
    assert np.array(estimation["input_coherence"]).shape == omega.shape
    assert estimation["omega_rad_s"] == omega.tolist()
    assert set(estimation["multiple_coherence"]) == set(OUTPUTS)
    assert estimation["inseparable_omega_rad_s"] == []
    # the same numbers as the estimator's, and the exact responses within the stated std
    direct = estimate_frequency_response(records)
    np.testing.assert_allclose(omega, direct.omega, rtol=1e-12)
    truth = exact(omega)
    for c, output in enumerate(OUTPUTS):
        for i, input_name in enumerate(INPUTS):
            data = channels[channel(output, input_name)]
            measured = 10 ** (np.array(data["magnitude_db"]) / 20) * np.exp(
                1j * np.radians(data["phase_deg"])
            )
            np.testing.assert_allclose(
                measured,
                direct.channels[channel(output, input_name)].response,
                rtol=SINGLE_PRECISION,
            )
            ok = np.array(data["coherence"]) >= USABLE
            error = np.log(measured / truth[c, i])[ok]
            std = np.array(data["std_magnitude_db"])[ok] / DB_PER_NEPER
            assert (
                np.max(np.abs(np.concatenate([error.real, error.imag]) / np.tile(std, 2))) < MAX_Z
            )

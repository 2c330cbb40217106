"""The output-error fit against what it must do: a rudder sweep flown with a wings-leveller on
the aileron (closed loop, simulated by scipy's ``lsim`` from the model's state space), which
the frequency-domain path refuses, gives every derivative within its stated sigma at the rate
a normal distribution says; trims and biases as stated; the coloured-residual scatter against
a direct double sum over lags; and located errors."""

import numpy as np
import pytest
from scipy import signal

from app.identification.errors import MeasurementError
from app.identification.measurement import TimeRecord
from app.identification.output_error import (
    coloured_scatter,
    fit_output_error,
)
from app.identification.signals import chirp
from app.identification.spectra import estimate_frequency_response
from app.identification.trim import input_trims
from app.physics.channels import OUTPUTS
from app.physics.errors import ParameterError
from app.physics.model import LateralModel
from app.physics.state_space import realise
from app.schemas.presets import T37

TRUTH = LateralModel(T37)
RATE = 50.0  # Hz
GAINS = {"p": 0.2, "phi": 0.5}
"""The leveller: ``delta_a = -0.5 phi - 0.2 p`` (rad per rad, rad per rad/s)."""
NOISE = {"beta": 0.002, "p": 0.003, "r": 0.002, "phi": 0.003, "ay": 0.3}
"""Output noise, the outputs' units: 6 to 13 % of each output's RMS on this sweep."""
SURFACE_NOISE = 2e-5
"""Surface measurement noise, rad: it drives the open-loop simulation, whose spiral is nearly
neutral (-0.003 /s), and accumulates in phi; docs/estimation.md states its limit."""
SENSOR_BIAS = {"beta": 0.01, "p": -0.002, "r": 0.001, "phi": 0.02, "ay": 0.5}
TRIM = {"delta_a": -0.004, "delta_r": 0.01}  # rad: the surfaces' trim deflections


def closed_loop_record(seed: int, *, surface_noise: float = SURFACE_NOISE) -> TimeRecord:
    """2 s at trim, a 60 s rudder chirp 0.3-10 rad/s of 0.05 rad with the leveller on, 4 s at
    trim; outputs with sensor biases and white noise, surfaces with their trim and noise.

    The loop ``delta_a = -K x`` is closed on the model's state space and simulated by
    ``scipy.signal.lsim`` (linear interpolation of the rudder): an independent reference."""
    system = realise(TRUTH)
    A, B, C, D = system.A, system.B, system.C, system.D
    K = np.zeros((1, 4))
    K[0, 1], K[0, 3] = GAINS["p"], GAINS["phi"]
    loop = (
        A - B[:, [0]] @ K,
        B[:, [1]],
        np.vstack([C - D[:, [0]] @ K, -K]),
        np.vstack([D[:, [1]], [[0.0]]]),
    )
    quiet = np.zeros(int(2 * RATE))
    rudder = np.concatenate([quiet, chirp(0.05, (0.3, 10.0), 60.0, RATE), quiet, quiet])
    t = np.arange(rudder.size) / RATE
    _, y, _ = signal.lsim(loop, rudder, t)
    rng = np.random.default_rng(seed)
    outputs = {
        o: y[:, k] + SENSOR_BIAS[o] + NOISE[o] * rng.standard_normal(t.size)
        for k, o in enumerate(OUTPUTS)
    }
    aileron = y[:, 5] + TRIM["delta_a"] + surface_noise * rng.standard_normal(t.size)
    rudder = rudder + TRIM["delta_r"] + surface_noise * rng.standard_normal(t.size)
    return TimeRecord(t, aileron, outputs, delta_r=rudder)


def _perturbed(seed: int) -> LateralModel:
    """The truth with every derivative scaled by a random factor in ``1 +- 0.2``."""
    rng = np.random.default_rng(seed + 100)
    values = TRUTH.parameter_values()
    return TRUTH.with_values({n: v * (1 + rng.uniform(-0.2, 0.2)) for n, v in values.items()})


def test_the_frequency_domain_path_refuses_the_leveller_record() -> None:
    """Refused as too correlated, noise or none on the surfaces: what decorrelates the
    leveller's aileron from the rudder in short segments is the loop's ringing, not an
    independent input. The single-input ratios separate nothing and are given."""
    for noise in (SURFACE_NOISE, 0.0):
        with pytest.raises(MeasurementError, match="too correlated"):
            estimate_frequency_response([closed_loop_record(1, surface_noise=noise)])
    single = estimate_frequency_response([closed_loop_record(1)], conditioning="single_input")
    assert single.estimation.conditioning == "single_input"


@pytest.mark.slow
def test_leveller_record_gives_derivatives_within_two_stated_sigma_at_the_normal_rate() -> None:
    """Four noise draws, each from its own 20 % perturbed start: of the 4 x 15 default
    derivatives (all determined), about 95 % within 2 stated sigma (measured: 59 of 60), none
    beyond 3.5 sigma; a normal share below 85 % of 60 has probability below 1e-3."""
    truth = TRUTH.parameter_values()
    z = []
    for seed in range(2, 6):
        result = fit_output_error(_perturbed(seed), [closed_loop_record(seed)], time_limit_s=60)
        assert result.fit.status == "converged"
        assert len(result.fit.estimates) == 15
        for name, estimate in result.fit.estimates.items():
            assert estimate.std is not None, name
            z.append((estimate.value - truth[name]) / estimate.std)
    z = np.abs(np.array(z))
    assert np.mean(z < 2.0) >= 0.85
    assert z.max() < 3.5


def test_default_trim_is_each_records_estimate_and_said() -> None:
    """Not one sample nor a fixed first second: the trim module's estimate of each input."""
    record = closed_loop_record(7)
    result = fit_output_error(TRUTH, [record], ["Cn_r"], time_limit_s=30)
    estimated = input_trims(record.t, record.inputs)
    for name in TRIM:
        expected, found = estimated[name], result.trim_found[0][name]
        assert found.source == expected.source != "stated"
        assert result.trims[0][name] == found.value == expected.value


def test_fit_at_the_stated_trim_states_biases_noise_and_white_residuals() -> None:
    """One draw, Cn_r and Cl_p free from an 11-13 % start, the trim stated: the biases are the
    sensor biases within 4 standard errors of a mean of white noise, the noise as drawn within
    5 %, the residuals white (lag-one correlation < 0.1, coloured-residual variance within
    0.6-1.5 of the Cramer-Rao bound's). At the first second's mean instead, its error (3e-6
    rad) drives the open-loop simulation's nearly neutral spiral: phi drifts by some 1e-3 rad
    over the minute, and phi's bias is off by 9 of these standard errors."""
    record = closed_loop_record(7)
    start = TRUTH.with_values({"Cn_r": -0.12, "Cl_p": -0.5})
    result = fit_output_error(start, [record], ["Cn_r", "Cl_p"], trim=TRIM, time_limit_s=30)
    assert result.fit.status == "converged"
    n = record.t.size
    for name, residual in result.outputs.items():
        assert residual.noise_std == pytest.approx(NOISE[name], rel=0.05), name
        assert abs(residual.biases[0] - SENSOR_BIAS[name]) < 4 * NOISE[name] / np.sqrt(n), name
        assert residual.lag_one_correlation < 0.1, name
    for name, inflation in result.variance_inflation.items():
        assert 0.6 < inflation < 1.5, name
    truth = TRUTH.parameter_values()
    for name, estimate in result.fit.estimates.items():
        assert abs(estimate.value - truth[name]) < 4 * estimate.std, name


def test_stated_trim_is_used_and_said() -> None:
    record = closed_loop_record(8)
    result = fit_output_error(TRUTH, [record], ["Cn_r"], trim={"delta_a": TRIM["delta_a"]})
    assert result.trims[0]["delta_a"] == TRIM["delta_a"]
    assert result.trim_found[0]["delta_a"].source == "stated"
    assert result.trim_found[0]["delta_r"].source != "stated"


def test_coloured_scatter_matches_the_double_sum_over_lags() -> None:
    """Two records, the first with two outputs (cross-correlated), the second with one:
    ``sum_i sum_j S_i^T R(j - i) S_j``, R the biased correlation over every lag, summed
    directly."""
    rng = np.random.default_rng(3)
    runs, channels = (40, 40, 25), (2, 1)
    jacobian = rng.standard_normal((sum(runs), 3))
    residuals = signal.lfilter([1.0], [1.0, -0.7], rng.standard_normal(sum(runs)))
    expected = np.zeros((3, 3))
    blocks = np.split(np.arange(sum(runs)), np.cumsum(runs)[:-1])
    for record in ([blocks[0], blocks[1]], [blocks[2]]):
        n = record[0].size
        for a in record:
            for b in record:
                v, w = residuals[a], residuals[b]
                for i in range(n):
                    for j in range(n):
                        k = j - i
                        lag = (v[: n - k] @ w[k:] if k >= 0 else v[-k:] @ w[: n + k]) / n
                        expected += np.outer(jacobian[a[i]], jacobian[b[j]]) * lag
    got = coloured_scatter(jacobian, residuals, runs, channels)
    np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-12)


def test_errors_name_the_field() -> None:
    record = closed_loop_record(1)
    gap = dict(record.outputs)
    gap["p"] = gap["p"].copy()
    gap["p"][100] = np.nan
    with pytest.raises(MeasurementError, match="not finite") as err:
        fit_output_error(TRUTH, [TimeRecord(record.t, record.delta_a, gap, record.delta_r)])
    assert err.value.field == "records.0.p"
    with pytest.raises(ParameterError) as err:
        fit_output_error(TRUTH, [record], ["Cn_q"])
    assert err.value.field == "free.0"
    with pytest.raises(MeasurementError) as err:
        fit_output_error(TRUTH, [record], ["Cn_r"], trim={"delta_a": float("nan")})
    assert err.value.field == "trim.delta_a"


@pytest.mark.slow
def test_a_perturbed_start_reaches_the_optimum_of_the_true_start() -> None:
    """Convergence: from a 20 % start (whose misfit makes the first noise variances far from
    the noise) the fit ends where the fit from the truth ends, every estimate within 0.05 of
    its stated sigma (the optimiser's tolerances, far below the noise), for two noise draws.
    Measured: within 0.001 sigma, with the noise relaxation or without it (and from 50 %
    starts): on this record the relaxation is not what converges it; on the JSBSim leveller
    record it is (tests/importers/jsbsim_leveller_flights.py: 236 Jacobians -> 41)."""
    for seed in (2, 6):
        record = closed_loop_record(seed)
        kwargs = dict(time_limit_s=60, model_error=False)
        near = fit_output_error(TRUTH, [record], **kwargs)
        far = fit_output_error(_perturbed(seed), [record], **kwargs)
        assert far.fit.status == near.fit.status == "converged"
        for name, estimate in far.fit.estimates.items():
            reference = near.fit.estimates[name]
            assert abs(estimate.value - reference.value) < 0.05 * reference.std, name

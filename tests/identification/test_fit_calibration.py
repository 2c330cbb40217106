"""Issue 22, item 5: is the fit's stated standard error honest in any band? Over many noisy
one-shot records, ``z = (fitted - true) / stated std`` of every default-free derivative,
estimated and fitted on the default band and on two narrowed ones.

Records. The whole-airframe light twin (``tests/reference.py``), flown from trim: an aileron
record and a rudder record (the other surface held), each a logarithmic chirp 0.1 -> 12 rad/s
over 120 s, cosine-tapered over 6 s at each end, with 5 s at trim before and after, of random
start phase and amplitude (0.02 rad times U(0.7, 1.3)) per seed; output noise white, 5 % of each
output's standard deviation. The reference is independent of the service: python-control
simulates ``written_out_state_space`` with a first-order hold at 200 Hz (the input is the smooth
chirp, so the hold's error is below 0.003 dB at 12 rad/s), every fourth sample is kept (50 Hz).
The truth is then the continuous model, ``LateralModel(Aircraft(**WHOLE_AIRFRAME))``, which the
fit starts from and estimates the default derivatives of (13: :func:`default_free`).

Acceptance. If the stated covariance ``Sigma`` is right, the whitened errors ``w = L^-1
(theta_hat - theta)`` (``Sigma = L L^T``) are independent standard normal, so over ``S`` seeds
and ``P`` parameters ``sum w^2 ~ chi^2(S P)`` and the number beyond 2 is Binomial(S P, 0.0455):
their central 99 % intervals are the acceptance of :func:`test_whitened_errors_are_standard`.
The z of single parameters (what a user reads) are correlated within a seed through the
estimates' correlation ``C``: ``sum z^2`` has mean ``S P`` and variance ``2 sum_s ||C_s||_F^2``
(Isserlis), so it is taken as ``a chi^2(nu)`` with ``a = var / (2 mean)``, ``nu = mean / a``
(Satterthwaite), and the count beyond 2 as Binomial(``S P / a``, 0.0455) scaled by ``a``: the
correlation of two indicators grows with ``rho^2`` as ``z_j z_k``'s does.

Measured (``python -m reports.fit_calibration``, 30 seeds, 390 z per band,
99 % intervals in brackets; ``a`` = 2.1-2.3; the default band is 0.29-11.6 rad/s):

| band, rad/s | RMS z | beyond 2 | whitened RMS | whitened beyond |
|---|---|---|---|---|
| default | 1.11 [0.87, 1.13] | 8.2 % [1.1, 8.6] | 1.19 [0.91, 1.09] | 10.0 % [2.1, 7.4] |
| 0.3-12 | 1.02 [0.86, 1.14] | 6.4 % [1.1, 9.0] | 1.02 [0.91, 1.09] | 5.6 % [2.1, 7.4] |
| 1-8 | 0.84 [0.86, 1.14] | 3.1 % [1.2, 9.4] | 0.75 [0.91, 1.09] | 1.3 % [2.1, 7.4] |

The stated errors are not overconfident in a narrowed band: 0.3-12 rad/s is calibrated, 1-8
rad/s conservative (the errors 0.75 of the stated ones: the estimate's stated standard
deviations there are 1.2 times its errors, a truth reduced chi-square of 0.67, and the fit's
residual correlation 0.31 widens them again), and those marked expected failures. What is
wrong is a bias of the estimate that the stated errors do not cover,
the same in every seed: mean z of Cn_r -1.8, Cn_dr -1.6, Cl_da +1.2 on the default band
(-1.2, -1.5, +1.1 on 0.3-12; -0.3, -0.6, +0.5 on 1-8), against a standard error of 0.18. Its
source is the estimate, not the fit: clean records (0.1 % noise) put every channel's magnitude
0.02-0.07 dB high at 3-12 rad/s (0.14-0.29 of its stated standard deviation, the same sign
everywhere), which a fit of 60-90 points per channel adds up; with noise the bias grows (r at
20 %: +1.1 dB, one stated sigma, at 3-12 rad/s). Refitting with the weights of the fitted model
(sigma scaled by ``|H_meas / H_model|``) removes 0.1 of it at most: it is not the coherence
weighting. :func:`test_the_estimate_leaves_no_bias_in_the_derivatives` records the bias as an
expected failure on the bands that reach 12 rad/s.
"""

from functools import cache

import control
import numpy as np
import pytest
from scipy import stats

from app.identification.fit import FitResult, fit
from app.identification.measurement import TimeRecord
from app.identification.spectra import estimate_frequency_response
from app.physics.aircraft import Aircraft
from app.physics.model import LateralModel
from tests.reference import WHOLE_AIRFRAME, written_out_state_space

RATE_HZ = 50.0
FINE = 4
"""Simulation steps per recorded sample (200 Hz)."""
SEEDS = range(30)
NOISE = 0.05
"""Output noise, a fraction of each clean output's standard deviation."""
OUTPUTS = ("beta", "p", "r", "phi")
SWEEP_S, QUIET_S, TAPER_S = 120.0, 5.0, 6.0
SWEEP_RAD_S = (0.1, 12.0)
AMPLITUDE = 0.02  # rad, nominal peak
BANDS = {"default": None, "0.3-12 rad/s": (0.3, 12.0), "1-8 rad/s": (1.0, 8.0)}
BEYOND = 2.0
P_BEYOND = 2.0 * stats.norm.sf(BEYOND)  # 0.0455
LEVEL = 0.99

TRUTH = LateralModel(Aircraft(**WHOLE_AIRFRAME))
SYSTEM = control.c2d(
    control.ss(*written_out_state_space(WHOLE_AIRFRAME)), 1.0 / (FINE * RATE_HZ), "foh"
)


def sweep(t: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The tapered logarithmic chirp at times ``t`` (s), rad: random start phase, amplitude."""
    s = t - QUIET_S
    rate = np.log(SWEEP_RAD_S[1] / SWEEP_RAD_S[0]) / SWEEP_S
    phase = SWEEP_RAD_S[0] * (np.exp(rate * s) - 1.0) / rate + rng.uniform(0.0, 2.0 * np.pi)
    ramp = np.clip(np.minimum(s, SWEEP_S - s) / TAPER_S, 0.0, 1.0)
    taper = 0.5 * (1.0 - np.cos(np.pi * ramp))
    return AMPLITUDE * rng.uniform(0.7, 1.3) * taper * np.sin(phase)


def record(seed: int, surface: str) -> TimeRecord:
    """One noisy record of the chirp on ``surface`` (the other held at trim), from trim."""
    rng = np.random.default_rng([seed, surface == "delta_r"])
    t_fine = np.arange(int((SWEEP_S + 2.0 * QUIET_S) * RATE_HZ * FINE)) / (RATE_HZ * FINE)
    u = sweep(t_fine, rng)
    held = np.zeros_like(u)
    inputs = np.vstack([u, held] if surface == "delta_a" else [held, u])
    y = control.forced_response(SYSTEM, t_fine, inputs).outputs[:, ::FINE]
    t, u = t_fine[::FINE], u[::FINE]
    outputs = {
        name: y[i] + NOISE * np.std(y[i]) * rng.standard_normal(t.size)
        for i, name in enumerate(OUTPUTS)
    }
    moving = (u, None) if surface == "delta_a" else (None, u)
    return TimeRecord(t, moving[0], outputs, moving[1])


@cache
def fitted(band: str, seed: int) -> FitResult:
    """The default fit of one seed's aileron and rudder records, estimated on ``band``."""
    records = [record(seed, "delta_a"), record(seed, "delta_r")]
    return fit(TRUTH, estimate_frequency_response(records, band_rad_s=BANDS[band]))


def errors(band: str) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """Over the seeds: z ``(S, P)``, the whitened errors ``(S, P)``, each fit's correlation."""
    truth = TRUTH.parameter_values()
    z, w, correlations = [], [], []
    for seed in SEEDS:
        result = fitted(band, seed)
        error = np.array([e.value - truth[n] for n, e in result.estimates.items()])
        std = np.sqrt(np.diag(result.covariance))
        z.append(error / std)
        w.append(np.linalg.solve(np.linalg.cholesky(result.covariance), error))
        correlations.append(result.correlation)
    return np.array(z), np.array(w), correlations


def chi_square_interval(count: int, scale: float = 1.0) -> tuple[float, float]:
    """Central ``LEVEL`` interval of the RMS of ``count`` z whose ``sum z^2 ~ a chi^2(nu)``,
    ``nu = count / a`` (``a = scale``; 1: independent)."""
    tail, nu = (1.0 - LEVEL) / 2.0, count / scale
    low, high = stats.chi2.ppf([tail, 1.0 - tail], nu) * scale / count
    return float(np.sqrt(low)), float(np.sqrt(high))


def beyond_interval(count: int, scale: float = 1.0) -> tuple[float, float]:
    """Central ``LEVEL`` interval of the share of ``count`` z beyond :data:`BEYOND`: Binomial
    on ``count / scale`` effective trials."""
    tail, trials = (1.0 - LEVEL) / 2.0, count / scale
    low, high = stats.binom.ppf([tail, 1.0 - tail], np.floor(trials), P_BEYOND)
    return float(low / np.floor(trials)), float(high / np.floor(trials))


def satterthwaite_scale(correlations: list[np.ndarray]) -> float:
    """``a = var(sum z^2) / (2 mean)``: ``sum_s ||C_s||_F^2 / sum_s P``."""
    return sum(float(np.sum(c**2)) for c in correlations) / sum(c.shape[0] for c in correlations)


def summary(band: str) -> dict[str, float]:
    z, w, correlations = errors(band)
    return {
        "rms_z": float(np.sqrt(np.mean(z**2))),
        "beyond_z": float(np.mean(np.abs(z) > BEYOND)),
        "rms_w": float(np.sqrt(np.mean(w**2))),
        "beyond_w": float(np.mean(np.abs(w) > BEYOND)),
        "scale": satterthwaite_scale(correlations),
        "count": z.size,
    }


BIASED = pytest.mark.xfail(strict=True, reason="the estimate's bias: overconfident (docstring)")
CONSERVATIVE = pytest.mark.xfail(strict=True, reason="stated errors too wide in 1-8 rad/s")


@pytest.mark.slow
@pytest.mark.parametrize(
    "band",
    [
        pytest.param("default", marks=BIASED),
        "0.3-12 rad/s",
        pytest.param("1-8 rad/s", marks=CONSERVATIVE),
    ],
)
def test_whitened_errors_are_standard(band):
    """The whitened errors: RMS and share beyond 2 in their exact 99 % intervals."""
    s = summary(band)
    low, high = chi_square_interval(s["count"])
    assert low <= s["rms_w"] <= high, (s, (low, high))
    low, high = beyond_interval(s["count"])
    assert low <= s["beyond_w"] <= high, (s, (low, high))


@pytest.mark.slow
@pytest.mark.parametrize(
    "band",
    [
        pytest.param("default", marks=BIASED),  # RMS z 1.17, 10.3 % beyond 2 (interval 1.14)
        "0.3-12 rad/s",
        pytest.param("1-8 rad/s", marks=CONSERVATIVE),
    ],
)
def test_single_parameter_z_are_calibrated(band):
    """Each parameter's z: RMS near 1, share beyond 2 near 4.6 %, within the 99 % intervals
    widened for their correlation within a seed (module docstring)."""
    s = summary(band)
    low, high = chi_square_interval(s["count"], s["scale"])
    assert low <= s["rms_z"] <= high, (s, (low, high))
    low, high = beyond_interval(s["count"], s["scale"])
    assert low <= s["beyond_z"] <= high, (s, (low, high))


HIGH_MAGNITUDE = pytest.mark.xfail(
    strict=True, reason="the estimate's magnitude is biased high at 3-12 rad/s"
)


@pytest.mark.slow
@pytest.mark.parametrize(
    "band",
    [
        pytest.param("default", marks=HIGH_MAGNITUDE),
        pytest.param("0.3-12 rad/s", marks=HIGH_MAGNITUDE),
        "1-8 rad/s",
    ],
)
def test_the_estimate_leaves_no_bias_in_the_derivatives(band):
    """Each parameter's mean z over the seeds is N(0, 1/S) when unbiased: within 3.66/sqrt(S)
    (two-sided 99 % over the 39 parameter-band means, Bonferroni). 1-8 rad/s, where the
    estimate's bias is smaller, holds (largest: Cn_dr -0.64 against 0.67)."""
    z, _, _ = errors(band)
    limit = stats.norm.isf((1.0 - LEVEL) / 2.0 / (3 * z.shape[1])) / np.sqrt(z.shape[0])
    assert np.all(np.abs(z.mean(axis=0)) <= limit), (z.mean(axis=0).round(2), limit)

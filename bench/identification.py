"""The fit's benchmark (issue 4): 11 free parameters, 4 channels x 100 frequencies, beside a
naive baseline on the same problem in the same run."""

from functools import partial

import numpy as np
from scipy.optimize import least_squares

from app.identification.fit import DEFAULT_FREE_DERIVATIVES, DERIVATIVE_BOUND, fit
from app.identification.jacobian import log_response
from app.identification.measurement import FrequencyMeasurement
from app.identification.residuals import WeightedData
from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.model import LateralModel
from harness.report import Row
from harness.timing import best_of

FREE = (*DEFAULT_FREE_DERIVATIVES, "Cy_beta_v")  # 11 parameters
OMEGA = np.logspace(-1, np.log10(20.0), 100)  # rad/s
COHERENCE, AVERAGES, NOISE_SEED, START_SEED = 0.9, 20, 1, 0
PERTURBATION = 0.3  # each start value scaled by a factor in 1 +- 0.3
REPEATS = 7
FIT_GOAL_S = 0.3


def fit_rows() -> list[Row]:
    """Best of 7 repeats (``time.perf_counter``) of ``fit`` of 11 free parameters (the ten
    default derivatives and ``Cy_beta_v``) of the steady Navion to 4 channels x 100 log-spaced
    frequencies from 0.1 to 20 rad/s (synthetic data: coherence 0.9, 20 averages, seed 1), from
    a start with every free parameter off by up to 30 % (seed 0). Baseline on the same problem
    (same residuals, bounds and start): scipy ``least_squares`` (trf, ``x_scale='jac'``) with
    its default 2-point finite-difference Jacobian, one model evaluation per parameter. Both
    reach the same chi-square."""
    truth = LateralModel(NAVION)
    measurement = noisy_frequency_response(truth, OMEGA, COHERENCE, AVERAGES, NOISE_SEED)
    start = _perturbed_start(truth)
    result = fit(start, measurement, FREE)
    fit_s = best_of(partial(fit, start, measurement, FREE), REPEATS)
    baseline = _baseline(start, measurement)
    baseline_s = best_of(partial(_baseline, start, measurement), REPEATS)
    return [
        Row("fit, 11 parameters, 4 x 100 points", fit_s * 1e3, "ms", f"< {FIT_GOAL_S * 1e3:.0f} ms",
            fit_s < FIT_GOAL_S),
        Row("fit: Jacobian evaluations", result.iterations, ""),
        Row("fit: chi-square after", result.chi_square_after, ""),
        Row("baseline least_squares, finite differences", baseline_s * 1e3, "ms"),
        Row("baseline: model evaluations", baseline.nfev + baseline.njev * len(FREE), ""),
        Row("baseline: chi-square after", 2.0 * baseline.cost, ""),
        Row("baseline / fit", baseline_s / fit_s, "x"),
    ]  # fmt: skip


def _perturbed_start(truth: LateralModel) -> LateralModel:
    rng = np.random.default_rng(START_SEED)
    values = truth.parameter_values()
    factors = 1.0 + rng.uniform(-PERTURBATION, PERTURBATION, len(FREE))
    return truth.with_values({n: values[n] * f for n, f in zip(FREE, factors, strict=True)})


def _baseline(start: LateralModel, measurement: FrequencyMeasurement):
    """scipy ``least_squares`` with a finite-difference Jacobian on the fit's residuals."""
    data = WeightedData.from_measurement(measurement)
    values = start.parameter_values()

    def residuals(theta: np.ndarray) -> np.ndarray:
        values = dict(zip(FREE, theta, strict=True))
        return data.residuals(log_response(start, data.omega, values, data.pairs))

    x0 = np.array([values[name] for name in FREE])
    bounds = (-DERIVATIVE_BOUND, DERIVATIVE_BOUND)
    return least_squares(residuals, x0, bounds=bounds, method="trf", x_scale="jac")

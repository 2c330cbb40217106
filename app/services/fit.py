"""``POST /v1/fit``: the model's free parameters estimated from a measurement."""

from dataclasses import asdict
from typing import Any

import numpy as np

from app.identification.compare import compare_model
from app.identification.fit import FitResult, Prior, fit
from app.identification.held import held_statements
from app.identification.measurement import FrequencyMeasurement
from app.physics.model import LateralModel
from app.schemas.compare import comparison_data
from app.schemas.fit import FitRequest, cost_data, fitted_model

TENSION_SIGMA = 3.0
"""Estimates further than this many prior standard deviations from the prior mean are listed
in ``prior_tension``."""


def compute(request: FitRequest) -> dict[str, Any]:
    """The :class:`FitResponse` of ``request``, as plain data.

    Raises
    ------
    PhysicsError
        When a measured frequency lands on a pole of the starting model.
    """
    model = request.model.to_model()
    measurement = request.measurement.to_measurement()
    result = fit(
        model, measurement, request.free, request.to_priors(),
        max_iterations=request.max_iterations, time_limit_s=request.time_limit_s,
    )  # fmt: skip
    before = comparison_of(model, measurement)
    after = comparison_of(result.model, measurement)
    return {
        "status": result.status,
        "message": result.message,
        "iterations": result.iterations,
        "estimates": {name: asdict(e) for name, e in result.estimates.items()},
        "correlation": _correlation(result),
        "before": cost_data(before, result.chi_square_before, result.reduced_chi_square_before),
        "after": cost_data(after, result.chi_square_after, result.reduced_chi_square_after),
        "failing_bands_before": before["failing_bands"],
        "failing_bands_after": after["failing_bands"],
        "prior_tension": _tensions(result, request.to_priors()),
        "model": fitted_model(request.model, result.model),
        "noise_scale_estimated": result.noise_scale_estimated,
        "noise_variance_factor": result.noise_variance_factor,
        "degrees_of_freedom": result.degrees_of_freedom,
        "residual_correlation": result.residual.correlation,
        "assumed": held_statements(measurement),
    }


def comparison_of(model: LateralModel, measurement: FrequencyMeasurement) -> dict[str, Any]:
    """POST /v1/compare's answer for ``model``, as plain data."""
    return comparison_data(compare_model(model, measurement))


def _correlation(result: FitResult) -> dict[str, Any]:
    matrix = [[float(x) if np.isfinite(x) else None for x in row] for row in result.correlation]
    return {"names": list(result.estimates), "matrix": matrix}


def _tensions(result: FitResult, priors: dict[str, Prior]) -> list[dict[str, Any]]:
    return [
        {"parameter": name, "value": e.value, "prior_mean": priors[name].mean,
         "prior_std": priors[name].std, "sigma": e.prior_tension_sigma}
        for name, e in result.estimates.items()
        if e.prior_tension_sigma is not None and abs(e.prior_tension_sigma) > TENSION_SIGMA
    ]  # fmt: skip

"""``POST /v1/fit``: the model's free parameters estimated from a measurement."""

from dataclasses import asdict
from typing import Any

import numpy as np

from app.identification.compare import compare_model
from app.identification.fit import FitResult, Prior, fit
from app.identification.held import held_statements
from app.identification.measurement import FrequencyMeasurement
from app.identification.mode_uncertainty import fitted_modes
from app.physics.model import LateralModel
from app.schemas.compare import comparison_data
from app.schemas.fit import FitRequest, cost_data, fitted_model
from app.services.frequency_response import mode_data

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
        "correlation": correlation_data(result),
        "before": cost_data(before, result.chi_square_before, result.reduced_chi_square_before),
        "after": cost_data(after, result.chi_square_after, result.reduced_chi_square_after),
        "failing_bands_before": before["failing_bands"],
        "failing_bands_after": after["failing_bands"],
        "prior_tension": tensions(result, request.to_priors()),
        "model": fitted_model(request.model, result.model),
        "noise_scale_estimated": result.noise_scale_estimated,
        "noise_variance_factor": result.noise_variance_factor,
        "degrees_of_freedom": result.degrees_of_freedom,
        "residual_correlation": result.residual.correlation,
        "modes": modes_data(result),
        "assumed": held_statements(measurement),
    }


def modes_data(result: FitResult, field: str = "model") -> list[dict[str, Any]]:
    """The :class:`FittedModeOut` of each mode of a fit's model, as plain data (a root that
    is not finite: ``PhysicsError`` at ``field``)."""
    return [
        {
            **mode_data("fitted", u.mode, field=field),
            "natural_frequency_std_rad_s": u.natural_frequency_std_rad_s,
            "damping_ratio_std": u.damping_ratio_std,
            "time_constant_std_s": u.time_constant_std_s,
            "std_note": u.std_note,
        }
        for u in fitted_modes(result)
    ]


def comparison_of(model: LateralModel, measurement: FrequencyMeasurement) -> dict[str, Any]:
    """POST /v1/compare's answer for ``model``, as plain data."""
    return comparison_data(compare_model(model, measurement))


def correlation_data(result: FitResult) -> dict[str, Any]:
    """A :class:`~app.schemas.fit.Correlation` of the estimates, as plain data."""
    matrix = [[float(x) if np.isfinite(x) else None for x in row] for row in result.correlation]
    return {"names": list(result.estimates), "matrix": matrix}


def tensions(result: FitResult, priors: dict[str, Prior]) -> list[dict[str, Any]]:
    """The estimates beyond :data:`TENSION_SIGMA` of their prior, as plain data."""
    return [
        {"parameter": name, "value": e.value, "prior_mean": priors[name].mean,
         "prior_std": priors[name].std, "sigma": e.prior_tension_sigma}
        for name, e in result.estimates.items()
        if e.prior_tension_sigma is not None and abs(e.prior_tension_sigma) > TENSION_SIGMA
    ]  # fmt: skip

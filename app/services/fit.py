"""``POST /v1/fit``: the model's free parameters estimated from a measurement."""

from dataclasses import asdict
from typing import Any

from app.identification.compare import compare_model
from app.identification.fit import fit
from app.identification.held import held_statements
from app.identification.measurement import FrequencyMeasurement
from app.physics.model import LateralModel
from app.schemas.compare import comparison_data
from app.schemas.fit import (
    FitRequest,
    correlation_data,
    cost_data,
    fitted_model,
    modes_data,
    tensions,
)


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


def comparison_of(model: LateralModel, measurement: FrequencyMeasurement) -> dict[str, Any]:
    """POST /v1/compare's answer for ``model``, as plain data."""
    return comparison_data(compare_model(model, measurement))

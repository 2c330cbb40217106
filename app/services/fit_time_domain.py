"""``POST /v1/fit/time-domain``: the model's free parameters estimated from time histories by
output error."""

from dataclasses import asdict
from typing import Any

from app.identification.output_error import fit_output_error
from app.schemas.fit import fitted_model, priors_of
from app.schemas.fit_time_domain import TimeDomainFitRequest
from app.schemas.trim import trim_data
from app.services.fit import correlation_data, tensions


def compute(request: TimeDomainFitRequest) -> dict[str, Any]:
    """The :class:`TimeDomainFitResponse` of ``request``, as plain data.

    Raises
    ------
    PhysicsError
        A record with a gap or non-uniform time (``records.<i>.<signal>``), or a starting
        model whose response overflows over a record (``model``).
    """
    priors = priors_of(request.priors)
    trim = {str(name): value for name, value in request.trim.items()}
    result = fit_output_error(
        request.model.to_model(), [r.to_record() for r in request.records], request.free,
        priors, trim=trim, hold=request.hold, max_iterations=request.max_iterations,
        time_limit_s=request.time_limit_s,
    )  # fmt: skip
    fit = result.fit
    return {
        "status": fit.status,
        "message": fit.message,
        "iterations": fit.iterations,
        "noise_iterations": result.noise_iterations,
        "estimates": {name: asdict(e) for name, e in fit.estimates.items()},
        "correlation": correlation_data(fit),
        "chi_square_before": fit.chi_square_before,
        "chi_square_after": fit.chi_square_after,
        "reduced_chi_square_after": fit.reduced_chi_square_after,
        "degrees_of_freedom": fit.degrees_of_freedom,
        "prior_tension": tensions(fit, priors),
        "model": fitted_model(request.model, fit.model),
        "noise_scale_estimated": fit.noise_scale_estimated,
        "noise_variance_factor": fit.noise_variance_factor,
        "residual_correlation": fit.residual.correlation,
        "variance_inflation": result.variance_inflation,
        "outputs": {name: asdict(o) for name, o in result.outputs.items()},
        "trims": [dict(t) for t in result.trims],
        "trim": [{name: trim_data(t) for name, t in found.items()} for found in result.trim_found],
        "held_inputs": [list(h) for h in result.held_inputs],
        "hold": result.hold,
        "start": result.start,
        "model_error_std": dict(result.model_error_std),
    }

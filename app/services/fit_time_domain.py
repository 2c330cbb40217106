"""``POST /v1/fit/time-domain``: the model's free parameters estimated from time histories by
output error."""

from dataclasses import asdict
from typing import Any

from app.identification.output_error import fit_output_error
from app.schemas.fit import correlation_data, fitted_model, priors_of, tensions
from app.schemas.fit_time_domain import TimeDomainFitRequest
from app.schemas.trim import trim_data

CONSTANT_FLIGHT_CONDITION = (
    "One flight condition over every record: the model's airspeed, altitude and trim. The "
    "lateral model has no speed of its own, so a record that loses airspeed (a sweep through "
    "the Dutch roll bleeds it through the drag due to sideslip) has a lower Dutch-roll "
    "frequency than the model's, which the fit takes into the derivatives; no stated std "
    "includes that bias (docs/estimation.md, Time-domain output error)."
)
EXACT_SURFACES = (
    "The measured surfaces drive the model as exact inputs: their noise is not modelled, and "
    "where it is not small against their motion it biases the estimates (an open-loop "
    "simulation integrates it through a near-neutral spiral)."
)
FROM_REST = (
    "Every record starts at trim, at rest: each is simulated from zero perturbation at its "
    "first sample, so a record cut from a manoeuvre already in motion there (its outputs "
    "moving at the first sample) is misfitted; start each record in a quiet stretch (each "
    "record's trim says whether one was found)."
)
NO_PROCESS_NOISE = (
    "No process noise: the residuals are the outputs' measurement noise and model error; "
    "turbulence or a gust makes them coloured, which widens each std (Morelli and Klein) "
    "but does not remove its bias."
)


def assumptions(model_error_std: dict[str, float | None]) -> list[str]:
    """What the fit assumed that the request did not state, in words."""
    said = [CONSTANT_FLIGHT_CONDITION, FROM_REST, EXACT_SURFACES, NO_PROCESS_NOISE]
    if not model_error_std:
        said.append(
            "No model-error term: the fit or a half-record's fit did not converge within the "
            "budget, so each std is the coloured-residual bound alone."
        )
    return said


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
        "assumptions": assumptions(result.model_error_std),
    }

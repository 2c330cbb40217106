"""``POST /v1/diagnose``: which physical effect the model misses."""

from typing import Any

from app.identification.diagnose import SIGNIFICANCE, Candidate, Diagnosis, diagnose
from app.physics.effects import CATALOG
from app.schemas.compare import comparison_data
from app.schemas.diagnose import DiagnoseRequest
from app.schemas.fit import cost_data, fitted_model


def compute(request: DiagnoseRequest) -> dict[str, Any]:
    """The :class:`DiagnoseResponse` of ``request``, as plain data."""
    diagnosis = diagnose(
        request.model.to_model(), request.measurement.to_measurement(), request.free,
        request.to_priors(), effects=request.effects, time_limit_s=request.time_limit_s,
    )  # fmt: skip
    return diagnosis_data(diagnosis, request)


def diagnosis_data(d: Diagnosis, request: DiagnoseRequest) -> dict[str, Any]:
    """A :class:`Diagnosis` as plain data in the shape of :class:`DiagnoseResponse`."""
    baseline = comparison_data(d.baseline_comparison)
    return {
        "status": d.status,
        "significance_level": SIGNIFICANCE,
        "baseline": cost_data(
            baseline, d.baseline.chi_square_after, d.baseline.reduced_chi_square_after
        ),
        "failing_bands": baseline["failing_bands"],
        "noise_scale_estimated": d.baseline.noise_scale_estimated,
        "ranking": [_candidate(c) for c in d.ranking],
        "verdict": {"missing_effect": d.missing_effect, "explanation": d.explanation},
        "untried": list(d.untried),
        "inapplicable": d.inapplicable,
        "baseline_model": fitted_model(request.model, d.baseline.model),
    }


def _candidate(c: Candidate) -> dict[str, Any]:
    comparison = comparison_data(c.comparison)
    return {
        "effect": c.effect,
        "description": CATALOG[c.effect].description,
        "parameters": {n: {"value": e.value, "std": e.std} for n, e in c.parameters.items()},
        "added_parameters": c.added_parameters,
        "delta_chi_square": c.delta_chi_square,
        "statistic": c.statistic,
        "p_value": c.p_value,
        "delta_bic": c.delta_bic,
        "identifiable": c.identifiable,
        "aliases": list(c.aliases),
        "plausible": c.plausible,
        "fit_status": c.fit.status,
        "after": cost_data(comparison, c.fit.chi_square_after, c.fit.reduced_chi_square_after),
        "failing_bands_after": comparison["failing_bands"],
        "explanation": c.explanation,
    }

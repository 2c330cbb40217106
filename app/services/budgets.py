"""Compute budgets, checked before computing: the work a request asks for (evaluations of the
model: frequencies, free parameters, candidate effects, time samples) against the settings'
``MAX_COMPUTE_POINTS`` and ``MAX_IDENTIFICATION_WORK`` (README, "Limits and configuration").
Over budget is a 422 at the field that sets the work (:class:`OverBudgetError`)."""

import math
from collections.abc import Sequence

from app.config import get_settings
from app.identification.diagnose import candidates
from app.identification.fit import default_free
from app.identification.output_error import recorded_pairs
from app.schemas.diagnose import DiagnoseRequest
from app.schemas.fit import FitRequest
from app.schemas.fit_time_domain import TimeDomainFitRequest
from app.schemas.input_design import InputDesignRequest


class OverBudgetError(ValueError):
    """A request over a compute budget; ``loc``: the body's field that sets the work (a 422
    there, of type ``compute_budget``)."""

    def __init__(self, message: str, *, loc: tuple[str, ...]) -> None:
        super().__init__(message)
        self.loc = loc


def check_frequency_response_budget(points: int, models: int, pairs: int) -> None:
    """422 at ``frequency`` when ``points x models`` exceeds ``MAX_COMPUTE_POINTS``, or the
    answer's ``points x models x pairs`` exceeds ``MAX_ANSWER_POINTS``."""
    _check_budget("max_compute_points", ("frequency",), frequencies=points, models=models)
    _check_budget(
        "max_answer_points",
        ("frequency",),
        noun="answered points (4 numbers each)",
        advice="ask for fewer frequencies or models, or only the pairs you need ('pairs')",
        frequencies=points,
        models=models,
        pairs=pairs,
    )


def check_fit_budget(request: FitRequest) -> None:
    """422 at ``free`` when measured frequencies x free parameters exceeds
    ``MAX_IDENTIFICATION_WORK``."""
    _check_identification_budget(request, candidates=1)


def check_time_domain_fit_budget(request: TimeDomainFitRequest) -> None:
    """422 at ``free`` when time samples x free parameters exceeds ``MAX_IDENTIFICATION_WORK``
    (each iteration simulates every record twice per free parameter)."""
    free: Sequence[str] | None = request.free
    if free is None:
        pairs = recorded_pairs([r.to_record() for r in request.records])
        free = default_free(request.model.to_model(), pairs)
    _check_budget(
        "max_identification_work",
        ("free",),
        time_samples=sum(len(r.t) for r in request.records),
        free_parameters=max(len(free), 1),
    )


def check_input_design_budget(request: InputDesignRequest) -> None:
    """422 at ``free`` when harmonics x parameters exceeds ``MAX_IDENTIFICATION_WORK`` (the
    chirp's information needs the model's derivatives at every harmonic below Nyquist)."""
    _check_budget(
        "max_identification_work",
        ("free",),
        harmonics=round(request.duration_s * request.sample_rate_hz) // 2,
        free_parameters=max(len(request.names()), 1),
    )


def check_diagnosis_budget(request: DiagnoseRequest) -> None:
    """422 at ``free`` when measured frequencies x free parameters x candidate effects exceeds
    ``MAX_IDENTIFICATION_WORK``."""
    tried = request.effects
    if tried is None:
        tried = candidates(request.model.to_model(), request.unknown_properties())
    _check_identification_budget(request, candidates=len(tried))


def _check_identification_budget(request: FitRequest, *, candidates: int) -> None:
    measured = request.measurement.to_measurement()
    model = request.model.to_model()
    free = default_free(model, measured.channels) if request.free is None else request.free
    _check_budget(
        "max_identification_work",
        ("free",),
        frequencies=measured.omega.size,
        free_parameters=max(len(free), 1),
        candidate_effects=max(candidates, 1),
    )


def _check_budget(
    setting: str,
    loc: tuple[str, ...],
    *,
    noun: str = "evaluations",
    advice: str = "ask for fewer",
    **factors: int,
) -> None:
    limit = getattr(get_settings(), setting)
    work = math.prod(factors.values())
    if work <= limit:
        return
    terms = " x ".join(f"{value} {name.replace('_', ' ')}" for name, value in factors.items())
    message = (
        f"this request needs {terms} = {work} {noun}, over the budget "
        f"{setting.upper()}={limit}: {advice}"
    )
    raise OverBudgetError(message, loc=loc)

"""``POST /v1/diagnose``: which physical effect the model misses."""

import math
from dataclasses import asdict
from typing import Any

from app.identification.candidate import SIGNIFICANCE, Candidate
from app.identification.diagnose import Diagnosis, diagnose
from app.identification.errors import MeasurementError
from app.identification.held import held_statements
from app.identification.measurement import FrequencyMeasurement
from app.identification.records import moving_inputs
from app.physics.effects import CATALOG
from app.schemas.compare import comparison_data
from app.schemas.diagnose import DiagnoseRequest
from app.schemas.fit import cost_data, fitted_model
from app.schemas.measurement import TimeHistoryMeasurement
from app.services.fit import modes_data


def compute(request: DiagnoseRequest) -> dict[str, Any]:
    """The :class:`DiagnoseResponse` of ``request``, as plain data."""
    measurement, replicates = _measurements(request)
    diagnosis = diagnose(
        request.model.to_model(), measurement, request.free,
        request.to_priors(), effects=request.effects, replicates=replicates,
        tolerance=request.tolerance.to_tolerance(), unknown=request.unknown_properties(),
        time_limit_s=request.time_limit_s,
    )  # fmt: skip
    return diagnosis_data(diagnosis, request)


def _measurements(
    request: DiagnoseRequest,
) -> tuple[FrequencyMeasurement, list[FrequencyMeasurement]]:
    """The measurement to diagnose and its replicates: the request's, or, with
    ``replicate_records``, a time history's record 1 and its other records."""
    replicates = [m.to_measurement() for m in request.replicates]
    measured = request.measurement
    if (
        request.replicate_records
        and not replicates
        and isinstance(measured, TimeHistoryMeasurement)
    ):
        per_record = _per_record(measured)
        if per_record is not None:
            return per_record[0], per_record[1:]
    return measured.to_measurement(), replicates


def _per_record(measured: TimeHistoryMeasurement) -> list[FrequencyMeasurement] | None:
    """One estimate per record, with the measurement's options, when there are two or more
    records and each moves the same inputs (replicates of one test point: another run, another
    flight); None otherwise, or when a record alone is too short to estimate."""
    records = [r.to_record() for r in measured.records]
    moving = moving_inputs(records)
    if len(records) < 2 or any(len(used) != len(records) for used in moving.values()):
        return None
    try:
        return [measured.estimate([record]) for record in records]
    except MeasurementError:
        return None


def diagnosis_data(d: Diagnosis, request: DiagnoseRequest) -> dict[str, Any]:
    """A :class:`Diagnosis` as plain data in the shape of :class:`DiagnoseResponse`; what the
    measurement assumed (inputs held at trim) is in ``assumed`` and closes the explanation."""
    baseline = comparison_data(d.baseline_comparison)
    accepted = next((c for c in d.ranking if c.acceptable), None)
    held = held_statements(request.measurement.to_measurement())
    return {
        "status": d.status,
        "significance_level": SIGNIFICANCE,
        "baseline": cost_data(
            baseline, d.baseline.chi_square_after, d.baseline.reduced_chi_square_after
        ),
        "failing_bands": baseline["failing_bands"],
        "noise_scale_estimated": d.baseline.noise_scale_estimated,
        "misfit": {
            "reduced_chi_square": d.baseline_residual.reduced_chi_square,
            "noise_limit": d.baseline_residual.upper_limit,
            "within_noise": d.baseline_residual.within_noise,
            "residual_correlation": d.baseline_residual.correlation,
        },
        "tolerance": asdict(d.tolerance),
        "replicates": d.replicates,
        "ranking": [_candidate(c, c is accepted) for c in d.ranking],
        "verdict": {
            "missing_effect": d.missing_effect,
            "kind": d.kind,
            "findings": [asdict(f) for f in d.findings],
            "explanation": _with_held(d.explanation, held),
        },
        "untried": list(d.untried),
        "inapplicable": d.inapplicable,
        "structure": None if d.structure is None else _structure(d),
        "not_tried": d.not_tried,
        "unknown": request.unknown_properties(),
        "assumed": {**_assumed(d, request), **held},
        "baseline_model": fitted_model(request.model, d.baseline.model),
        "baseline_modes": modes_data(d.baseline),
    }


def _with_held(explanation: str, held: dict[str, str]) -> str:
    """The explanation, followed by what the measurement assumed of inputs it lacks."""
    if not held:
        return explanation
    words = "; ".join(f"{name} {statement}" for name, statement in held.items())
    return f"{explanation} The measurement assumed: {words}."


def _structure(d: Diagnosis) -> dict[str, Any]:
    """The stepwise selection's steps, and what the baseline fit did to the derivatives it
    freed: each one's shift from its given value, % and in sigma."""
    assert d.structure is not None
    s = d.structure
    shifts = []
    for name, initial in s.given_values.items():
        estimate = d.baseline.estimates[name]
        change = estimate.value - initial
        shifts.append({
            "parameter": name, "given": initial, "fitted": estimate.value,
            "percent": 100.0 * change / abs(initial) if initial else None,
            "sigma": change / estimate.std if estimate.std else None,
        })  # fmt: skip
    return {
        "chi_square_given": s.chi_square_given,
        "steps": [asdict(step) for step in s.steps],
        "derivatives": list(s.derivatives),
        "effects": list(s.effects),
        "shifts": shifts,
        "status": s.status,
    }


def _assumed(d: Diagnosis, request: DiagnoseRequest) -> dict[str, str]:
    """What the diagnosis assumed of each property the aircraft does not state, and did."""
    aircraft = request.model.aircraft
    source = "the request" + ("" if aircraft.preset is None else f" or preset {aircraft.preset!r}")
    tried = {c.effect for c in d.ranking}
    notes = {}
    for name in aircraft.unstated:
        corrections = [e for e, effect in CATALOG.items() if effect.corrects_known == name]
        head = f"not stated (by {source}): {getattr(aircraft, name):g} assumed"
        left = [e for e in corrections if e not in tried]
        if not left:
            notes[name] = f"{head}, and its correction {' and '.join(corrections)} tried"
            continue
        why = "; ".join(f"{e}: {d.not_tried.get(e, 'not reached (time limit)')}" for e in left)
        notes[name] = f"{head} and unknown, but its correction was not tried ({why})"
    return notes


def _candidate(c: Candidate, accepted: bool) -> dict[str, Any]:
    """One :class:`CandidateOut`; the modes with their sigma only for the ``accepted`` one."""
    comparison = comparison_data(c.comparison)
    r = c.relevance
    return {
        "effect": c.effect,
        "description": CATALOG[c.effect].description,
        "parameters": {n: {"value": e.value, "std": e.std} for n, e in c.parameters.items()},
        "held": list(c.held),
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
        "finding": c.finding,
        "share_of_excess": c.share_of_excess,
        "correlation_factor": c.residual.correlation_factor,
        "magnitude_change_db": r.magnitude_change_db,
        "phase_change_deg": r.phase_change_deg,
        "largest_shift": None
        if r.largest_shift is None
        else {
            "parameter": r.largest_shift,
            "percent": r.shift_percent,
            "sigma": r.shift_sigma if math.isfinite(r.shift_sigma) else None,
        },
        "undetermined": list(r.undetermined),
        "practical": r.practical,
        "replication": [asdict(x) for x in c.replication],
        "explanation": c.explanation,
        "modes": modes_data(c.fit) if accepted else None,
    }

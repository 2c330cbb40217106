"""``POST /v1/diagnose``: which physical effect the model misses."""

from typing import Any

from app.identification.diagnose import Progress, diagnose
from app.identification.errors import MeasurementError
from app.identification.measurement import FrequencyMeasurement
from app.identification.records import moving_inputs
from app.schemas.diagnose import DiagnoseRequest, diagnosis_data
from app.schemas.measurement import TimeHistoryMeasurement


def compute(request: DiagnoseRequest, progress: Progress | None = None) -> dict[str, Any]:
    """The :class:`DiagnoseResponse` of ``request``, as plain data; ``progress`` is told as
    each stage starts."""
    measurement, replicates = _measurements(request)
    diagnosis = diagnose(
        request.model.to_model(), measurement, request.free,
        request.to_priors(), effects=request.effects, replicates=replicates,
        tolerance=request.tolerance.to_tolerance(), unknown=request.unknown_properties(),
        time_limit_s=request.time_limit_s, progress=progress,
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

"""``POST /v1/compare`` and its CSV upload: how far a model is from a measurement."""

from collections.abc import Sequence
from typing import Any

from app.identification.compare import compare_model
from app.identification.csv_io import read_measurement, read_records
from app.identification.errors import MeasurementError
from app.identification.held import held_statements
from app.physics.errors import SingularFrequencyError
from app.schemas import json_text
from app.schemas.compare import CompareRequest, comparison_data
from app.schemas.errors import invalid
from app.schemas.measurement import located, measurement_data


def upload_request(
    model_json: str, files: Sequence[tuple[str, str]], options: dict[str, Any]
) -> CompareRequest:
    """The request of an upload: the model's JSON text, CSV files ``(name, text)`` (see
    :mod:`app.identification.csv_io`) and the measurement's options that were given.

    Raises
    ------
    pydantic.ValidationError
        located at ``model``, ``measurement.<file index>`` (the CSV layout) or inside the
        measurement, as for the JSON body
    """
    try:
        model = json_text.loads(model_json)
    except json_text.JSONTextError as err:
        raise invalid("CompareUpload", [(("model",), f"not valid JSON: {err}", None)]) from err
    try:
        measurement = read_measurement(files)
    except MeasurementError as err:
        raise located("CompareUpload", err) from err
    return CompareRequest.model_validate(
        {"model": model, "measurement": {**measurement, **options}}
    )


def upload_records(files: Sequence[tuple[str, str]], field: str) -> list[dict[str, Any]]:
    """The time-history records of CSV files ``(name, text)`` uploaded as form field
    ``field``; a ``pydantic.ValidationError`` located at ``<field>.<file index>``."""
    try:
        return read_records(files, field)
    except MeasurementError as err:
        raise located("StudyUpload", err) from err


def compute(request: CompareRequest) -> dict[str, Any]:
    """The :class:`CompareResponse` of ``request``, as plain data.

    Raises
    ------
    PhysicsError
        When a measured frequency lands on a pole of the model (``measurement.omega_rad_s``),
        or the model's response is zero or not finite there (``model``).
    """
    measurement = request.measurement.to_measurement()
    try:
        result = compare_model(request.model.to_model(), measurement)
    except SingularFrequencyError as err:
        raise SingularFrequencyError(str(err), field="measurement.omega_rad_s") from err
    return {
        **comparison_data(result),
        "measurement": measurement_data(measurement),
        "assumed": held_statements(measurement),
    }

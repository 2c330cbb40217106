"""``POST /v1/measurements/estimate``: frequency responses estimated from time histories."""

from typing import Any

from app.schemas.measurement import EstimateRequest, estimation_data, measurement_data


def compute(request: EstimateRequest) -> dict[str, Any]:
    """The :class:`EstimateResponse` of ``request``, as plain data."""
    measured = request.measurement.to_measurement()
    return {
        "measurement": measurement_data(measured),
        "dropped_points": measured.dropped_points,
        "estimation": estimation_data(measured),
    }

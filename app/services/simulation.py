"""``POST /v1/simulate``: a model's outputs for measured inputs."""

from typing import Any

from app.physics.simulation import simulate
from app.schemas.simulation import SimulateRequest, simulation_data


def compute(request: SimulateRequest) -> dict[str, Any]:
    """The :class:`SimulateResponse` of ``request``, as plain data."""
    record = request.to_record()
    simulation = simulate(
        request.model.to_model(), record.step, record.input_array(), hold=request.hold
    )
    return simulation_data(record, simulation, request.hold)

"""``POST /v1/simulate``: a model's outputs for measured inputs."""

from typing import Any

from app.identification.measurement import TimeRecord
from app.identification.trim import input_trims
from app.physics.simulation import simulate
from app.schemas.simulation import SimulateRequest, simulation_data


def compute(request: SimulateRequest) -> dict[str, Any]:
    """The :class:`SimulateResponse` of ``request``, as plain data: each input less its trim
    (stated, estimated, or none when the inputs are deflections already), simulated."""
    record = request.to_record()
    trims = input_trims(record.t, record.inputs, request.trim, remove=request.removes_trim)
    deflections = {name: values - trims[name].value for name, values in record.inputs.items()}
    record = TimeRecord(
        record.t, deflections.get("delta_a"), {}, delta_r=deflections.get("delta_r")
    )
    simulation = simulate(
        request.model.to_model(), record.step, record.input_array(), hold=request.hold
    )
    return simulation_data(record, simulation, request.hold, trims)

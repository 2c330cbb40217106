"""``POST /v1/verify``: a model against a measured manoeuvre."""

from typing import Any

from app.identification.verification import verdict, verify
from app.schemas.simulation import simulation_data
from app.schemas.verification import VerifyRequest, verification_data


def compute(request: VerifyRequest) -> dict[str, Any]:
    """The :class:`VerifyResponse` of ``request``, as plain data."""
    record = request.to_record()
    verification = verify(
        request.model.to_model(), record, hold=request.hold, drift=request.drift,
        remove_input_trim=request.remove_input_trim, trim=request.trim,
        weights=request.weights,
    )  # fmt: skip
    return {
        **verification_data(verification),
        "verdict": verdict(verification),
        "simulation": simulation_data(record, verification.simulation, request.hold),
    }

"""The one place where compute-core errors become HTTP responses.

Request validation converts most ``PhysicsError``s already (app/schemas); one that escapes a
route, such as a frequency landing on a pole, is a 422 in FastAPI's validation-error shape.
"""

import re

from fastapi import FastAPI, Request, status
from fastapi.responses import JSONResponse

from app.physics.errors import PhysicsError


def error_type(err: PhysicsError) -> str:
    """``SingularFrequencyError`` -> ``"singular_frequency"``."""
    name = type(err).__name__.removesuffix("Error") or "Physics"
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


async def physics_error_handler(request: Request, err: Exception) -> JSONResponse:
    """A 422 whose ``loc`` is the error's field (``"unsteady_sidewash.F"`` -> two parts)."""
    assert isinstance(err, PhysicsError)
    loc = err.field.split(".") if err.field else []
    detail = [{"loc": loc, "msg": str(err), "type": error_type(err)}]
    return JSONResponse({"detail": detail}, status_code=status.HTTP_422_UNPROCESSABLE_CONTENT)


def install(app: FastAPI) -> None:
    """Register the handlers on ``app``."""
    app.add_exception_handler(PhysicsError, physics_error_handler)

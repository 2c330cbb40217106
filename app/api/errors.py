"""The one place where errors become HTTP responses.

Request validation converts most compute-core ``PhysicsError``s already (app/schemas); one that
escapes a route, such as a frequency landing on a pole, is a 422 in FastAPI's validation-error
shape ``{"detail": [{"loc", "msg", "type"}]}``.
"""

import re

import pydantic_core
from fastapi import FastAPI, Request, Response, status
from fastapi.encoders import jsonable_encoder
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException

from app.physics.errors import PhysicsError
from app.store import StoreError


def error_type(err: PhysicsError) -> str:
    """``SingularFrequencyError`` -> ``"singular_frequency"``."""
    name = type(err).__name__.removesuffix("Error") or "Physics"
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


def unprocessable(detail: list) -> Response:
    """A 422 with ``detail``; non-finite inputs echoed in it are written as strings."""
    body = pydantic_core.to_json({"detail": detail}, inf_nan_mode="strings")
    return Response(body, status.HTTP_422_UNPROCESSABLE_CONTENT, media_type="application/json")


async def physics_error_handler(request: Request, err: Exception) -> Response:
    """A 422 whose ``loc`` is ``"body"`` and the error's field, as FastAPI locates a body's
    errors (``"unsteady_sidewash.F"`` -> ``["body", "unsteady_sidewash", "F"]``)."""
    assert isinstance(err, PhysicsError)
    loc = ["body", *err.field.split(".")] if err.field else ["body"]
    return unprocessable([{"loc": loc, "msg": str(err), "type": error_type(err)}])


async def validation_error_handler(request: Request, err: Exception) -> Response:
    """FastAPI's 422, which can also echo an input of ``Infinity`` or ``NaN``."""
    assert isinstance(err, RequestValidationError)
    return unprocessable(jsonable_encoder(err.errors()))


async def store_error_handler(request: Request, err: Exception) -> Response:
    """404 for an unknown study (or iteration), 503 when concurrent writers kept colliding."""
    code = (
        status.HTTP_404_NOT_FOUND
        if isinstance(err, LookupError)
        else status.HTTP_503_SERVICE_UNAVAILABLE
    )
    return Response(
        pydantic_core.to_json({"detail": str(err)}), code, media_type="application/json"
    )


async def http_error_handler(request: Request, err: Exception) -> Response:
    """FastAPI's answer to an HTTPException, except that a JSON body which is not UTF-8 (a
    bare 400 from FastAPI's body parsing) becomes the 422 FastAPI gives for malformed JSON."""
    assert isinstance(err, StarletteHTTPException)
    cause = err.__cause__
    if err.status_code == status.HTTP_400_BAD_REQUEST and isinstance(cause, UnicodeDecodeError):
        message = f"JSON decode error: the body is not UTF-8 ({cause.reason})"
        error = {"loc": ["body", cause.start], "msg": message, "type": "json_invalid"}
        return unprocessable([error])
    return await http_exception_handler(request, err)


def install(app: FastAPI) -> None:
    """Register the handlers on ``app``."""
    app.add_exception_handler(PhysicsError, physics_error_handler)
    app.add_exception_handler(RequestValidationError, validation_error_handler)
    app.add_exception_handler(StoreError, store_error_handler)
    app.add_exception_handler(StarletteHTTPException, http_error_handler)

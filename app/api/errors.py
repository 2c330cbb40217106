"""The one place where errors become HTTP responses.

Request validation converts most compute-core ``PhysicsError``s already (app/schemas); one that
escapes a route, such as a frequency landing on a pole, is a 422 in FastAPI's validation-error
shape ``{"detail": [{"loc", "msg", "type"}]}``.

A 422 echoes each error's ``input`` only when it is short: a number, a string of at most
:data:`MAX_INPUT_CHARS` characters or a small container as it is; a longer string or a larger
container as a string of at most that many characters (a truncated repr), so that a refused
3 MB body is not sent back.
"""

import logging
import re
import reprlib
import traceback
from pathlib import Path
from typing import Any

import pydantic_core
from fastapi import FastAPI, Request, Response, status
from fastapi.encoders import jsonable_encoder
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException

from app.physics.errors import PhysicsError
from app.services.budgets import OverBudgetError
from app.store import StoreError, StoreUnavailableError

APP_PACKAGE = Path(__file__).resolve().parent.parent
"""The ``app`` package: a ``ValueError`` raised outside it (in numpy, scipy...) is internal."""
INTERNAL_MESSAGE = (
    "these values could not be processed: they leave the computation without data to work on, "
    "or make its system singular (inputs that do not move independently, outputs that do not "
    "respond); check this field's values"
)
"""What a 422 says instead of a library's own message ("Singular matrix", "zero-size array to
reduction operation ...")."""
logger = logging.getLogger("app.errors")

MAX_INPUT_CHARS = 200
"""Longest ``input`` echoed in a 422, characters."""

_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxdict, _SHORT.maxlist, _SHORT.maxtuple = 6, 6, 8, 8
_SHORT.maxstring = _SHORT.maxother = 60


def bounded_input(value: Any) -> Any:
    """``value`` as a 422 echoes it: as it is when short, else a repr cut to
    :data:`MAX_INPUT_CHARS` characters (ending in ``...``)."""
    if value is None or isinstance(value, bool | int | float):
        return value
    if isinstance(value, str):
        return value if len(value) <= MAX_INPUT_CHARS else value[: MAX_INPUT_CHARS - 3] + "..."
    short = _SHORT.repr(value)
    if "..." not in short and len(short) <= MAX_INPUT_CHARS:
        return value  # small: echoed as JSON
    return short if len(short) <= MAX_INPUT_CHARS else short[: MAX_INPUT_CHARS - 3] + "..."


def error_type(err: PhysicsError) -> str:
    """``SingularFrequencyError`` -> ``"singular_frequency"``."""
    name = type(err).__name__.removesuffix("Error") or "Physics"
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


def unprocessable(detail: list[dict[str, Any]]) -> Response:
    """A 422 with ``detail``; non-finite inputs echoed in it are written as strings, and a lone
    surrogate in a message or an input (which UTF-8 cannot encode) as its escape ``\\udXXX``."""
    try:
        body = pydantic_core.to_json({"detail": detail}, inf_nan_mode="strings")
    except pydantic_core.PydanticSerializationError:
        body = pydantic_core.to_json({"detail": _escaped(detail)}, inf_nan_mode="strings")
    return Response(body, status.HTTP_422_UNPROCESSABLE_CONTENT, media_type="application/json")


def _escaped(value: Any) -> Any:
    """``value`` with every string's lone surrogates backslash-escaped (value is small: a
    422's bounded detail)."""
    if isinstance(value, str):
        return value.encode("utf-8", "backslashreplace").decode("utf-8")
    if isinstance(value, dict):
        return {_escaped(k): _escaped(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_escaped(v) for v in value]
    return value


async def physics_error_handler(request: Request, err: Exception) -> Response:
    """A 422 whose ``loc`` is ``"body"`` and the error's field, as FastAPI locates a body's
    errors (``"unsteady_sidewash.F"`` -> ``["body", "unsteady_sidewash", "F"]``), a list's
    index as a number (``"records.0.t"`` -> ``["body", "records", 0, "t"]``), as pydantic's."""
    assert isinstance(err, PhysicsError)
    parts = err.field.split(".") if err.field else []
    loc = ["body", *(int(part) if part.isdigit() else part for part in parts)]
    return unprocessable([{"loc": loc, "msg": str(err), "type": error_type(err)}])


async def validation_error_handler(request: Request, err: Exception) -> Response:
    """FastAPI's 422, each error's ``input`` bounded (:func:`bounded_input`); it can also echo
    an input of ``Infinity`` or ``NaN``. A malformed or refused JSON body
    (:mod:`app.schemas.json_text`) says why in its message."""
    assert isinstance(err, RequestValidationError)
    errors = [_readable(e) for e in err.errors()]
    return unprocessable(jsonable_encoder(errors))


def _readable(error: dict[str, Any]) -> dict[str, Any]:
    """One error of a 422: its ``input`` bounded, the reason of a refused JSON text (in its
    ``ctx``) in its message."""
    if "input" in error:
        error = {**error, "input": bounded_input(error["input"])}
    reason = (error.get("ctx") or {}).get("error")
    if error.get("type") == "json_invalid" and isinstance(reason, str):
        error = {**error, "msg": f"{error['msg']}: {reason}"}
    if isinstance(reason, Exception) and _internal(reason):
        logger.info("422 of a library error at %s: %r", error.get("loc"), reason)
        error = {**error, "msg": INTERNAL_MESSAGE, "ctx": {"error": INTERNAL_MESSAGE}}
    return error


def _internal(err: Exception) -> bool:
    """Whether ``err`` was raised outside the ``app`` package: a library's message, which
    speaks of its own arrays and matrices, not of the request's fields."""
    frames = traceback.extract_tb(err.__traceback__)
    return bool(frames) and not Path(frames[-1].filename).resolve().is_relative_to(APP_PACKAGE)


STORE_RETRY_AFTER_S = 5
"""``Retry-After`` of a 503 of the store, s: about a connect timeout."""


async def store_error_handler(request: Request, err: Exception) -> Response:
    """404 for an unknown study (or iteration); 503 with ``Retry-After`` when the database is
    down or hung, or concurrent writers kept colliding."""
    body = pydantic_core.to_json({"detail": str(err)})
    if isinstance(err, LookupError):
        return Response(body, status.HTTP_404_NOT_FOUND, media_type="application/json")
    if isinstance(err, StoreUnavailableError):
        logger.warning("study store unavailable: %s", err)
    return Response(
        body,
        status.HTTP_503_SERVICE_UNAVAILABLE,
        headers={"Retry-After": str(STORE_RETRY_AFTER_S)},
        media_type="application/json",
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


async def over_budget_handler(request: Request, err: Exception) -> Response:
    """FastAPI's 422 at the body's field that sets the work, of type ``compute_budget``."""
    assert isinstance(err, OverBudgetError)
    error = {"loc": ("body", *err.loc), "msg": str(err), "type": "compute_budget"}
    return await validation_error_handler(request, RequestValidationError([error]))


def install(app: FastAPI) -> None:
    """Register the handlers on ``app``."""
    app.add_exception_handler(PhysicsError, physics_error_handler)
    app.add_exception_handler(OverBudgetError, over_budget_handler)
    app.add_exception_handler(RequestValidationError, validation_error_handler)
    app.add_exception_handler(StoreError, store_error_handler)
    app.add_exception_handler(StarletteHTTPException, http_error_handler)

"""Validation errors located at a field, so that FastAPI's 422 names it.

A ``ValidationError`` raised inside a validator keeps its locations (prefixed by the location
of the value being validated), which lets a validator that checks several fields at once, or
that converts a compute-core ``PhysicsError``, point at the field responsible.
"""

from collections.abc import Iterable
from typing import Any

from pydantic import ValidationError
from pydantic_core import InitErrorDetails, PydanticCustomError

Location = tuple[str | int, ...]


def invalid(
    title: str, errors: Iterable[tuple[Location, str, Any]], *, kind: str = "value_error"
) -> ValidationError:
    """A ``ValidationError`` with one error per ``(location, message, input)``."""
    details = [
        # without a context, the message is not a template: braces in it stay as they are
        InitErrorDetails(type=PydanticCustomError(kind, message), loc=loc, input=value)
        for loc, message, value in errors
    ]
    return ValidationError.from_exception_data(title, details)

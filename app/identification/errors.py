"""Errors raised by the measurement side of the identification layer.

    PhysicsError (ValueError)           app.physics.errors
    └── MeasurementError                a measurement is malformed, or cannot resolve what is asked
        └── CsvFormatError              an uploaded CSV has a missing or unknown column, a
                                        non-numeric cell or a ragged row (names the line)

``field`` is a dotted path relative to the measurement (``"records.0.t"``,
``"channels.r.coherence"``), so that the schemas can locate the error in a request body.
"""

from typing import Any

from app.physics.errors import PhysicsError


class MeasurementError(PhysicsError):
    """A measurement that is malformed or cannot support the requested estimate; ``value`` is
    the offending value when there is one (a request's 422 echoes it as its input)."""

    def __init__(self, message: str, *, field: str | None = None, value: Any = None) -> None:
        super().__init__(message, field=field)
        self.value = value


class CsvFormatError(MeasurementError):
    """An uploaded CSV file whose layout is wrong; the message names the line (1-based)."""

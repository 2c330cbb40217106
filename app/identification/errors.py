"""Errors raised by the measurement side of the identification layer.

    PhysicsError (ValueError)           app.physics.errors
    └── MeasurementError                a measurement is malformed, or cannot resolve what is asked
        └── CsvFormatError              an uploaded CSV has a missing or unknown column, a
                                        non-numeric cell or a ragged row (names the line)

``field`` is a dotted path relative to the measurement (``"records.0.t"``,
``"channels.r.coherence"``); :meth:`MeasurementError.within` prefixes it when the measurement is
part of a larger request, so that the API can point at the exact place in the body.
"""

from app.physics.errors import PhysicsError


class MeasurementError(PhysicsError):
    """A measurement that is malformed or cannot support the requested estimate."""

    def within(self, prefix: str) -> "MeasurementError":
        """The same error with ``field`` located under ``prefix`` (e.g. ``"measurement"``)."""
        field = f"{prefix}.{self.field}" if self.field else prefix
        return type(self)(str(self), field=field)


class CsvFormatError(MeasurementError):
    """An uploaded CSV file whose layout is wrong; the message names the line (1-based)."""

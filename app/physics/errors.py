"""Errors raised by the compute core.

    PhysicsError (ValueError)
    ├── ParameterError          a parameter is unknown, duplicated or out of its bounds
    ├── EffectConflictError     two effects claim the same part of the model
    ├── SingularFrequencyError  a frequency lands on a pole of the model
    └── NotRationalError        a model has no exact state-space realisation

They inherit ``ValueError`` so that plain Python callers can catch them as such; only
``app.api`` turns them into HTTP responses.
"""


class PhysicsError(ValueError):
    """Base class of the compute core's errors."""

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field


class ParameterError(PhysicsError):
    """A parameter name is unknown or its value is outside its physical bounds."""


class EffectConflictError(PhysicsError):
    """Two effects of one model replace the same term, or one effect is listed twice."""


class SingularFrequencyError(PhysicsError):
    """``s I - A(s)`` is singular at a requested frequency (a pole on the imaginary axis)."""


class NotRationalError(PhysicsError):
    """A model has no exact finite state-space realisation (an effect not rational in ``s``, or
    one the realisation does not support); ``field`` names the effect."""

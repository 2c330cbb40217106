"""The frequencies of a request: an explicit list or a log/linear range, in rad/s or Hz."""

from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, model_validator

from app.config import get_settings
from app.schemas.aircraft import Finite, Integer, Positive
from app.schemas.errors import invalid

RANGE_FIELDS = ("start", "stop", "points")


class FrequencySpec(BaseModel):
    """Either ``omega`` (an explicit list) or ``start``, ``stop``, ``points`` and ``spacing``
    (a range, end points included); all in ``unit``. At most ``MAX_FREQUENCY_POINTS``
    (default 20000) frequencies."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"start": 0.1, "stop": 100.0, "points": 500, "spacing": "log"},
                {"omega": [1.0, 4.0, 5.0, 10.0]},
                {"start": 0.05, "stop": 3.0, "points": 200, "spacing": "linear", "unit": "Hz"},
            ]
        },
    )

    omega: list[Finite] | None = Field(
        None, description="Explicit frequencies, strictly increasing and positive, in unit."
    )
    start: Positive | None = Field(None, description="First frequency of a range, in unit.")
    stop: Positive | None = Field(None, description="Last frequency of a range, in unit.")
    points: Integer | None = Field(None, ge=2, description="Number of frequencies of a range.")
    spacing: Literal["log", "linear"] = Field(
        "log", description="Spacing of a range: logarithmic or linear."
    )
    unit: Literal["rad/s", "Hz"] = Field("rad/s", description="Unit of every frequency given.")
    _omega_rad_s: np.ndarray = PrivateAttr()

    @model_validator(mode="after")
    def _build(self) -> "FrequencySpec":
        given = [name for name in RANGE_FIELDS if getattr(self, name) is not None]
        if self.omega is not None and given:
            raise ValueError(f"give either omega or a range, not both (got omega and {given})")
        values = self._explicit() if self.omega is not None else self._range(given)
        self._omega_rad_s = values * (2.0 * np.pi if self.unit == "Hz" else 1.0)
        return self

    def _explicit(self) -> np.ndarray:
        omega = np.asarray(self.omega, dtype=float)
        _check_count(omega.size, "omega")
        if omega.size == 0:
            raise invalid("FrequencySpec", [(("omega",), "give at least one frequency", [])])
        positive = omega > 0
        if not positive.all():
            i = int(np.argmin(positive))
            raise invalid("FrequencySpec", [(("omega", i), "must be positive", float(omega[i]))])
        rising = np.diff(omega) > 0
        if not rising.all():
            i = int(np.argmin(rising)) + 1
            message = f"must be strictly increasing: {omega[i - 1]} precedes it"
            raise invalid("FrequencySpec", [(("omega", i), message, float(omega[i]))])
        return omega

    def _range(self, given: list[str]) -> np.ndarray:
        if len(given) < len(RANGE_FIELDS):
            missing = [name for name in RANGE_FIELDS if name not in given]
            message = "required for a range (or give an explicit omega list instead)"
            raise invalid("FrequencySpec", [((name,), message, None) for name in missing])
        assert self.start is not None and self.stop is not None and self.points is not None
        _check_count(self.points, "points")
        if self.start >= self.stop:
            message = f"stop={self.stop} must be greater than start={self.start}"
            raise invalid("FrequencySpec", [(("stop",), message, self.stop)])
        spaced = np.geomspace if self.spacing == "log" else np.linspace
        omega = spaced(self.start, self.stop, self.points)
        if not np.all(np.diff(omega) > 0):
            message = (
                f"{self.points} points between start={self.start} and stop={self.stop} are not "
                "distinct in double precision: widen the range or ask for fewer points"
            )
            raise invalid("FrequencySpec", [(("points",), message, self.points)])
        return omega

    def resolved(self) -> dict[str, Any]:
        """The fields that define the grid (no range options beside an explicit list)."""
        defining = ("omega",) if self.omega is not None else (*RANGE_FIELDS, "spacing")
        return self.model_dump(include={*defining, "unit"})

    def omega_rad_s(self) -> np.ndarray:
        """The frequencies, rad/s: strictly increasing, positive, finite."""
        return self._omega_rad_s


def _check_count(count: int, field: str) -> None:
    limit = get_settings().max_frequency_points
    if count > limit:
        message = f"at most {limit} frequencies per request (MAX_FREQUENCY_POINTS), got {count}"
        raise invalid("FrequencySpec", [((field,), message, count)])

"""An input's trim in a request and in an answer: stated, estimated from a quiet stretch, or
not removed (the inputs are deflections from trim already); shared by every time-domain path
(``/v1/simulate``, ``/v1/verify``)."""

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from app.identification.measurement import TimeRecord
from app.identification.trim import Trim
from app.schemas.aircraft import Finite
from app.schemas.channels import InputName
from app.schemas.errors import invalid

REMOVE_INPUT_TRIM_DESCRIPTION = (
    "Simulate each input's deflection from its trim (the aircraft at trim at the first "
    "sample): the trim stated in `trim`, else the mean of the quiet stretch before the "
    "excitation (the samples before the input first leaves its initial level by more than 5 "
    "noise standard deviations, at least max(20 samples, 0.5 s)), else, with no quiet "
    "stretch, the record's mean; the answer's `trim` says which. False: the inputs are "
    "deflections from trim already."
)

TRIM_DESCRIPTION = (
    "Per input, its trim as known, in the input's unit (rad for a surface): removed from the "
    "recorded input before the simulation; an input left out has its trim estimated (see "
    "remove_input_trim). Each must name a recorded input; with remove_input_trim false, none."
)
TrimSpec = dict[InputName, Finite] | None


def check_trim(
    title: str,
    trim: dict[str, float] | None,
    record: TimeRecord,
    remove: bool,
    at: tuple[str | int, ...],
) -> None:
    """422 at ``<at>.<input>`` when a stated trim names an input the record lacks, or when
    trims are stated but not removed (``remove_input_trim`` false)."""
    for name, value in (trim or {}).items():
        if not remove:
            message = "a trim is stated but remove_input_trim is false: drop one of them"
            raise invalid(title, [((*at, name), message, value)])
        if name not in record.inputs:
            message = f"the record has no {name} column to remove this trim from"
            raise invalid(title, [((*at, name), message, value)])


class TrimOut(BaseModel):
    """How one input's trim was found."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"value": 0.011641, "source": "quiet_stretch", "window_s": [0.0, 4.98],
                 "std_error": 3.2e-5, "note": "the mean of the 250 samples before the "
                 "excitation"}
            ]
        }
    )  # fmt: skip

    value: float = Field(description="The trim removed, in the input's unit (rad).")
    source: Literal["stated", "quiet_stretch", "record_mean", "none"] = Field(
        description="stated: by the request's trim; quiet_stretch: the mean of the samples "
        "before the excitation (from the first sample to where a 5-sample moving mean last "
        "crosses the initial level before the input departs from it by more than 5 noise "
        "standard deviations, the noise 1.4826 MAD of the first 20 samples' differences / "
        "sqrt 2); record_mean: no quiet stretch of at least max(20 samples, 0.5 s), the "
        "whole record's mean (right for an excitation about trim); none: not removed."
    )
    window_s: tuple[float, float] | None = Field(
        description="First and last sample time averaged, s (record time); null unless estimated."
    )
    std_error: float | None = Field(
        description="Standard error of the value, in its unit (rad): std / sqrt(n) widened by "
        "sqrt((1 + rho) / (1 - rho)) for the samples' lag-one correlation rho (clipped to "
        "[0, 0.98]); null when stated, not removed, or the record's mean."
    )
    note: str = Field(description="What was done, in words.")


def trim_data(trim: Trim) -> dict[str, Any]:
    """A :class:`TrimOut` as plain data."""
    return {"value": trim.value, "source": trim.source, "window_s": trim.window_s,
            "std_error": trim.std_error, "note": trim.note}  # fmt: skip

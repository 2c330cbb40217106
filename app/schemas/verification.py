"""The body and the answer of ``POST /v1/verify``: a model against a measured manoeuvre."""

from typing import Any

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, model_validator

from app.config import get_settings
from app.identification.errors import MeasurementError
from app.identification.measurement import TimeRecord
from app.identification.records import check_record
from app.identification.verification import Verification
from app.physics.channels import UNITS
from app.schemas.aircraft import Positive
from app.schemas.channels import Output
from app.schemas.errors import invalid
from app.schemas.measurement import MeasuredRecord, located
from app.schemas.model import ModelSpec
from app.schemas.simulation import EXAMPLE_INPUTS, HOLD_DESCRIPTION, Hold, SimulateResponse
from app.schemas.trim import (
    REMOVE_INPUT_TRIM_DESCRIPTION,
    TRIM_DESCRIPTION,
    TrimOut,
    TrimSpec,
    check_trim,
    trim_data,
)

EXAMPLE_RECORD: dict[str, Any] = {**EXAMPLE_INPUTS, "p": [0.0] * 5 + [0.01] * 15}


def checked_record(record: MeasuredRecord, title: str, where: str) -> TimeRecord:
    """``record`` as the identification layer's, once it can be verified against: at most
    MAX_SYNTHESIS_SAMPLES samples, uniform, with an input and a measured output.

    Raises
    ------
    pydantic.ValidationError
        At ``<where>.<signal>`` (``"verification.0.t"``), or at ``where`` without an output.
    """
    at = tuple(int(part) if part.isdigit() else part for part in where.split("."))
    limit = get_settings().max_synthesis_samples
    if len(record.t) > limit:
        message = f"at most {limit} samples (MAX_SYNTHESIS_SAMPLES), got {len(record.t)}"
        raise invalid(title, [((*at, "t"), message, len(record.t))])
    result = record.to_record()
    try:
        check_record(result, where)
    except MeasurementError as err:
        raise located(title, err) from err
    if not result.outputs:
        message = "the record needs a measured output (beta, p, r, phi or ay) to verify"
        raise invalid(title, [(at, message, None)])
    return result


class VerificationRecord(MeasuredRecord):
    """A study's verification record: a manoeuvre and, per input, its trim where it is known."""

    trim: TrimSpec = Field(
        None,
        description="Per input, its trim as known, rad: removed from the recorded input before "
        "each simulation; an input left out has its trim estimated (the quiet stretch's mean, "
        "else the record's mean), and each match says which. Each must name a recorded input.",
        examples=[{"delta_a": 0.011633}],
    )


def checked_verification(records: list[VerificationRecord], title: str) -> list[TimeRecord]:
    """Each of a study's verification records :func:`checked_record` and its stated trims
    checked (a 422 at ``verification.<i>.trim.<input>`` for an input the record lacks)."""
    checked = []
    for i, record in enumerate(records):
        result = checked_record(record, title, f"verification.{i}")
        check_trim(title, record.trim, result, True, ("verification", i, "trim"))
        checked.append(result)
    return checked


class VerifyRequest(BaseModel):
    """A model and a measured manoeuvre it was not identified from."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [{"model": {"aircraft": {"preset": "navion"}}, "record": EXAMPLE_RECORD}]
        },
    )

    model: ModelSpec = Field(description="The model, as POST /v1/fit takes it.")
    record: MeasuredRecord = Field(
        description="The manoeuvre: time, the inputs and at least one measured output, as a "
        "time-history measurement's record; at most MAX_SYNTHESIS_SAMPLES (default 100000) "
        "samples."
    )
    hold: Hold = Field("zoh", description=HOLD_DESCRIPTION)
    drift: bool = Field(
        False, description="Also estimate a linear drift of each output (besides its bias)."
    )
    remove_input_trim: bool = Field(True, description=REMOVE_INPUT_TRIM_DESCRIPTION)
    trim: TrimSpec = Field(None, description=TRIM_DESCRIPTION, examples=[{"delta_a": 0.011633}])
    weights: dict[Output, Positive] | None = Field(
        None,
        description="Weight of a squared residual per output, in the output's unit; an output "
        "left out keeps CIFER's: 1 per deg^2, (deg/s)^2 and (ft/s^2)^2, i.e. (180/pi)^2 for the "
        "angles and rates in rad, 1 for ay in ft/s^2 (1/0.3048^2 in m/s^2).",
    )
    _record: TimeRecord = PrivateAttr()

    @model_validator(mode="after")
    def _check(self) -> "VerifyRequest":
        self._record = checked_record(self.record, "VerifyRequest", "record")
        check_trim("VerifyRequest", self.trim, self._record, self.remove_input_trim, ("trim",))
        unrecorded = [name for name in self.weights or {} if name not in self._record.outputs]
        if unrecorded:
            message = (
                f"{unrecorded[0]} is weighted but the record has no {unrecorded[0]} column: "
                "weight only recorded outputs"
            )
            raise invalid("VerifyRequest", [(("weights", unrecorded[0]), message, None)])
        return self

    def to_record(self) -> TimeRecord:
        """The identification layer's record."""
        return self._record


class OutputMatch(BaseModel):
    """How one measured output matches the model's."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"bias": 0.001, "drift_per_s": 0.0, "tic": 0.08, "weight": 3282.8,
                 "unit": "rad/s", "residual": [0.0, 0.0002]}
            ]
        }
    )  # fmt: skip

    bias: float = Field(description="Measured minus simulated, estimated, in the unit.")
    drift_per_s: float = Field(
        description="Linear drift of measured minus simulated, unit per s (0 unless asked)."
    )
    tic: float = Field(
        description="Theil's inequality coefficient rms(z - y) / (rms(z) + rms(y)), 0 (perfect) "
        "to 1; y is the simulation plus bias and drift. <= 0.25-0.3: good."
    )
    weight: float = Field(description="Weight of a squared residual in Jrms, per unit^2.")
    unit: str = Field(description="Unit of the output, its bias and its residual.")
    residual: list[float] = Field(
        description="Measured minus (simulated + bias + drift), at each sample."
    )


class VerifyResponse(BaseModel):
    """The model's time-domain match to the record: Jrms, TIC per output and a verdict."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "jrms": 0.6,
                    "verdict": "Jrms = 0.6: good (CIFER's guideline: Jrms <= 1 to 2); every "
                    "output's Theil coefficient is at most 0.25 (good).",
                    "outputs": {"p": OutputMatch.model_config["json_schema_extra"]["examples"][0]},  # type: ignore[index]
                    "input_trim": {"delta_a": 0.0},
                    "trim": {"delta_a": TrimOut.model_config["json_schema_extra"]["examples"][0]},  # type: ignore[index]
                    "simulation": SimulateResponse.model_config["json_schema_extra"]["examples"][0],  # type: ignore[index]
                }
            ]
        }
    )

    jrms: float = Field(
        description="CIFER's Jrms = sqrt(mean over outputs of weight x mean squared residual); "
        "<= 1 to 2 is a good match."
    )
    verdict: str = Field(description="The match in words against the guidelines.")
    outputs: dict[str, OutputMatch] = Field(description="Each measured output's match.")
    input_trim: dict[str, float] = Field(
        description="The value removed from each input as its trim, rad."
    )
    trim: dict[str, TrimOut] = Field(
        description="Per recorded input, how its trim was found: stated, the quiet stretch's "
        "mean with its standard error, the record's mean (no quiet stretch), or not removed."
    )
    simulation: SimulateResponse = Field(
        description="The model's response to the record's inputs (from trim), with its method."
    )


def verification_data(verification: Verification) -> dict[str, Any]:
    """The match part of a :class:`VerifyResponse`, as plain data."""
    return {
        "jrms": verification.jrms,
        "outputs": {
            name: {
                "bias": f.bias,
                "drift_per_s": f.drift_per_s,
                "tic": f.tic,
                "weight": f.weight,
                "unit": UNITS[name],
                "residual": f.residual,
            }
            for name, f in verification.outputs.items()
        },  # fmt: skip
        "input_trim": verification.input_trim,
        "trim": {name: trim_data(t) for name, t in verification.trims.items()},
    }

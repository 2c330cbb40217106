"""The body and the answer of ``POST /v1/simulate``: a model's outputs for measured inputs."""

from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, model_validator

from app.config import get_settings
from app.identification.errors import MeasurementError
from app.identification.measurement import TimeRecord
from app.identification.records import check_record
from app.identification.trim import Trim
from app.physics.channels import OUTPUTS, UNITS
from app.physics.simulation import EXACT_ERROR, OVERSAMPLING, Simulation
from app.schemas.aircraft import Finite
from app.schemas.errors import invalid
from app.schemas.measurement import MeasuredRecord, located
from app.schemas.model import ModelSpec
from app.schemas.trim import (
    REMOVE_INPUT_TRIM_DESCRIPTION,
    TRIM_DESCRIPTION,
    TrimOut,
    TrimSpec,
    check_trim,
    trim_data,
)

Hold = Literal["zoh", "foh"]

HOLD_DESCRIPTION = (
    "How the inputs move between samples: zoh holds each sample until the next (a sampled "
    "command); foh joins samples by straight lines. Either way the inputs are at trim (zero) "
    "before the first sample and the state starts at trim."
)

METHODS = {
    "exact": "Exact state space of the model (channel filters in series, delays of whole "
    "samples), discretised for the input hold by the matrix exponential; exact up to round-off "
    f"(tested below {EXACT_ERROR:g} of each output's RMS against scipy.signal.lsim).",
    "fft": "The model's high-frequency state space simulated exactly, plus the rest of the "
    "response by an exponentially damped FFT convolution (zero-padded so that nothing wraps "
    f"around, {OVERSAMPLING} fine steps per sample, the spectrum interpolated between "
    "frequencies where the interpolation is shown to fit); relative_error bounds its error, "
    "from the difference with half the oversampling and the interpolation's estimated error.",
}
"""What each simulation method is, with its accuracy, in words."""

EXAMPLE_INPUTS: dict[str, Any] = {
    "t": [round(0.05 * k, 2) for k in range(20)],
    "delta_a": [0.0] * 4 + [0.02] * 6 + [-0.02] * 6 + [0.0] * 4,
}


class SimulateRequest(BaseModel):
    """A model and input time histories, uniformly sampled, with any start."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [{"model": {"aircraft": {"preset": "navion"}}, **EXAMPLE_INPUTS}]
        },
    )

    model: ModelSpec = Field(description="The model, as POST /v1/fit takes it.")
    t: list[Finite] = Field(
        description="Sample times, s, uniformly spaced (at least 16; at most "
        "MAX_SYNTHESIS_SAMPLES, default 100000)."
    )
    delta_a: list[Finite] | None = Field(
        None, description="Aileron deflection from trim, rad; left out: held at trim."
    )
    delta_r: list[Finite] | None = Field(
        None, description="Rudder deflection from trim, rad; left out: held at trim."
    )
    hold: Hold = Field("zoh", description=HOLD_DESCRIPTION)
    remove_input_trim: bool = Field(
        False,
        description=f"{REMOVE_INPUT_TRIM_DESCRIPTION} Default false here: delta_a and delta_r "
        "are taken as deflections from trim unless this is true or a trim is stated.",
    )
    trim: TrimSpec = Field(None, description=TRIM_DESCRIPTION, examples=[{"delta_a": 0.011633}])
    _record: TimeRecord = PrivateAttr()

    @model_validator(mode="after")
    def _check(self) -> "SimulateRequest":
        limit = get_settings().max_synthesis_samples
        if len(self.t) > limit:
            message = f"at most {limit} samples (MAX_SYNTHESIS_SAMPLES), got {len(self.t)}"
            raise invalid("SimulateRequest", [(("t",), message, len(self.t))])
        self._record = inputs_record(self.t, self.delta_a, self.delta_r)
        check_trim("SimulateRequest", self.trim, self._record, self.removes_trim, ("trim",))
        return self

    @property
    def removes_trim(self) -> bool:
        """Whether each input's trim is removed: asked for, or implied by a stated trim."""
        return self.remove_input_trim or bool(self.trim)

    def to_record(self) -> TimeRecord:
        """The inputs as the identification layer's record (no outputs)."""
        return self._record


def inputs_record(
    t: list[float], delta_a: list[float] | None, delta_r: list[float] | None
) -> TimeRecord:
    """A validated record of inputs only; raises a ``ValidationError`` at the bad field."""

    def floats(values: list[float] | None) -> np.ndarray | None:
        return None if values is None else np.asarray(values, dtype=float)

    record = TimeRecord(np.asarray(t, dtype=float), floats(delta_a), {}, delta_r=floats(delta_r))
    try:
        check_record(record)
    except MeasurementError as err:
        raise located("SimulateRequest", err) from err
    return record


class SimulateResponse(BaseModel):
    """The model's outputs from trim at the input's sample times."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "record": {"t": [0.0, 0.05], "delta_a": [0.0, 0.02], "p": [0.0, 0.0]},
                    "units": {"p": "rad/s"},
                    "method": "exact",
                    "accuracy": METHODS["exact"],
                    "relative_error": {"p": EXACT_ERROR},
                    "hold": "zoh",
                }
            ]
        },
    )

    record: MeasuredRecord = Field(
        description="The inputs and every simulated output, shaped as a time-history "
        "measurement's record (it can be POSTed back as one)."
    )
    units: dict[str, str] = Field(description="Unit of each signal of the record.")
    method: Literal["exact", "fft"] = Field(description="The simulation method used.")
    accuracy: str = Field(description="The method and its accuracy, in words.")
    relative_error: dict[str, float] = Field(
        description="Per output, the error bound as a fraction of the output's RMS."
    )
    hold: Hold = Field(description=HOLD_DESCRIPTION)
    trim: dict[str, TrimOut] = Field(
        default_factory=dict,
        description="Per input given, the trim removed from it before the simulation (the "
        "record's inputs are the deflections simulated): stated, the quiet stretch's mean with "
        "its standard error, the record's mean, or none (the inputs were deflections already).",
    )


def simulation_data(
    record: TimeRecord, simulation: Simulation, hold: str, trims: Mapping[str, Trim] | None = None
) -> dict[str, Any]:
    """The :class:`SimulateResponse` of a simulation of ``record``'s inputs (deflections from
    trim, rad), as plain data; ``trims``: the trim removed from each input before it."""
    signals = {"t": record.t, **record.inputs}
    signals.update({o: simulation.outputs[i] for i, o in enumerate(OUTPUTS)})
    return {
        "record": signals,
        "units": {"t": "s", **{name: UNITS[name] for name in signals if name != "t"}},
        "method": simulation.method,
        "accuracy": METHODS[simulation.method],
        "relative_error": dict(zip(OUTPUTS, map(float, simulation.relative_error), strict=True)),
        "hold": hold,
        "trim": {name: trim_data(trim) for name, trim in (trims or {}).items()},
    }

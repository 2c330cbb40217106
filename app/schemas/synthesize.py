"""The body and the answer of ``POST /v1/synthesize``: measurements made from a truth model, as
frequency responses with H1 random error or as time histories of a chirp or multisine."""

from collections.abc import Sequence
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, model_validator

from app.config import get_settings
from app.identification import signals
from app.physics.channels import STATES
from app.schemas.aircraft import Integer, Positive, Real
from app.schemas.channels import Channel
from app.schemas.errors import invalid
from app.schemas.frequency import FrequencySpec
from app.schemas.measurement import Measurement
from app.schemas.model import ModelSpec

Coherence = Annotated[Real, Field(gt=0, le=1, allow_inf_nan=False)]
NoiseStd = Annotated[Real, Field(ge=0, allow_inf_nan=False)]
Seed = Annotated[Integer, Field(ge=0, lt=2**63, description="Seed of numpy's default_rng.")]
ChannelList = Annotated[
    list[Channel],
    Field(
        default_factory=lambda: list(STATES),
        min_length=1,
        description="Channels to produce, each at most once; default all four.",
    ),
]

INPUT_EXAMPLE: dict[str, Any] = {
    "kind": "multisine",
    "amplitude_rad": 0.02,
    "band_rad_s": [0.5, 15.0],
    "duration_s": 60.0,
    "sample_rate_hz": 50.0,
}


class FrequencyResponseRecipe(BaseModel):
    """A frequency-response measurement: the truth times ``exp(eps (a + j b))``, ``a, b`` standard
    normal, ``eps = sqrt(1 - gamma^2) / (|gamma| sqrt(2 averages))`` (the H1 random error):
    ``ln|T|`` and the phase (rad) each scatter with standard deviation ``eps``."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "frequency": {"start": 0.5, "stop": 20.0, "points": 60},
                    "coherence": 0.9,
                    "averages": 20,
                    "seed": 1,
                }
            ]
        },
    )

    frequency: FrequencySpec = Field(
        default_factory=lambda: FrequencySpec(start=0.3, stop=30.0, points=100),
        description="The frequencies; default: 100 log-spaced from 0.3 to 30 rad/s.",
    )
    coherence: Coherence | list[Coherence] | dict[Channel, Coherence | list[Coherence]] = Field(
        0.95,
        description="Magnitude-squared coherence gamma^2 in (0, 1]: one number, one per "
        "frequency, or per channel either (every produced channel then needs one); 1: exact.",
    )
    coherence_model: Literal["given", "output_noise"] = Field(
        "given",
        description="given: the coherence as given; output_noise: the coherence (one number "
        "per channel) is its peak, and it falls where |T| is small relative to its peak, as "
        "white sensor noise under a flat input spectrum makes it: gamma^2 = |T|^2 / (|T|^2 + "
        "k^2), floored at 0.001.",
    )
    averages: Real = Field(
        20.0, ge=1, allow_inf_nan=False, description="Independent averages n_d behind each point."
    )
    seed: Seed = 0
    channels: ChannelList

    @model_validator(mode="after")
    def _check(self) -> "FrequencyResponseRecipe":
        _distinct(self.channels)
        n = self.frequency.omega_rad_s().size
        given = self.coherence if isinstance(self.coherence, dict) else {None: self.coherence}
        for channel, values in given.items():
            loc = ("coherence",) if channel is None else ("coherence", channel)
            if isinstance(values, list) and self.coherence_model == "output_noise":
                message = "with coherence_model 'output_noise', give one peak value per channel"
                raise invalid("FrequencyResponseRecipe", [(loc, message, None)])
            if isinstance(values, list) and len(values) != n:
                message = f"give one number or {n} values (one per frequency), got {len(values)}"
                raise invalid("FrequencyResponseRecipe", [(loc, message, len(values))])
        if isinstance(self.coherence, dict):
            missing = [c for c in self.channels if c not in self.coherence]
            if missing:
                message = f"no coherence for channels {missing}"
                raise invalid("FrequencyResponseRecipe", [(("coherence",), message, None)])
        return self


class InputRecipe(BaseModel):
    """The input flown (the aileron's, or the rudder's with ``surface``): one period of a
    periodic signal, mean removed, peak ``amplitude_rad``.

    ``multisine``: equal-amplitude harmonics of 1/duration inside the band, Schroeder phases.
    ``chirp``: a sweep from the band's lower to its upper edge over the record, cosine-tapered
    at both ends (10 % of the record) so that it repeats without a jump."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [INPUT_EXAMPLE]},
    )

    kind: Literal["chirp", "multisine"] = Field(description="The signal.")
    surface: Literal["delta_a", "delta_r"] = Field(
        "delta_a",
        description="The control flown: aileron (default) or rudder; the other is held at trim "
        "and left out of the records.",
    )
    amplitude_rad: Real = Field(
        gt=0, le=0.5, allow_inf_nan=False, description="Peak deflection of the surface, rad."
    )
    band_rad_s: tuple[Positive, Positive] = Field(
        description="Lower and upper edge of the excited band, rad/s; the lower at least one "
        "cycle per record (2 pi / duration_s), the upper below Nyquist (pi sample_rate_hz)."
    )
    duration_s: Positive = Field(description="Record length, one period of the input, s.")
    sample_rate_hz: Positive = Field(description="Samples per second, Hz.")
    sweep: Literal["linear", "logarithmic"] = Field(
        "logarithmic", description="Chirp only: instantaneous frequency linear or exponential."
    )
    _delta_a: np.ndarray = PrivateAttr()

    @model_validator(mode="after")
    def _build(self) -> "InputRecipe":
        """Make the signal; a recipe it cannot realise is an error at the field responsible."""
        band = (float(self.band_rad_s[0]), float(self.band_rad_s[1]))
        args = (self.amplitude_rad, band, self.duration_s, self.sample_rate_hz)
        try:
            _check_samples(signals.sample_count(self.duration_s, self.sample_rate_hz), 1)
            if self.kind == "chirp":
                self._delta_a = signals.chirp(*args, sweep=self.sweep)
            else:
                self._delta_a = signals.multisine(*args)
        except signals.SignalError as err:
            field = err.field or "kind"
            raise invalid("InputRecipe", [((field,), str(err), getattr(self, field))]) from err
        return self

    def delta_a(self) -> np.ndarray:
        """One period of the input, rad."""
        return self._delta_a


class SensorNoise(BaseModel):
    """Standard deviation of white Gaussian noise added to each measured output."""

    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"beta": 0.001, "p": 0.005}]}
    )

    beta: NoiseStd = Field(0.0, description="Sideslip noise, rad.")
    p: NoiseStd = Field(0.0, description="Roll-rate noise, rad/s.")
    r: NoiseStd = Field(0.0, description="Yaw-rate noise, rad/s.")
    phi: NoiseStd = Field(0.0, description="Bank-angle noise, rad.")
    ay: NoiseStd = Field(0.0, description="Lateral-acceleration noise, ft/s^2 (m/s^2 in SI).")


class TimeHistoryRecipe(BaseModel):
    """Time histories: each record one period of the truth's periodic steady-state response to
    the input (computed exactly through the frequency response and an inverse FFT, so right
    for non-rational models too), plus sensor noise; records differ only in their noise. The
    measurement's band_rad_s is the input's band when the records can resolve it (else left
    out: the estimation's default band), and its period_s the record length when there are at
    least 2 records (each a whole period, estimated exactly at the harmonics)."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "input": INPUT_EXAMPLE,
                    "noise": {"beta": 0.001, "p": 0.005, "r": 0.002, "phi": 0.002},
                    "records": 3,
                    "seed": 1,
                }
            ]
        },
    )

    input: InputRecipe = Field(description="The aileron input.")
    noise: SensorNoise = Field(default_factory=SensorNoise, description="Sensor noise.")
    records: Integer = Field(1, ge=1, description="Number of records (manoeuvres).")
    seed: Seed = 0
    channels: ChannelList

    @model_validator(mode="after")
    def _check(self) -> "TimeHistoryRecipe":
        _distinct(self.channels)
        most = get_settings().max_records
        if self.records > most:
            message = f"at most {most} records (MAX_RECORDS, as measurements accept)"
            raise invalid("TimeHistoryRecipe", [(("records",), message, self.records)])
        try:
            _check_samples(self.input.delta_a().size, self.records)
        except signals.SignalError as err:
            raise invalid("TimeHistoryRecipe", [(("records",), str(err), self.records)]) from err
        return self


class SynthesizeRequest(BaseModel):
    """A truth model and one recipe: ``frequency_response`` or ``time_history``."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "truth": {
                        "aircraft": {"preset": "navion"},
                        "effects": [{"name": "unsteady_sidewash"}],
                    },
                    "frequency_response": {"coherence": 0.9, "averages": 20, "seed": 1},
                },
                {
                    "truth": {"effects": [{"name": "time_delay", "params": {"tau": 0.05}}]},
                    "time_history": {"input": INPUT_EXAMPLE, "noise": {"p": 0.005}, "seed": 2},
                },
            ]
        },
    )

    truth: ModelSpec = Field(description="The model that makes the data (aircraft and effects).")
    frequency_response: FrequencyResponseRecipe | None = Field(
        None, description="Make a frequency-response measurement."
    )
    time_history: TimeHistoryRecipe | None = Field(None, description="Make time histories.")

    @model_validator(mode="after")
    def _one_recipe(self) -> "SynthesizeRequest":
        given = [self.frequency_response is not None, self.time_history is not None]
        if sum(given) != 1:
            message = "give exactly one of frequency_response and time_history"
            raise invalid("SynthesizeRequest", [(("frequency_response",), message, None)])
        return self


class SynthesizeResponse(BaseModel):
    """A synthetic measurement, ready to POST as the ``measurement`` of /v1/compare, /v1/fit or
    /v1/diagnose, and the truth that made it."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "measurement": {
                        "kind": "frequency_response",
                        "omega_rad_s": [5.0],
                        "channels": {
                            "r": {
                                "magnitude_db": [15.1],
                                "phase_deg": [-159.4],
                                "coherence": [0.95],
                            }
                        },
                        "averages": 20.0,
                    },
                    "truth": {
                        "aircraft": {"preset": "navion", "units": "imperial", "mass": 91.55},
                        "effects": [
                            {
                                "name": "unsteady_sidewash",
                                "params": {"F": 0.318, "G": 3.04, "H": 1.33},
                                "settings": {},
                            }
                        ],
                    },
                }
            ]
        }
    )
    measurement: Measurement
    truth: ModelSpec = Field(description="The truth, every aircraft field and parameter filled.")


def _distinct(channels: Sequence[str]) -> None:
    repeated = sorted({c for c in channels if channels.count(c) > 1})
    if repeated:
        raise invalid("channels", [(("channels",), f"listed twice: {repeated}", channels)])


def _check_samples(samples_per_record: int, records: int) -> None:
    """Raise ``SignalError`` when the records hold more than ``MAX_SYNTHESIS_SAMPLES``."""
    limit = get_settings().max_synthesis_samples
    total = samples_per_record * records
    if total > limit:
        raise signals.SignalError(
            f"{records} record(s) x {samples_per_record} samples (duration_s x sample_rate_hz) "
            f"= {total} samples exceeds the limit MAX_SYNTHESIS_SAMPLES={limit}",
            field="duration_s" if records == 1 else "records",
        )

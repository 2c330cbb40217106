"""The body and the answer of ``POST /v1/input-design``: orthogonal optimised multisines for the
next manoeuvre, with their predicted Cramer-Rao bounds beside a linear chirp's
(:mod:`app.identification.input_design`)."""

import math
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.config import get_settings
from app.identification.fit import default_free, parameter_problems
from app.identification.input_design import FLAT_SHARE, LEAD_IN_TIME_CONSTANTS, LeadIn, lead_in
from app.identification.orthogonal_multisine import CLIP_LEVEL
from app.identification.signals import sample_count
from app.physics.errors import PhysicsError
from app.schemas.aircraft import Positive, Real
from app.schemas.errors import invalid
from app.schemas.model import ModelSpec

Surface = Literal["delta_a", "delta_r"]
Amplitude = Annotated[Real, Field(ge=1e-6, le=0.5, allow_inf_nan=False)]
"""A surface peak, rad: from 1e-6 (below any actuator's resolution; smaller inputs leave the
information matrix at round-off) to 0.5 (29 deg, past any surface's travel)."""
Limit = Annotated[Real, Field(ge=1e-6, le=10.0, allow_inf_nan=False)]
"""A response limit, rad or rad/s: from 1e-6 (a tighter one scales the inputs below any
actuator's resolution) to 10 (573 deg: no limit on a lateral excursion)."""
Noise = Annotated[Real, Field(ge=1e-12, le=1e3, allow_inf_nan=False)]
"""A noise std in the output's unit: from 1e-12 (far below any sensor's resolution; its inverse
square, the weight, stays a finite double) to 1e3 (no lateral output is measured that badly)."""

DEG = 0.017453292519943295  # rad per degree

DEFAULT_BAND = (0.3, 12.0)
"""rad/s: the default band's edges, inside the record's and the sample rate's reach: the roll,
Dutch-roll and spiral dynamics of a light aircraft to a fighter lie within it."""
NYQUIST_SHARE = 0.8
"""The default band's upper edge is at most this fraction of Nyquist."""

EXAMPLE_REQUEST: dict[str, Any] = {
    "model": {"aircraft": {"preset": "t37"}},
    "free": ["Cl_p", "Cn_r", "Cl_da", "Cn_dr", "Cl_beta", "Cn_beta"],
    "inputs": ["delta_a", "delta_r"],
    "duration_s": 30.0,
    "sample_rate_hz": 25.0,
    "amplitude_rad": {"delta_a": 0.02, "delta_r": 0.02},
    "band_rad_s": [0.3, 12.0],
    "limits": {"beta": 0.1, "p": 0.5, "r": 0.3, "phi": 0.3},
    "noise": {"beta": 0.0017, "p": 0.0017, "r": 0.0017, "phi": 0.0017},
}
EXAMPLE_REQUESTS: dict[str, Any] = {
    "t37": {"summary": "Both surfaces of the T-37 for 30 s", "value": EXAMPLE_REQUEST}
}


EXAMPLE_EXCITATION: dict[str, Any] = {
    "amplitude_scale": 0.83,
    "limited_by": "phi",
    "peak": {"beta": 0.047, "p": 0.188, "r": 0.149, "phi": 0.3},
    "predicted_std": {"Cl_p": 0.0011, "Cn_r": 0.00042},
}
EXAMPLE_HARMONICS: dict[str, Any] = {
    "input": "delta_a",
    "omega_rad_s": [0.419, 0.628],
    "power_share": [0.3, 0.1],
    "relative_peak_factor": 0.97,
    "schroeder_relative_peak_factor": 1.58,
}
EXAMPLE_BOUNDS: dict[str, Any] = {
    "parameter": "Cn_r", "value": -0.139, "design_std": 0.00042, "chirp_std": 0.0007,
    "chirp_over_design": 1.68,
}  # fmt: skip


def _both_surfaces() -> list[Surface]:
    return ["delta_a", "delta_r"]


class SurfaceAmplitudes(BaseModel):
    """Peak deflection of each surface flown, rad."""

    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"delta_a": 0.02, "delta_r": 0.02}]}
    )

    delta_a: Amplitude = Field(DEG, description="Aileron peak, rad (default 1 deg).")
    delta_r: Amplitude = Field(DEG, description="Rudder peak, rad (default 1 deg).")


class ResponseLimits(BaseModel):
    """Largest excursion allowed on each output; null: no limit."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"beta": 0.1, "p": 0.5, "r": 0.3, "phi": 0.3}]},
    )

    beta: Limit | None = Field(10 * DEG, description="Largest |beta|, rad (default 10 deg).")
    p: Limit | None = Field(30 * DEG, description="Largest |p|, rad/s (default 30 deg/s).")
    r: Limit | None = Field(15 * DEG, description="Largest |r|, rad/s (default 15 deg/s).")
    phi: Limit | None = Field(30 * DEG, description="Largest |phi|, rad (default 30 deg).")


class OutputNoise(BaseModel):
    """Standard deviation of the white noise on each output to be measured, in the output's
    unit: the noise the predicted bounds assume. Null: the output is not measured."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [{"beta": 0.0017, "p": 0.0017, "r": 0.0017, "phi": 0.0017, "ay": None}]
        },
    )

    beta: Noise | None = Field(0.1 * DEG, description="Sideslip noise, rad (default 0.1 deg).")
    p: Noise | None = Field(0.1 * DEG, description="Roll-rate noise, rad/s (default 0.1 deg/s).")
    r: Noise | None = Field(0.1 * DEG, description="Yaw-rate noise, rad/s (default 0.1 deg/s).")
    phi: Noise | None = Field(0.1 * DEG, description="Bank-angle noise, rad (default 0.1 deg).")
    ay: Noise | None = Field(
        None, description="Lateral-acceleration noise, ft/s^2 (m/s^2 in SI); default null."
    )

    def measured(self) -> dict[str, float]:
        """Output -> noise std, of the measured outputs."""
        return {k: v for k, v in self.model_dump().items() if v is not None}


class InputDesignRequest(BaseModel):
    """A model, what to resolve, the surfaces to fly, and the record's length, rate, band,
    amplitudes, response limits and noise."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [EXAMPLE_REQUEST]})

    model: ModelSpec = Field(description="The model, as POST /v1/fit takes it: the assumed truth.")
    free: list[str] | None = Field(
        None,
        description="Parameters to resolve: aircraft derivatives (e.g. 'Cn_r') or "
        "'<effect>.<param>' of an effect in the model. Null: those POST /v1/fit frees by "
        "default for the responses of the inputs flown.",
    )
    inputs: list[Surface] = Field(
        default_factory=_both_surfaces,
        min_length=1,
        description="Surfaces flown, each at most once; the others are held at trim.",
    )
    duration_s: Positive = Field(description="Record length, one period of every input, s.")
    sample_rate_hz: Positive = Field(description="Samples per second of the inputs, Hz.")
    amplitude_rad: SurfaceAmplitudes = Field(
        default_factory=SurfaceAmplitudes,
        description="Peak deflection of each surface, rad, before any scaling to the limits.",
    )
    band_rad_s: tuple[Positive, Positive] | None = Field(
        None,
        description="Lower and upper edge of the candidate harmonics, rad/s: the lower at least "
        "2 pi / duration_s, the upper below Nyquist (pi sample_rate_hz). Null: from "
        f"max({DEFAULT_BAND[0]}, 2 pi / duration_s) to min({DEFAULT_BAND[1]}, "
        f"{NYQUIST_SHARE} pi sample_rate_hz); the answer states the band used.",
    )
    limits: ResponseLimits = Field(
        default_factory=ResponseLimits, description="Largest excursions allowed."
    )
    noise: OutputNoise = Field(
        default_factory=OutputNoise,
        description="White output noise of the measurement the bounds are predicted for.",
    )

    @model_validator(mode="after")
    def _check(self) -> "InputDesignRequest":
        if len(set(self.inputs)) != len(self.inputs):
            raise invalid("InputDesignRequest", [(("inputs",), "listed twice", self.inputs)])
        if not self.noise.measured():
            message = "give the noise of at least one measured output"
            raise invalid("InputDesignRequest", [(("noise",), message, None)])
        try:
            samples = sample_count(self.duration_s, self.sample_rate_hz)
        except PhysicsError as err:
            field = err.field or "duration_s"
            raise invalid("InputDesignRequest", [((field,), str(err), None)]) from err
        model = self.model.to_model()
        flown = lead_in(model, self.duration_s).periods + 1
        most = get_settings().max_synthesis_samples
        if samples * flown > most:
            message = (
                f"{samples} samples flown {flown} times (the lead-in the model's slowest mode "
                f"needs, and the record) exceed MAX_SYNTHESIS_SAMPLES={most}: shorten the "
                "record or lower the rate"
            )
            raise invalid("InputDesignRequest", [(("duration_s",), message, self.duration_s)])
        problems = parameter_problems(model, self.names(), {})
        if problems:
            raise invalid("InputDesignRequest", [(loc, msg, None) for loc, msg in problems])
        return self

    def band(self) -> tuple[float, float]:
        """The band of the candidate harmonics, rad/s (``band_rad_s`` or its default)."""
        if self.band_rad_s is not None:
            return float(self.band_rad_s[0]), float(self.band_rad_s[1])
        low = max(DEFAULT_BAND[0], 2.0 * math.pi / self.duration_s)
        return low, min(DEFAULT_BAND[1], NYQUIST_SHARE * math.pi * self.sample_rate_hz)

    def names(self) -> list[str]:
        """The parameters to resolve (``free``, or the default of the inputs' responses)."""
        if self.free is not None:
            return list(self.free)
        channels = [f"{c}/{i}" for c in self.noise.measured() for i in self.inputs]
        return list(default_free(self.model.to_model(), channels))


class ExcitationOut(BaseModel):
    """One manoeuvre: its scaling into the limits, its excursions and its predicted bounds."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_EXCITATION]})

    amplitude_scale: float = Field(
        description="Factor applied to amplitude_rad to keep every excursion within its limit "
        "(1: none was exceeded). The model is linear, so the excursions scale with it."
    )
    limited_by: str | None = Field(
        description="The output whose limit set amplitude_scale; null when it is 1."
    )
    peak: dict[str, float] = Field(
        description="Largest |beta| (rad), |p|, |r| (rad/s), |phi| (rad) when the input is "
        "flown lead_in_periods + 1 times in a row from trim (simulated), after scaling."
    )
    predicted_std: dict[str, float | None] = Field(
        description="Predicted standard deviation of each parameter, in its unit: the "
        "Cramer-Rao bound sqrt(M^-1) of the record as one period of the periodic steady state "
        "with the stated noise. Null: the record does not determine it."
    )


class HarmonicsOut(BaseModel):
    """The harmonics of one input and the share of its power at each."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_HARMONICS]})

    input: Surface = Field(description="The surface.")
    omega_rad_s: list[float] = Field(
        description="Its harmonics of 1/duration_s, rad/s (no other input has them)."
    )
    power_share: list[float] = Field(
        description="Share of the input's power at each harmonic (sums to 1; at least "
        f"{FLAT_SHARE} of it is spread evenly)."
    )
    relative_peak_factor: float = Field(
        description="(max u - min u) / (2 sqrt(2) rms u) of the designed signal (1 for one "
        "sinusoid); Morelli 2003 reports 1.0-1.1 for optimised multisines."
    )
    schroeder_relative_peak_factor: float = Field(
        description="The same for this spectrum with Schroeder's phases, before optimisation."
    )


class ParameterBoundsOut(BaseModel):
    """One parameter's predicted standard deviations, the design's beside the chirp's."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_BOUNDS]})

    parameter: str = Field(description="The parameter's name.")
    value: float = Field(description="Its value in the model, parameter's unit.")
    design_std: float | None = Field(description="Predicted std with the design, unit of value.")
    chirp_std: float | None = Field(description="Predicted std with the chirp, unit of value.")
    chirp_over_design: float | None = Field(
        description="chirp_std / design_std: above 1 where the design resolves it better."
    )


class InputDesignResponse(BaseModel):
    """The designed inputs, ready to fly, with what they are predicted to give."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "t_s": [0.0, 0.04],
                    "signals_rad": {"delta_a": [0.0, 0.0031], "delta_r": [0.0, -0.0022]},
                    "harmonics": [EXAMPLE_HARMONICS],
                    "design": EXAMPLE_EXCITATION,
                    "chirp": EXAMPLE_EXCITATION,
                    "bounds": [EXAMPLE_BOUNDS],
                    "band_rad_s": [0.3, 12.0],
                    "lead_in_periods": 1,
                    "noise": {"beta": 0.0017, "p": 0.0017, "r": 0.0017, "phi": 0.0017},
                    "assumptions": ["..."],
                }
            ]
        }
    )

    t_s: list[float] = Field(description="Sample times of one period, s, from 0.")
    signals_rad: dict[str, list[float]] = Field(
        description="Each flown surface's designed deflection at t_s, rad, after scaling; it "
        "starts and ends at 0 (trim). Orthogonal over the record: no two share a harmonic."
    )
    harmonics: list[HarmonicsOut] = Field(description="Each input's harmonics and power.")
    design: ExcitationOut = Field(description="The designed multisines.")
    chirp: ExcitationOut = Field(
        description="A linear chirp over band_rad_s on each flown surface, of the same "
        "duration and peak, all at once (the first input sweeping up, the second down), "
        "cosine-tapered (10 % of the record) and scaled into the same limits."
    )
    band_rad_s: tuple[float, float] = Field(
        description="The band of the candidate harmonics used, rad/s (given or default)."
    )
    lead_in_periods: int = Field(
        ge=1,
        description=f"Periods to fly from trim before the recorded one: {LEAD_IN_TIME_CONSTANTS:g} "
        "time constants (s) of the model's slowest stable mode, at least one, so that its "
        "transient has decayed to 5 % in the record the bounds assume periodic.",
    )
    bounds: list[ParameterBoundsOut] = Field(description="Design and chirp bounds, side by side.")
    noise: dict[str, float] = Field(
        description="The output noise std the bounds assume, in each output's unit."
    )
    assumptions: list[str] = Field(description="What the prediction assumes, in words.")


ASSUMPTIONS = (
    "The model given is the truth: the bounds and excursions are those of its parameters.",
    "The record analysed is one whole period in the periodic steady state: fly the input "
    "lead_in_periods + 1 times in a row from trim and analyse the last period (the peaks cover "
    f"all of it); the lead-in is {LEAD_IN_TIME_CONSTANTS:g} time constants of the model's "
    "slowest stable mode, at least one period (a shorter one leaves exp(-lead-in / time "
    "constant) of that mode's transient in the record, which the bounds do not include).",
    "White Gaussian output noise of the stated std, independent between outputs; no "
    "turbulence; the surfaces move exactly as commanded (zero-order hold of the samples).",
    f"Peak factor optimised by time-frequency swapping (clipping at {CLIP_LEVEL} of the "
    "extremes) from Schroeder's phases.",
)
"""What every answer states it assumed."""


def lead_in_statement(settling: LeadIn, duration_s: float) -> str:
    """The lead-in in words: the mode it waits for and, when that is long, the alternative."""
    if settling.mode is None:
        return "The model has no stable mode: its record cannot reach a periodic steady state."
    words = (
        f"Lead-in: {settling.periods} period(s), {settling.periods * duration_s:.4g} s, for the "
        f"{settling.mode.replace('_', ' ')} mode (time constant {settling.time_constant_s:.3g} "
        "s) to settle to 5 %."
    )
    if settling.periods == 1:
        return words
    return (
        f"{words} Flown with less, the record keeps part of that transient: fit it in the "
        "time domain (POST /v1/fit/time-domain), which starts from trim and needs no steady "
        "state, rather than as one period of the steady state."
    )

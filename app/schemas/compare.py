"""The body and the answer of ``POST /v1/compare``: how far a model is from a measurement, and
where it fails.

J is the coherence-weighted cost of flight-test practice (Tischler and Remple):
``J = (20/n) sum W_gamma [dB^2 + 0.01745 deg^2]``, ``W_gamma = (1.58 (1 - exp(-gamma^2)))^2``,
over the points of coherence >= 0.6; the overall J is the mean of the channel Js. J <= 100 is
usually taken as acceptable, J <= 50 as nearly indistinguishable from the data. Residuals and
errors are model minus measurement.
"""

from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.identification.compare import ChannelComparison, Comparison, FailingBand
from app.schemas.channels import AnswerChannel
from app.schemas.measurement import (
    EXAMPLE_FREQUENCY_RESPONSE,
    FrequencyResponseMeasurement,
    Measurement,
    check_inputs_recorded,
)
from app.schemas.model import ModelSpec

EXAMPLE_SUMMARY: dict[str, Any] = {
    "J": 12.3,
    "rms_magnitude_db": 0.6,
    "rms_phase_deg": 3.1,
    "points": 180,
}
EXAMPLE_MAX_ERROR: dict[str, Any] = {
    "omega_rad_s": 4.9,
    "magnitude_db": 1.4,
    "phase_deg": -3.0,
    "weighted": 2.1,
}
EXAMPLE_RESIDUALS: dict[str, Any] = {
    "omega_rad_s": [4.9],
    "magnitude_db": [1.4],
    "phase_deg": [-3.0],
    "used": [True],
    "sigma_magnitude_db": [0.37],
    "sigma_phase_deg": [2.5],
}
EXAMPLE_CHANNEL: dict[str, Any] = {
    "J": 30.1,
    "rms_magnitude_db": 0.9,
    "rms_phase_deg": 2.2,
    "points": 45,
    "max_error": EXAMPLE_MAX_ERROR,
    "residuals": EXAMPLE_RESIDUALS,
}
EXAMPLE_BAND: dict[str, Any] = {
    "channel": "r",
    "start_rad_s": 4.4,
    "stop_rad_s": 5.5,
    "share_of_J": 0.07,
    "magnitude_error_db": 1.4,
    "phase_error_deg": -3.0,
    "magnitude_peak_db": 1.9,
    "phase_peak_deg": -5.2,
    "magnitude_significant": True,
    "phase_significant": True,
    "mode": "dutch_roll",
    "mode_frequency_rad_s": 4.89,
    "description": "r/delta_a: magnitude 1.4 dB too high and phase 3 deg too low between 4.4 "
    "and 5.5 rad/s, around the Dutch-roll frequency (4.9 rad/s)",
}

EXAMPLE_REQUESTS: dict[str, Any] = {
    "frequency_response": {
        "summary": "The steady Navion against a measured yaw-rate response",
        "value": {
            "model": {"aircraft": {"preset": "navion"}},
            "measurement": EXAMPLE_FREQUENCY_RESPONSE,
        },
    },
}


class CompareRequest(BaseModel):
    """A model and a measurement (a frequency response, or time histories to estimate it)."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [e["value"] for e in EXAMPLE_REQUESTS.values()]},
    )

    model: ModelSpec = Field(description="The model: aircraft and effects.")
    measurement: Measurement

    @model_validator(mode="after")
    def _check_recorded(self) -> "CompareRequest":
        controlled = self.model.to_model().aircraft.controlled_inputs
        check_inputs_recorded("CompareRequest", self.measurement, controlled)
        return self


class Summary(BaseModel):
    """The comparison over every channel."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_SUMMARY]})

    J: float = Field(description="Mean of the channel costs J (dimensionless).")
    rms_magnitude_db: float = Field(description="RMS magnitude residual, every used point, dB.")
    rms_phase_deg: float = Field(description="RMS phase residual, every used point, deg.")
    points: int = Field(description="Points used (coherence >= 0.6), all channels.")


class MaxError(BaseModel):
    """The point that contributes most to a channel's J."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_MAX_ERROR]})

    omega_rad_s: float = Field(description="Its frequency, rad/s.")
    magnitude_db: float = Field(description="Magnitude residual there, dB.")
    phase_deg: float = Field(description="Phase residual there, deg.")
    weighted: float = Field(description="Its weighted error W_gamma [dB^2 + 0.01745 deg^2].")


class Residuals(BaseModel):
    """Residuals at every frequency of the measurement, for plotting."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_RESIDUALS]})

    omega_rad_s: list[float] = Field(description="Frequencies, rad/s.")
    magnitude_db: list[float] = Field(description="Magnitude residual, dB.")
    phase_deg: list[float] = Field(description="Phase residual, deg, wrapped into [-180, 180).")
    used: list[bool] = Field(description="False where the coherence is below 0.6 (dropped).")
    sigma_magnitude_db: list[float] = Field(
        description="The measurement's standard deviation of the magnitude, dB."
    )
    sigma_phase_deg: list[float] = Field(
        description="The measurement's standard deviation of the phase, deg."
    )


class ChannelResult(BaseModel):
    """One channel's comparison."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_CHANNEL]})

    J: float = Field(description="The channel's cost (dimensionless).")
    rms_magnitude_db: float = Field(description="RMS magnitude residual, used points, dB.")
    rms_phase_deg: float = Field(description="RMS phase residual, used points, deg.")
    points: int = Field(description="Points used (coherence >= 0.6).")
    max_error: MaxError = Field(description="The point of largest weighted error.")
    residuals: Residuals = Field(description="Residuals at every frequency.")


class FailingBandOut(BaseModel):
    """A run of frequencies where one channel's error exceeds the measurement's noise."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_BAND]})

    channel: AnswerChannel = Field(description="The channel.")
    start_rad_s: float = Field(description="First frequency of the band, rad/s.")
    stop_rad_s: float = Field(description="Last frequency of the band, rad/s.")
    share_of_J: float = Field(description="Fraction of the overall J from the band's points.")
    magnitude_error_db: float = Field(description="Mean magnitude residual in the band, dB.")
    phase_error_deg: float = Field(description="Mean phase residual in the band, deg.")
    magnitude_peak_db: float = Field(description="Largest magnitude residual in the band, dB.")
    phase_peak_deg: float = Field(description="Largest phase residual in the band, deg.")
    magnitude_significant: bool = Field(description="The magnitude error alone exceeds noise.")
    phase_significant: bool = Field(description="The phase error alone exceeds noise.")
    mode: Literal["roll", "spiral", "dutch_roll", "roll_spiral", "directional"] | None = Field(
        description="The model's mode whose frequency lies in the band or within 25 % of it."
    )
    mode_frequency_rad_s: float | None = Field(
        description="That mode's natural frequency (|eigenvalue| of a real root), rad/s."
    )
    description: str = Field(description="One sentence for a person.")


class CompareResponse(BaseModel):
    """How far the model is from the measurement, per channel and overall, and where it fails."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "overall": EXAMPLE_SUMMARY,
                    "channels": {"r": EXAMPLE_CHANNEL},
                    "failing_bands": [EXAMPLE_BAND],
                    "dropped_points": {"r": 3},
                    "noise_source": "averages",
                    "verdict": "The model departs from the measurement beyond its noise in 1 "
                    "band; the largest (7% of J): r/delta_a: ...; J = 12.3, nearly "
                    "indistinguishable by the usual criterion (J <= 50).",
                    "measurement": EXAMPLE_FREQUENCY_RESPONSE,
                }
            ]
        }
    )

    overall: Summary = Field(description="Over every channel.")
    channels: dict[AnswerChannel, ChannelResult] = Field(description="Per measured channel.")
    failing_bands: list[FailingBandOut] = Field(
        description="Bands where the error exceeds the noise, largest share of J first; a run "
        "of at least 3 consecutive used points each beyond the 99 % point of its noise "
        "(chi-square, 2 degrees of freedom; F when the noise scale is estimated), runs at most "
        "3 points apart joined. Empty: the model matches within noise."
    )
    dropped_points: dict[AnswerChannel, int] = Field(
        description="Per channel, points left out for coherence below 0.6."
    )
    noise_source: Literal["averages", "given", "residuals", "mixed"] = Field(
        description="Where the noise level came from: the coherence and averages (H1 random "
        "error), the measurement's standard deviations, or the residuals (averages unknown; "
        "a misfit spread evenly over the band then looks like noise); mixed across channels."
    )
    verdict: str = Field(description="One sentence: within noise or not, and J's verdict.")
    measurement: FrequencyResponseMeasurement = Field(
        description="The measurement compared (estimated, when time histories were given)."
    )
    assumed: dict[str, str] = Field(
        default_factory=dict,
        description="What the service assumed of the measurement: per input a time-history "
        "record lacks, held at trim (zero deflection from trim, rad) where it lacks it, as the "
        "request states (measurement.held); empty for a measured frequency response or "
        "records holding both inputs.",
        examples=[
            {
                "delta_a": "not recorded in record(s) 0: held at trim (zero deflection "
                "from trim) throughout, as the request states (held)"
            }
        ],
    )


def comparison_data(result: Comparison) -> dict[str, Any]:
    """A :class:`Comparison` as plain data in the shape of :class:`CompareResponse`."""
    return {
        "overall": {
            "J": result.J,
            "rms_magnitude_db": result.rms_magnitude_db,
            "rms_phase_deg": result.rms_phase_deg,
            "points": sum(int(c.used.sum()) for c in result.channels.values()),
        },
        "channels": {n: _channel(result.omega, c) for n, c in result.channels.items()},
        "failing_bands": [_band(b) for b in result.failing_bands],
        "dropped_points": result.dropped_points,
        "noise_source": result.noise_source,
        "verdict": result.verdict,
    }


def _channel(omega: np.ndarray, c: ChannelComparison) -> dict[str, Any]:
    return {
        "J": c.J,
        "rms_magnitude_db": c.rms_magnitude_db,
        "rms_phase_deg": c.rms_phase_deg,
        "points": int(c.used.sum()),
        "max_error": {
            "omega_rad_s": c.max_error.omega,
            "magnitude_db": c.max_error.magnitude_db,
            "phase_deg": c.max_error.phase_deg,
            "weighted": c.max_error.cost,
        },
        "residuals": {
            "omega_rad_s": omega.tolist(),
            "magnitude_db": c.magnitude_db.tolist(),
            "phase_deg": c.phase_deg.tolist(),
            "used": c.used.tolist(),
            "sigma_magnitude_db": c.sigma_magnitude_db.tolist(),
            "sigma_phase_deg": c.sigma_phase_deg.tolist(),
        },
    }


def _band(b: FailingBand) -> dict[str, Any]:
    return {
        "channel": b.channel,
        "start_rad_s": b.start,
        "stop_rad_s": b.stop,
        "share_of_J": b.share_of_J,
        "magnitude_error_db": b.magnitude_error_db,
        "phase_error_deg": b.phase_error_deg,
        "magnitude_peak_db": b.magnitude_peak_db,
        "phase_peak_deg": b.phase_peak_deg,
        "magnitude_significant": b.magnitude_significant,
        "phase_significant": b.phase_significant,
        "mode": b.mode,
        "mode_frequency_rad_s": b.mode_frequency,
        "description": b.description,
    }

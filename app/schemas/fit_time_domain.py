"""The body and the answer of ``POST /v1/fit/time-domain``: the model's free parameters
estimated from time histories by output error (:mod:`app.identification.output_error`).

The records are those of a ``time_history`` measurement, but no frequency response is
estimated from them: the measured surfaces drive the model's simulation, so inputs correlated
by feedback (a wings-leveller on the aileron during a rudder sweep) need no separation.
"""

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.physics.channels import INPUTS, OUTPUTS
from app.schemas.aircraft import Finite, Integer, Real
from app.schemas.errors import invalid
from app.schemas.fit import (
    EXAMPLE_ESTIMATE,
    Correlation,
    EstimateOut,
    PriorSpec,
    PriorTension,
    check_parameters,
)
from app.schemas.measurement import MeasuredRecord, check_size
from app.schemas.model import ModelSpec
from app.schemas.trim import TrimOut

Input = Literal["delta_a", "delta_r"]
Output = Literal["beta", "p", "r", "phi", "ay"]

EXAMPLE_RECORD: dict[str, Any] = {
    "t": [
        0.0,
        0.05,
        0.1,
        0.15,
        0.2,
        0.25,
        0.3,
        0.35,
        0.4,
        0.45,
        0.5,
        0.55,
        0.6,
        0.65,
        0.7,
        0.75,
        0.8,
        0.85,
        0.9,
        0.95,
        1.0,
        1.05,
        1.1,
        1.15,
        1.2,
        1.25,
        1.3,
        1.35,
        1.4,
        1.45,
        1.5,
        1.55,
        1.6,
        1.65,
        1.7,
        1.75,
        1.8,
        1.85,
        1.9,
        1.95,
        2.0,
        2.05,
        2.1,
        2.15,
        2.2,
        2.25,
        2.3,
        2.35,
    ],
    "delta_r": [
        0.01,
        0.01,
        0.01,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.02,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.01,
        0.01,
        0.01,
        0.01,
        0.01,
        0.01,
    ],
    "p": [
        2.515e-05,
        -2.642e-05,
        0.0001281,
        2.098e-05,
        0.0008551,
        0.001815,
        0.002588,
        0.002894,
        0.00273,
        0.002572,
        0.002448,
        0.002132,
        0.001026,
        0.0006494,
        -0.0004986,
        -0.001459,
        -0.002579,
        -0.003758,
        -0.004875,
        -0.006021,
        -0.007508,
        -0.008415,
        -0.009955,
        -0.01271,
        -0.01509,
        -0.0172,
        -0.01876,
        -0.0196,
        -0.01973,
        -0.01923,
        -0.01855,
        -0.01693,
        -0.01497,
        -0.01245,
        -0.009762,
        -0.006679,
        -0.003597,
        -5.908e-05,
        0.003627,
        0.007262,
        0.01012,
        0.01392,
        0.0169,
        0.02047,
        0.02352,
        0.02597,
        0.02826,
        0.02963,
    ],
    "r": [
        0.0003603,
        0.000263,
        7.148e-05,
        -0.0002417,
        -0.001386,
        -0.002566,
        -0.004168,
        -0.00492,
        -0.005857,
        -0.006586,
        -0.007569,
        -0.007887,
        -0.008075,
        -0.008265,
        -0.007542,
        -0.00767,
        -0.00702,
        -0.006503,
        -0.005368,
        -0.004542,
        -0.003713,
        -0.003249,
        -0.001729,
        0.00225,
        0.00601,
        0.009146,
        0.01279,
        0.01494,
        0.01743,
        0.01965,
        0.02087,
        0.02214,
        0.02213,
        0.0218,
        0.02118,
        0.01989,
        0.01827,
        0.01667,
        0.01435,
        0.01189,
        0.008675,
        0.006209,
        0.002784,
        -0.001262,
        -0.005945,
        -0.01006,
        -0.0136,
        -0.01679,
    ],
}
"""A rudder doublet of 0.01 rad about a trim of 0.01 rad, 48 samples at 20 Hz, of the T-37's
model simulated with a zero-order hold, with 2e-4 rad/s of noise on p and r; no aileron
column (the answer says it was taken as held at trim)."""
EXAMPLE_REQUESTS: dict[str, Any] = {
    "leveller": {
        "summary": "Fit the T-37's yaw derivatives to a rudder doublet",
        "value": {
            "model": {"aircraft": {"preset": "t37"}},
            "records": [EXAMPLE_RECORD],
            "free": ["Cn_r", "Cn_dr"],
            "trim": {"delta_r": 0.01},
            "hold": "zoh",
        },
    },
}
EXAMPLE_OUTPUT: dict[str, Any] = {
    "noise_std": 0.003,
    "lag_one_correlation": 0.02,
    "biases": [0.0011],
    "samples": 3300,
}


class TimeDomainFitRequest(BaseModel):
    """A model to fit, time histories, the parameters to estimate and what is known of them."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [e["value"] for e in EXAMPLE_REQUESTS.values()]},
    )

    model: ModelSpec = Field(description="The model; its parameter values are the start.")
    records: list[MeasuredRecord] = Field(
        min_length=1,
        description="Manoeuvres, each starting at trim: time, the measured surfaces (an input a "
        "record lacks is taken as held at trim, and the answer says so in held_inputs) and any "
        "outputs; at most MAX_RECORDS (default 100), MAX_TIME_SAMPLES (default 2000000) "
        "samples in all. The records may move both inputs at once, however correlated.",
    )
    free: list[str] | None = Field(
        None,
        description="Parameters to estimate, as for POST /v1/fit; null: its default for the "
        "recorded outputs and inputs.",
    )
    priors: dict[str, PriorSpec] = Field(
        default_factory=dict, description="Priors by parameter name, each on a free parameter."
    )
    trim: dict[Input, Finite] = Field(
        default_factory=dict,
        description="Trim deflection of an input, rad, subtracted from every record; an input "
        "not named: each record's estimate, the mean of its quiet stretch before the "
        "excitation (the samples before the input first leaves its initial level by more than "
        "5 noise standard deviations, at least max(20 samples, 0.5 s)), else the record's "
        "mean; the answer's trim says which.",
        examples=[{"delta_a": -0.004, "delta_r": 0.01}],
    )
    hold: Literal["zoh", "foh"] = Field(
        "foh",
        description="How the simulation holds the sampled surfaces between samples: foh "
        "(straight lines, the default for samples of continuous signals) or zoh (steps).",
    )
    max_iterations: Integer = Field(
        100, ge=1, le=1000, description="Most iterations (Jacobian evaluations), in all."
    )
    time_limit_s: Real = Field(10.0, gt=0, le=60, description="Wall-clock budget of the fit, s.")

    @model_validator(mode="after")
    def _check(self) -> "TimeDomainFitRequest":
        check_size(self.records, "TimeDomainFitRequest")
        for i, record in enumerate(self.records):
            if not any(getattr(record, o) is not None for o in OUTPUTS):
                message = f"a record needs an output: one of {OUTPUTS}"
                raise invalid("TimeDomainFitRequest", [(("records", i), message, None)])
            if not any(getattr(record, name) is not None for name in INPUTS):
                message = "a record needs an input: delta_a or delta_r"
                raise invalid("TimeDomainFitRequest", [(("records", i), message, None)])
        check_parameters("TimeDomainFitRequest", self)
        return self


class OutputResidualOut(BaseModel):
    """What the fit leaves on one output, pooled over the records."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_OUTPUT]})

    noise_std: float = Field(
        description="RMS residual at the estimate, the output's unit (beta, phi rad; p, r "
        "rad/s; ay ft/s^2 or m/s^2): the estimated noise, with any model error; its square is "
        "the output's weight R in the cost."
    )
    lag_one_correlation: float = Field(
        description="Lag-one autocorrelation of its residuals in time, in [0, 0.98] "
        "(dimensionless): near 0 when white; the standard errors are corrected for the "
        "correlation at every lag."
    )
    biases: list[float | None] = Field(
        description="The fitted constant per record (measured less simulated), the output's "
        "unit: trim and sensor offset; null for a record without the output."
    )
    samples: int = Field(description="Residuals of this output, over the records.")


class TimeDomainFitResponse(BaseModel):
    """The estimates with their uncertainty, the weighted cost before and after, and what the
    fit assumed (trims, holds) and left (noise, biases, residual correlation)."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "status": "converged",
                    "message": "`ftol` termination condition is satisfied.",
                    "iterations": 8,
                    "noise_iterations": 3,
                    "estimates": {"Cn_r": EXAMPLE_ESTIMATE},
                    "correlation": {"names": ["Cn_r"], "matrix": [[1.0]]},
                    "chi_square_before": 41000.0,
                    "chi_square_after": 16500.0,
                    "reduced_chi_square_after": 1.0,
                    "degrees_of_freedom": 16494,
                    "prior_tension": [],
                    "model": {"aircraft": {"preset": "t37", "Cn_r": -0.139}, "effects": []},
                    "noise_scale_estimated": True,
                    "noise_variance_factor": 1.0,
                    "residual_correlation": 0.01,
                    "variance_inflation": {"Cn_r": 1.1},
                    "outputs": {"r": EXAMPLE_OUTPUT},
                    "trims": [{"delta_a": -0.004, "delta_r": 0.01}],
                    "trim": [{"delta_a": TrimOut.model_config["json_schema_extra"]["examples"][0]}],  # type: ignore[index]
                    "held_inputs": [[]],
                    "hold": "foh",
                    "start": "equation_error",
                    "model_error_std": {"Cn_r": 0.0008},
                    "assumptions": ["One flight condition over every record: ..."],
                }
            ]
        }
    )

    status: Literal["converged", "max_iterations", "time_limit", "failed"] = Field(
        description="As POST /v1/fit: converged, or the best point reached."
    )
    message: str = Field(description="What the optimiser said.")
    iterations: int = Field(description="Jacobian evaluations over all minimisations.")
    noise_iterations: int = Field(
        description="Minimisations run, each with the noise variances re-estimated from the "
        "last one's residuals (until none changes by more than 0.1 %)."
    )
    estimates: dict[str, EstimateOut] = Field(
        description="Per free parameter; std is the Cramer-Rao bound corrected for coloured "
        "residuals (Morelli and Klein 1997), marginal over the biases."
    )
    correlation: Correlation = Field(description="Correlation of the estimates.")
    chi_square_before: float = Field(
        description="Sum of squared residuals over their noise variance R (dimensionless) of "
        "the starting model, at the final R."
    )
    chi_square_after: float = Field(
        description="The same at the estimate: the number of residuals, by the choice of R."
    )
    reduced_chi_square_after: float = Field(
        description="chi_square_after / degrees_of_freedom (dimensionless)."
    )
    degrees_of_freedom: int = Field(
        description="Residuals minus free parameters minus biases (one per output and record)."
    )
    prior_tension: list[PriorTension] = Field(
        description="Estimates more than 3 prior standard deviations from their prior mean."
    )
    model: ModelSpec = Field(description="The fitted model, ready to POST again.")
    noise_scale_estimated: bool = Field(
        description="Always true: the noise variances are estimated from the residuals."
    )
    noise_variance_factor: float = Field(
        description="chi_square_after / degrees_of_freedom (dimensionless)."
    )
    residual_correlation: float = Field(
        description="Lag-one correlation of the weighted residuals in time, pooled over the "
        "outputs, in [0, 0.98] (dimensionless)."
    )
    variance_inflation: dict[str, float | None] = Field(
        description="Per parameter, the coloured-residual variance over the Cramer-Rao bound's "
        "(dimensionless): about 1 for white residuals; null without a standard error."
    )
    outputs: dict[Output, OutputResidualOut] = Field(description="Per recorded output.")
    trims: list[dict[Input, float]] = Field(
        description="Per record, the trim subtracted from each input it holds, rad."
    )
    trim: list[dict[Input, TrimOut]] = Field(
        description="Per record, how the trim of each input it holds was found: stated, the "
        "quiet stretch's mean with its standard error, or the record's mean."
    )
    held_inputs: list[list[Input]] = Field(
        description="Per record, the inputs it lacks, taken as held at trim."
    )
    hold: Literal["zoh", "foh"] = Field(description="The simulation's input hold.")
    start: Literal["given", "equation_error"] = Field(
        description="Where the minimisation started: the model's values (given) or the "
        "equation-error estimate from the measured states, whichever had the lower "
        "output-error cost."
    )
    model_error_std: dict[str, float | None] = Field(
        description="Per parameter, the model-error standard error from the disagreement of "
        "the two halves of the records fitted alone, the parameter's unit; already included "
        "in each estimate's std (added in quadrature). Null where a half does not determine "
        "the parameter; empty when the fit or a half's fit did not converge within the "
        "budget. A bias shared by both halves (model error common to the whole record) is "
        "not seen by it."
    )
    assumptions: list[str] = Field(
        description="What the fit assumed that the request did not state, in words: one "
        "flight condition (airspeed) over the records, exact measured surfaces, no process "
        "noise, and whether the model-error term is included."
    )

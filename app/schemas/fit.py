"""The body and the answer of ``POST /v1/fit``: the model's free parameters estimated from a
measurement, with their uncertainty, and the cost before and after.

The fit minimises the weighted chi-square of log-magnitude and phase residuals (weights from
the measurement's coherence and averages, or its standard deviations), plus one term per prior;
see :mod:`app.identification.fit`. The answer's J and failing bands are those of
``POST /v1/compare``, for the starting and the fitted model.
"""

from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.identification.fit import (
    DEFAULT_FREE_DERIVATIVES,
    FitResult,
    Prior,
    default_free,
    parameter_problems,
)
from app.identification.mode_uncertainty import fitted_modes
from app.physics.model import LateralModel
from app.schemas.aircraft import Finite, Integer, Positive, Real
from app.schemas.channels import AnswerChannel
from app.schemas.compare import FailingBandOut
from app.schemas.errors import Location, invalid
from app.schemas.frequency_response import ModeOut, mode_data
from app.schemas.measurement import (
    EXAMPLE_FREQUENCY_RESPONSE,
    Measurement,
    check_inputs_recorded,
    check_open_loop,
)
from app.schemas.model import EffectsSpec, ModelSpec

EXAMPLE_ESTIMATE: dict[str, Any] = {
    "value": -0.0912,
    "std": 0.0014,
    "std_percent": 1.5,
    "insensitivity_percent": 1.2,
    "prior_tension_sigma": -0.06,
}
EXAMPLE_COST: dict[str, Any] = {
    "J": 3.1,
    "chi_square": 770.2,
    "reduced_chi_square": 0.98,
    "channels": {"r": {"J": 2.9, "rms_magnitude_db": 0.42, "rms_phase_deg": 2.6, "points": 100}},
}
EXAMPLE_FITTED_MODE: dict[str, Any] = {
    "name": "dutch_roll",
    "eigenvalue": {"real": -0.5889, "imag": 4.8621},
    "natural_frequency_rad_s": 4.8976,
    "damping_ratio": 0.1202,
    "time_constant_s": None,
    "converged": True,
    "natural_frequency_std_rad_s": 0.0089,
    "damping_ratio_std": 0.0019,
    "time_constant_std_s": None,
    "std_note": None,
}
EXAMPLE_REQUESTS: dict[str, Any] = {
    "fit": {
        "summary": "Fit the steady Navion's yaw damping to a measured yaw-rate response",
        "value": {
            "model": {"aircraft": {"preset": "navion", "Cn_r": -0.12}},
            "measurement": EXAMPLE_FREQUENCY_RESPONSE,
            "free": ["Cn_r"],
            "priors": {"Cn_r": {"mean": -0.09, "std": 0.02}},
        },
    },
}

TENSION_SIGMA = 3.0
"""Estimates further than this many prior standard deviations from the prior mean are listed
in ``prior_tension``."""


class PriorSpec(BaseModel):
    """Prior knowledge of one free parameter: a normal distribution, in the parameter's unit."""

    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"mean": -0.09, "std": 0.02}]}
    )

    mean: Finite = Field(description="Prior mean, in the parameter's unit.")
    std: Positive = Field(description="Prior standard deviation (> 0), in the parameter's unit.")


class FitRequest(BaseModel):
    """A model to fit, a measurement, the parameters to estimate and what is known of them."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [e["value"] for e in EXAMPLE_REQUESTS.values()]},
    )

    model: ModelSpec = Field(description="The model; its parameter values are the start.")
    measurement: Measurement
    free: list[str] | None = Field(
        None,
        description="Parameters to estimate: aircraft derivatives (e.g. 'Cn_r') or "
        "'<effect>.<param>' of an effect in the model. Null: the derivatives that the measured "
        "pairs identify: with aileron responses "
        f"{', '.join(DEFAULT_FREE_DERIVATIVES)} (a whole airframe's Cl_beta, Cn_beta for the "
        "seed's wing-fuselage ones; Cy_beta_v and dsigma_dbeta are held: the first is nearly "
        "aliased with Cn_beta_wf, the second exactly with Cy_beta_v in the steady model), the "
        "_da ones only with aileron responses; with rudder responses also Cl_dr, Cn_dr, Cy_dr; "
        "with ay, which measures the side force, also a whole airframe's Cy_beta (and Cy_da "
        "with aileron responses); plus every parameter of every effect in the model.",
    )
    priors: dict[str, PriorSpec] = Field(
        default_factory=dict, description="Priors by parameter name, each on a free parameter."
    )
    max_iterations: Integer = Field(
        100, ge=1, le=1000, description="Most iterations (Jacobian evaluations)."
    )
    time_limit_s: Real = Field(10.0, gt=0, le=60, description="Wall-clock budget of the fit, s.")

    @model_validator(mode="after")
    def _check_recorded(self) -> "FitRequest":
        controlled = self.model.to_model().aircraft.controlled_inputs
        check_inputs_recorded(type(self).__name__, self.measurement, controlled)
        check_open_loop(type(self).__name__, self.measurement)
        return self

    @model_validator(mode="after")
    def _check_parameters(self) -> "FitRequest":
        check_parameters("FitRequest", self)
        return self

    def to_priors(self) -> dict[str, Prior]:
        """The identification layer's priors."""
        return priors_of(self.priors)


def priors_of(priors: dict[str, PriorSpec]) -> dict[str, Prior]:
    """The identification layer's priors of a request's."""
    return {name: Prior(p.mean, p.std) for name, p in priors.items()}


def check_parameters(title: str, request: Any) -> None:
    """422 at ``free.<i>`` or ``priors.<name>...`` for each problem of a request's ``model``,
    ``free`` and ``priors`` (:func:`app.identification.fit.parameter_problems`)."""
    model = request.model.to_model()
    free = default_free(model) if request.free is None else request.free
    problems = parameter_problems(model, free, priors_of(request.priors))
    if problems:
        raise invalid(title, [(loc, msg, _at(request, loc)) for loc, msg in problems])


def _at(request: Any, location: Location) -> Any:
    """The input value at ``location`` (``("free", 2)``, ``("priors", name, "std")``)."""
    if location[0] == "free":
        return request.free[location[1]] if request.free and len(location) > 1 else request.free
    prior = request.priors[location[1]]
    return getattr(prior, str(location[2])) if len(location) > 2 else prior.model_dump()


class EstimateOut(BaseModel):
    """One estimated parameter, in its own unit (per rad for derivatives; GET /v1/effects gives
    the unit of an effect's parameter)."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_ESTIMATE]})

    value: float = Field(description="The estimate, in the parameter's unit.")
    std: float | None = Field(
        description="Standard error (data and priors), parameter's unit: the Cramer-Rao bound "
        "corrected for what the fit leaves (the sandwich M^-1 s^2 J^T R J M^-1, R the AR(1) "
        "correlation of residual_correlation, s^2 the reduced chi-square when it is beyond "
        "the noise; Morelli and Klein 1997), and scaled by the estimated noise when the "
        "measurement's scale is unknown. Null: the data and priors do not determine the "
        "parameter (it is aliased with others)."
    )
    std_percent: float | None = Field(description="100 std / |value|, %; null if value is 0.")
    insensitivity_percent: float | None = Field(
        description="100 / (|value| sqrt(M_kk)), %, M the data's information matrix (Maine "
        "and Iliff): the standard error if every other parameter were known. Much smaller "
        "than std_percent: the parameter is correlated with others."
    )
    prior_tension_sigma: float | None = Field(
        description="(value - prior mean) / prior std; null without a prior."
    )


class FittedModeOut(ModeOut):
    """A mode of the fitted model, with the standard deviations its parameters' covariance
    gives it by the delta method (J C J^T, J the mode quantity's derivatives by the free
    parameters; docs/estimation.md). Fields that do not apply to the mode are null."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_FITTED_MODE]})

    natural_frequency_std_rad_s: float | None = Field(
        description="Standard deviation of natural_frequency_rad_s, rad/s; null when it does "
        "not apply or cannot be had (std_note says why)."
    )
    damping_ratio_std: float | None = Field(
        description="Standard deviation of damping_ratio (dimensionless); null likewise."
    )
    time_constant_std_s: float | None = Field(
        description="Standard deviation of time_constant_s, s; null likewise, and for a real "
        "root within 2 standard deviations of 0 (the time constant then runs through infinity)."
    )
    std_note: str | None = Field(
        description="Why a standard deviation that applies is null (root search not converged, "
        "root lost or changing kind within a step, dependence on an undetermined parameter, a "
        "root within 2 sigma of 0), or why the given ones are only indicative (the quantity is "
        "far from linear within one sigma of the estimate, or that sigma reaches a parameter's "
        "bound); null when they are as meant."
    )


class Correlation(BaseModel):
    """Correlation matrix of the estimates, rows and columns in the order of names."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"names": ["Cn_r", "Cl_p"], "matrix": [[1, 0.2], [0.2, 1]]}]
        }
    )

    names: list[str] = Field(description="The free parameters.")
    matrix: list[list[float | None]] = Field(
        description="Correlation coefficients in [-1, 1]; null in the rows and columns of "
        "parameters without a standard error."
    )


class ChannelCost(BaseModel):
    """One channel's cost, as POST /v1/compare computes it."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_COST["channels"]["r"]]})

    J: float = Field(description="The channel's cost J (dimensionless).")
    rms_magnitude_db: float = Field(description="RMS magnitude residual, used points, dB.")
    rms_phase_deg: float = Field(description="RMS phase residual, used points, deg.")
    points: int = Field(description="Points used (coherence >= 0.6).")


class Cost(BaseModel):
    """How far a model is from the measurement: the compare endpoint's J and the fit's
    chi-square."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_COST]})

    J: float = Field(description="Mean of the channel costs J, as POST /v1/compare.")
    chi_square: float = Field(
        description="Sum of squared weighted residuals (log magnitude and phase over their "
        "standard deviations), priors excluded."
    )
    reduced_chi_square: float = Field(
        description="chi_square / (residuals - free parameters): about 1 when the model is "
        "within the noise (if the noise scale is known)."
    )
    channels: dict[AnswerChannel, ChannelCost] = Field(description="Per measured channel.")


class PriorTension(BaseModel):
    """An estimate far from its prior."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"parameter": "Cn_r", "value": -0.16, "prior_mean": -0.09, "prior_std": 0.02,
                 "sigma": -3.5}
            ]
        }
    )  # fmt: skip

    parameter: str = Field(description="The parameter.")
    value: float = Field(description="Its estimate, parameter's unit.")
    prior_mean: float = Field(description="The prior mean, parameter's unit.")
    prior_std: float = Field(description="The prior standard deviation, parameter's unit.")
    sigma: float = Field(description="(value - prior mean) / prior std; |sigma| > 3.")


class FitResponse(BaseModel):
    """The estimates, their uncertainty and correlation, and the cost before and after."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "status": "converged",
                    "message": "`ftol` termination condition is satisfied.",
                    "iterations": 6,
                    "estimates": {"Cn_r": EXAMPLE_ESTIMATE},
                    "correlation": {"names": ["Cn_r"], "matrix": [[1.0]]},
                    "before": {**EXAMPLE_COST, "J": 85.0, "reduced_chi_square": 31.0},
                    "after": EXAMPLE_COST,
                    "failing_bands_before": [],
                    "failing_bands_after": [],
                    "prior_tension": [],
                    "model": {"aircraft": {"preset": "navion", "Cn_r": -0.0912}, "effects": []},
                    "noise_scale_estimated": False,
                    "noise_variance_factor": 1.0,
                    "degrees_of_freedom": 199,
                    "residual_correlation": 0.1,
                    "modes": [EXAMPLE_FITTED_MODE],
                }
            ]
        }
    )

    status: Literal["converged", "max_iterations", "time_limit", "failed"] = Field(
        description="converged; or stopped at max_iterations or time_limit_s, or failed: the "
        "estimates are then the best point reached."
    )
    message: str = Field(description="What the optimiser said.")
    iterations: int = Field(description="Jacobian evaluations.")
    estimates: dict[str, EstimateOut] = Field(description="Per free parameter.")
    correlation: Correlation = Field(description="Correlation of the estimates.")
    before: Cost = Field(description="The starting model against the measurement.")
    after: Cost = Field(description="The fitted model against the measurement.")
    failing_bands_before: list[FailingBandOut] = Field(
        description="Where the starting model fails beyond the noise (as POST /v1/compare)."
    )
    failing_bands_after: list[FailingBandOut] = Field(
        description="Where the fitted model still fails beyond the noise."
    )
    prior_tension: list[PriorTension] = Field(
        description="Estimates more than 3 prior standard deviations from their prior mean."
    )
    model: ModelSpec = Field(description="The fitted model, ready to POST again.")
    noise_scale_estimated: bool = Field(
        description="True when the measurement gave no averages nor standard deviations: the "
        "noise scale was estimated from the residuals (standard errors are scaled by it, and "
        "significance tests must use F rather than chi-square)."
    )
    noise_variance_factor: float = Field(
        description="Estimated noise variance relative to one average's H1 error (reduced "
        "chi-square after the fit); 1 when the scale is known."
    )
    degrees_of_freedom: int = Field(description="Weighted residuals minus free parameters.")
    residual_correlation: float | None = Field(
        None,
        description="Lag-one correlation of the fit's weighted residuals along frequency, in "
        "[0, 0.98] (dimensionless): neighbouring points of a windowed estimate, or a smooth "
        "misfit, share their error; the standard errors are corrected for it. Null only in "
        "fits a study stored before it was reported.",
    )
    modes: list[FittedModeOut] | None = Field(
        None,
        description="The fitted model's lateral modes (Dutch-roll natural frequency rad/s and "
        "damping ratio, roll and spiral time constants s; with unsteady effects the roots of "
        "det(s I - A(s)) = 0), each with its standard deviations from the estimates' "
        "covariance. Null only in fits a study stored before they were reported.",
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


def cost_data(comparison: dict[str, Any], chi_square: float, reduced: float) -> dict[str, Any]:
    """A :class:`Cost` from a comparison's plain data and a fit's chi-square."""
    channels = {
        name: {key: c[key] for key in ("J", "rms_magnitude_db", "rms_phase_deg", "points")}
        for name, c in comparison["channels"].items()
    }
    return {
        "J": comparison["overall"]["J"],
        "chi_square": chi_square,
        "reduced_chi_square": reduced,
        "channels": channels,
    }


def fitted_model(spec: ModelSpec, model: LateralModel) -> dict[str, Any]:
    """The request's model with the fitted values, as the JSON of a :class:`ModelSpec`: the
    aircraft as requested (every field resolved) with the fitted derivatives, and the effects
    with their fitted parameters."""
    aircraft = spec.aircraft.model_dump()
    fitted = model.aircraft
    aircraft.update({name: float(fitted.derivative(name)) for name in fitted.derivative_names})
    return {"aircraft": aircraft, **EffectsSpec.from_model(model).model_dump()}


def modes_data(result: FitResult, field: str = "model") -> list[dict[str, Any]]:
    """The :class:`FittedModeOut` of each mode of a fit's model, as plain data (a root that
    is not finite: ``PhysicsError`` at ``field``)."""
    return [
        {
            **mode_data("fitted", u.mode, field=field),
            "natural_frequency_std_rad_s": u.natural_frequency_std_rad_s,
            "damping_ratio_std": u.damping_ratio_std,
            "time_constant_std_s": u.time_constant_std_s,
            "std_note": u.std_note,
        }
        for u in fitted_modes(result)
    ]


def correlation_data(result: FitResult) -> dict[str, Any]:
    """A :class:`~app.schemas.fit.Correlation` of the estimates, as plain data."""
    matrix = [[float(x) if np.isfinite(x) else None for x in row] for row in result.correlation]
    return {"names": list(result.estimates), "matrix": matrix}


def tensions(result: FitResult, priors: dict[str, Prior]) -> list[dict[str, Any]]:
    """The estimates beyond :data:`TENSION_SIGMA` of their prior, as plain data."""
    return [
        {"parameter": name, "value": e.value, "prior_mean": priors[name].mean,
         "prior_std": priors[name].std, "sigma": e.prior_tension_sigma}
        for name, e in result.estimates.items()
        if e.prior_tension_sigma is not None and abs(e.prior_tension_sigma) > TENSION_SIGMA
    ]  # fmt: skip

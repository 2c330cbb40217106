"""The aileron feedback of a closed-loop measurement in requests and answers: the gains stated
or identified, and the fit that identified them (:mod:`app.identification.feedback`)."""

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from app.identification.measurement import ClosedLoop
from app.physics.closed_loop import Feedback
from app.schemas.aircraft import Real

GAIN_BOUND = 100.0
"""Largest |gain| accepted, rad of aileron per rad (per rad/s): a full aileron throw, about
0.4 rad, for 0.23 deg of bank at 100 rad/rad; no wings-leveller is stiffer, and the bound keeps
the loop's algebra far from overflow."""

Gain = Annotated[Real, Field(ge=-GAIN_BOUND, le=GAIN_BOUND, allow_inf_nan=False)]

EXAMPLE_GAINS: dict[str, Any] = {"k_beta": 0.0, "k_p": 0.2, "k_r": 0.0, "k_phi": 0.5}

EXAMPLE_FIT: dict[str, Any] = {
    "gains": {"k_beta": 0.0, "k_p": 0.1995, "k_r": -0.0001, "k_phi": 0.499},
    "std": {"k_p": 0.00043, "k_r": 0.00021, "k_phi": 0.00035},
    "regressors": ["p", "r", "phi"],
    "r_squared": 0.99999,
    "residual_rms_rad": 2e-5,
    "samples": 3500,
    "variance_inflation": {"k_p": 1.0, "k_r": 1.0, "k_phi": 1.0},
    "collinearity": {"k_p": 4.1, "k_r": 4.6, "k_phi": 1.5},
    "left_out": ["beta"],
}

EXAMPLE_CLOSED_LOOP: dict[str, Any] = {
    "feedback": EXAMPLE_FIT["gains"],
    "source": "identified",
    "identified": EXAMPLE_FIT,
    "statement": "The model's loop is closed by the feedback identified: delta_a = -[(0.1995 "
    "+- 0.00043) p + (-0.0001 +- 0.00021) r + (0.499 +- 0.00035) phi] rad, least squares "
    "over 12001 samples of 1 record(s), each signal less its record's mean: R^2 = 0.9975, ...",
}


class FeedbackGains(BaseModel):
    """Gains of ``delta_a = -(k_beta beta + k_p p + k_r r + k_phi phi)``, deviations from trim;
    a gain not given is zero."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [EXAMPLE_GAINS]})

    k_beta: Gain = Field(0.0, description="rad of aileron per rad of sideslip.", examples=[0.0])
    k_p: Gain = Field(0.0, description="rad of aileron per rad/s of roll rate (s).", examples=[0.2])
    k_r: Gain = Field(0.0, description="rad of aileron per rad/s of yaw rate (s).", examples=[0.0])
    k_phi: Gain = Field(0.0, description="rad of aileron per rad of bank.", examples=[0.5])

    def to_feedback(self) -> Feedback:
        """The physics layer's :class:`~app.physics.closed_loop.Feedback`."""
        return Feedback(k_beta=self.k_beta, k_p=self.k_p, k_r=self.k_r, k_phi=self.k_phi)


FeedbackRequest = Annotated[
    FeedbackGains | Literal["identified"] | None,
    Field(
        description='With conditioning "closed_loop" only: the feedback the model\'s aileron '
        "loop is closed by wherever the measurement meets a model (compare; diagnose and fit "
        'refuse a closed-loop estimate). "identified" or null: the least-squares regression '
        "of the records' delta_a on beta, p, r, phi (each record less its mean), stated with "
        "its fit in estimation.closed_loop; or the gains flown, rad per rad and rad per rad/s "
        "(the fit is then stated beside them).",
        examples=["identified", EXAMPLE_GAINS],
    ),
]


class FeedbackFitOut(BaseModel):
    """The feedback fitted to the records by least squares."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_FIT]})

    gains: FeedbackGains = Field(description="The fitted gains; a state not regressed on is 0.")
    std: dict[str, float] = Field(
        description="Per gain regressed on, its standard error (the gain's unit), from the "
        "sandwich covariance over every lag of the residuals' correlation (coloured residuals)."
    )
    regressors: list[str] = Field(description="The states regressed on.")
    r_squared: float = Field(
        description="Fraction (0 to 1) of the aileron's variance about its record means that "
        "the gains explain: near 1 for a static state feedback."
    )
    residual_rms_rad: float = Field(description="RMS of the aileron the gains leave, rad.")
    samples: int = Field(description="Samples regressed on, over all records.")
    variance_inflation: dict[str, float] = Field(
        description="Per gain, its variance over the white-residual one (1: white residuals)."
    )
    collinearity: dict[str, float] = Field(
        description="Per gain, the variance inflation factor 1/(1 - R_j^2) of its state on the "
        "other regressors: above 10 the states move together, and noise on states the feedback "
        "did not read would bias the gains beyond their errors (not the aileron they predict)."
    )
    left_out: list[str] = Field(
        default_factory=list,
        description="States recorded but left out of the regression, each moving with those "
        "kept (variance inflation factor above 10), so their gains cannot be told apart: the "
        "states kept are the subset leaving the least residual among those whose factors all "
        "stay within 10.",
    )


class ClosedLoopOut(BaseModel):
    """The loop a closed-loop estimate's model is closed by."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_CLOSED_LOOP]})

    feedback: FeedbackGains = Field(description="The gains that close the model's loop.")
    source: Literal["identified", "stated"] = Field(
        description="identified: the records' fit; stated: the request's feedback."
    )
    identified: FeedbackFitOut | None = Field(
        description="The feedback fitted to the records (also beside stated gains); null when "
        "gains are stated and the records lack what a fit needs."
    )
    statement: str = Field(description="The loop in words, with its fit.")


def closed_loop_data(loop: ClosedLoop | None) -> dict[str, Any] | None:
    """The :class:`ClosedLoopOut` of an estimate's loop, as plain data."""
    if loop is None:
        return None
    fit = loop.fit
    return {
        "feedback": loop.feedback.gains,
        "source": loop.source,
        "identified": None
        if fit is None
        else {
            "gains": fit.feedback.gains,
            "std": fit.std,
            "regressors": list(fit.regressors),
            "r_squared": fit.r_squared,
            "residual_rms_rad": fit.residual_rms_rad,
            "samples": fit.samples,
            "variance_inflation": fit.variance_inflation,
            "collinearity": fit.collinearity,
            "left_out": list(fit.left_out),
        },
        "statement": loop.statement,
    }

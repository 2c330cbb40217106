"""The body and the answer of ``POST /v1/diagnose``: which physical effect the model misses.

Every catalog effect not in the model (and needing no user data) is added in turn and the model
refitted with the same free parameters plus the effect's; see :mod:`app.identification.diagnose`
for the tests (likelihood ratio or F, Bonferroni-corrected; BIC; identifiability; plausibility).
"""

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.identification.diagnose import (
    ALIAS_RESIDUAL,
    SIGNIFICANCE,
    candidates,
)
from app.physics.effects import CATALOG
from app.schemas.compare import FailingBandOut
from app.schemas.errors import invalid
from app.schemas.fit import EXAMPLE_COST, Cost, FitRequest
from app.schemas.measurement import EXAMPLE_FREQUENCY_RESPONSE

EXAMPLE_CANDIDATE: dict[str, Any] = {
    "effect": "unsteady_sidewash",
    "description": CATALOG["unsteady_sidewash"].description,
    "parameters": {"unsteady_sidewash.F": {"value": 0.31, "std": 0.04}},
    "added_parameters": 3,
    "delta_chi_square": 2410.5,
    "statistic": "chi2",
    "p_value": 1e-300,
    "delta_bic": -2392.5,
    "identifiable": True,
    "aliases": [],
    "plausible": True,
    "fit_status": "converged",
    "after": EXAMPLE_COST,
    "failing_bands_after": [],
    "explanation": "unsteady_sidewash (3 parameters): chi-square falls by 2410.5, ...",
}
EXAMPLE_REQUESTS: dict[str, Any] = {
    "diagnose": {
        "summary": "Which effect does the steady Navion miss in a measured yaw-rate response?",
        "value": {
            "model": {"aircraft": {"preset": "navion"}},
            "measurement": EXAMPLE_FREQUENCY_RESPONSE,
            "free": ["Cn_r", "Cn_beta_wf"],
        },
    },
}


class DiagnoseRequest(FitRequest):
    """A fit request, plus which candidate effects to try."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [e["value"] for e in EXAMPLE_REQUESTS.values()]},
    )

    effects: list[str] | None = Field(
        None,
        description="Candidate effects to try. Null: every catalog effect not in the model that "
        "replaces no term already replaced and needs no user data (custom_transfer and "
        "tabulated_indicial are never tried automatically).",
    )
    time_limit_s: float = Field(
        30.0, gt=0, le=120, description="Wall-clock budget of the whole diagnosis, s."
    )

    @model_validator(mode="after")
    def _check_effects(self) -> "DiagnoseRequest":
        if self.effects is None:
            return self
        allowed = candidates(self.model.to_model())
        problems = [
            (("effects", i), _why_not(name, allowed))
            for i, name in enumerate(self.effects)
            if name not in allowed or name in self.effects[:i]
        ]
        if problems:
            raise invalid(
                "DiagnoseRequest",
                [(loc, msg, self.effects[loc[1]]) for loc, msg in problems],
            )
        return self


def _why_not(name: str, allowed: list[str]) -> str:
    if name not in CATALOG:
        return f"unknown effect {name!r}; expected one of {sorted(CATALOG)}"
    if name in allowed:
        return f"{name!r} is listed twice"
    return f"{name!r} cannot be tried on this model; candidates are {allowed}"


class EstimateBrief(BaseModel):
    """A fitted parameter and its Cramer-Rao standard error, in the parameter's unit."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"value": 0.31, "std": 0.04}]})

    value: float = Field(description="The estimate, parameter's unit (GET /v1/effects).")
    std: float | None = Field(description="Its standard error; null when not determined.")


class CandidateOut(BaseModel):
    """One candidate effect, fitted and tested."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_CANDIDATE]})

    effect: str = Field(description="The effect's name.")
    description: str = Field(description="What the effect is.")
    parameters: dict[str, EstimateBrief] = Field(description="Its fitted parameters.")
    added_parameters: int = Field(description="Number of parameters it adds, k.")
    delta_chi_square: float = Field(description="Fall of chi-square from the baseline fit.")
    statistic: Literal["chi2", "F"] = Field(
        description="chi2: likelihood-ratio test (noise scale known); F: F test (estimated)."
    )
    p_value: float = Field(
        description="p-value of the fall, Bonferroni-corrected for the candidates tried."
    )
    delta_bic: float = Field(
        description="BIC(with effect) - BIC(baseline); negative: worth its parameters."
    )
    identifiable: bool = Field(
        description="False when the free parameters reproduce the effect's signature to within "
        f"{ALIAS_RESIDUAL:.0%} of its norm: it cannot be told from them."
    )
    aliases: list[str] = Field(description="The free parameters it cannot be told from.")
    plausible: bool = Field(description="Fitted parameters inside their bounds, none at one.")
    fit_status: str = Field(description="Status of the refit with the effect.")
    after: Cost = Field(description="The refit model against the measurement.")
    failing_bands_after: list[FailingBandOut] = Field(description="Bands still failing.")
    explanation: str = Field(description="One sentence on this candidate.")


class Verdict(BaseModel):
    """The diagnosis in words."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"missing_effect": "unsteady_sidewash", "explanation": "Missing: ..."}]
        }
    )

    missing_effect: str | None = Field(
        description="The effect the data show is missing; null when none is significant, "
        "identifiable and plausible."
    )
    explanation: str = Field(description="Sentences a person reads.")


class DiagnoseResponse(BaseModel):
    """The baseline fit, every candidate ranked, and the verdict."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "status": "complete",
                    "significance_level": SIGNIFICANCE,
                    "baseline": EXAMPLE_COST,
                    "failing_bands": [],
                    "noise_scale_estimated": False,
                    "ranking": [EXAMPLE_CANDIDATE],
                    "verdict": {"missing_effect": "unsteady_sidewash", "explanation": "..."},
                    "untried": [],
                    "inapplicable": {},
                    "baseline_model": {"aircraft": {"preset": "navion"}, "effects": []},
                }
            ]
        }
    )

    status: Literal["complete", "time_limit"] = Field(
        description="time_limit: the budget ran out; the candidates not reached are untried."
    )
    significance_level: float = Field(description="Family-wise level of the tests.")
    baseline: Cost = Field(description="The fitted model as given, against the measurement.")
    failing_bands: list[FailingBandOut] = Field(description="Where the baseline fit fails.")
    noise_scale_estimated: bool = Field(
        description="True when the noise scale was estimated (F tests are used)."
    )
    ranking: list[CandidateOut] = Field(
        description="Candidates, best first: acceptable ones (significant, identifiable, "
        "plausible) first, then by BIC."
    )
    verdict: Verdict = Field(description="The missing effect, or none, in words.")
    untried: list[str] = Field(description="Candidates not tried (time limit).")
    inapplicable: dict[str, str] = Field(
        default_factory=dict,
        description="Catalog effects left out because they cannot act on this aircraft, each "
        "with the reason (the seed's tail effects on a whole-airframe aircraft; an effect whose "
        "term the aircraft has among its own derivatives).",
    )
    baseline_model: dict[str, Any] = Field(
        description="The baseline fit's model (ModelSpec JSON), ready to POST again."
    )

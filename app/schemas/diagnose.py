"""The body and the answer of ``POST /v1/diagnose``: which physical effect the model misses.

Every catalog effect not in the model (and needing no user data) is added in turn and the model
refitted with the same free parameters plus the effect's; see :mod:`app.identification.diagnose`
for the tests (likelihood ratio or F, Bonferroni-corrected; BIC; identifiability; plausibility).
"""

import math
from dataclasses import asdict
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.identification.candidate import SIGNIFICANCE, Candidate
from app.identification.diagnose import (
    ALIAS_RESIDUAL,
    DEFAULT_TOLERANCE,
    KNOWN_PROPERTIES,
    Diagnosis,
    candidates,
)
from app.identification.held import held_statements
from app.identification.independence import copied_run, same_response
from app.identification.relevance import Tolerance
from app.identification.replication import POWER, VERDICTS
from app.physics.effects import CATALOG
from app.schemas.aircraft import Real
from app.schemas.compare import FailingBandOut, comparison_data
from app.schemas.errors import Location, invalid
from app.schemas.fit import (
    EXAMPLE_COST,
    EXAMPLE_FITTED_MODE,
    Cost,
    FitRequest,
    FittedModeOut,
    cost_data,
    fitted_model,
    modes_data,
)
from app.schemas.measurement import (
    EXAMPLE_FREQUENCY_RESPONSE,
    FrequencyResponseMeasurement,
    MeasuredRecord,
    Measurement,
    TimeHistoryMeasurement,
    check_inputs_recorded,
    check_open_loop,
)

MAX_REPLICATES = 4
"""Most replicate measurements in one diagnosis (each is estimated and checked)."""

VERDICT_KINDS = (
    "missing_confirmed", "missing_single_record", "inseparable", "not_replicated",
    "out_of_catalog", "not_determined", "minor", "nothing_missing",
)  # fmt: skip
CANDIDATE_FINDINGS = (
    "missing", "not_replicated", "minor", "not_determined", "aliased", "implausible",
    "not_significant",
)  # fmt: skip
FINDING_KINDS = (
    "missing", "not_replicated", "minor", "not_determined", "aliased", "implausible",
    "inseparable", "out_of_catalog", "partial",
)  # fmt: skip

EXAMPLE_CANDIDATE: dict[str, Any] = {
    "effect": "unsteady_sidewash",
    "description": CATALOG["unsteady_sidewash"].description,
    "parameters": {"unsteady_sidewash.F": {"value": 0.31, "std": 0.04}},
    "held": [],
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
    "finding": "missing",
    "share_of_excess": 0.98,
    "correlation_factor": 1.1,
    "magnitude_change_db": 2.4,
    "phase_change_deg": 11.0,
    "largest_shift": {"parameter": "Cn_r", "percent": 4.0, "sigma": 2.1},
    "undetermined": [],
    "practical": True,
    "replication": [],
    "explanation": "unsteady_sidewash (3 parameters): chi-square falls by 2410.5, ...",
    "modes": [EXAMPLE_FITTED_MODE],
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


class ToleranceSpec(BaseModel):
    """The modelling tolerance: an effect that changes the fitted model by less is minor."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [{"magnitude_db": 0.5, "phase_deg": 3.8, "derivative_percent": 10.0}]
        },
    )

    magnitude_db: Real = Field(
        DEFAULT_TOLERANCE.magnitude_db, gt=0, le=20,
        description="Largest change of |T| that does not matter, dB. Default 0.5: an error "
        "that size at every point costs J = 5, a tenth of CIFER's J <= 50 (nearly "
        "indistinguishable).",
    )  # fmt: skip
    phase_deg: Real = Field(
        DEFAULT_TOLERANCE.phase_deg, gt=0, le=90,
        description="Largest change of the phase that does not matter, deg. Default 3.8: J = 5 "
        "at every point.",
    )  # fmt: skip
    derivative_percent: Real = Field(
        DEFAULT_TOLERANCE.derivative_percent, gt=0, le=100,
        description="Largest shift of a free derivative that does not matter, % of its value "
        "(the shift must also exceed its standard error). Default 10: the accuracy derivatives "
        "are quoted to, and CIFER's insensitivity limit.",
    )  # fmt: skip

    def to_tolerance(self) -> Tolerance:
        return Tolerance(self.magnitude_db, self.phase_deg, self.derivative_percent)


class DiagnoseRequest(FitRequest):
    """A fit request, plus which candidate effects to try."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [e["value"] for e in EXAMPLE_REQUESTS.values()]},
    )

    free: list[str] | None = Field(
        None,
        description="Parameters free in every fit (aircraft derivatives or '<effect>.<param>' "
        "of the model's effects). Null: the model's values are prior knowledge, and a stepwise "
        "selection from the model as given (F-to-enter at the diagnosis's level, BIC) enters "
        "the derivative corrections and effects the data ask for; the baseline frees the "
        "derivatives it entered (see `structure` in the answer), plus every parameter of the "
        "model's own effects and any parameter with a prior. []: the model as given, every "
        "derivative held: 'what does this model lack?'.",
    )

    effects: list[str] | None = Field(
        None,
        description="Candidate effects to try. Null: every catalog effect not in the model that "
        "replaces no term already replaced and needs no user data (custom_transfer and "
        "tabulated_indicial are never tried automatically).",
    )
    replicates: list[Measurement] = Field(
        default_factory=list,
        max_length=MAX_REPLICATES,
        description="Other measurements of the same test point (another run, another flight): "
        "records 2, 3, ... Every fit is to `measurement`; a candidate is named only if it "
        "also predicts each replicate better than the baseline fit does (cross-validation: "
        "'found in record 1, confirmed on record 2'). A replicate too noisy to show the "
        f"effect (power below {POWER:g}) is inconclusive and counts neither way. A replicate "
        "that is the measurement again, or a slice of it (equal samples or equal responses), "
        "is refused: it is not independent. See also `replicate_records`.",
    )
    replicate_records: bool = Field(
        True,
        description="With a time-history measurement of two or more records that move the same "
        "inputs, and no `replicates`: diagnose record 1 and confirm on the others, each "
        "estimated alone (the fits are then to record 1). False: the records are combined into "
        "one estimate and nothing is replicated.",
    )
    tolerance: ToleranceSpec = Field(
        default_factory=ToleranceSpec,
        description="The modelling tolerance below which a significant effect is minor.",
    )
    unknown: list[Literal[KNOWN_PROPERTIES]] = Field(  # type: ignore[valid-type]
        default_factory=list,
        description="Known aircraft properties to treat as unknown: 'Ixz' (weight and balance) "
        "lets the diagnosis try inertia_coupling, a correction to it. An Ixz that neither the "
        "aircraft nor its preset states (the navion's, the t37's) is unknown without being "
        "listed: 0 is assumed and its correction tried; a stated one is held.",
    )
    time_limit_s: Real = Field(
        30.0, gt=0, le=120, description="Wall-clock budget of the whole diagnosis, s."
    )

    def unknown_properties(self) -> list[str]:
        """The known properties the diagnosis treats as unknown: those listed in ``unknown``,
        then those neither the aircraft nor its preset states (``AircraftSpec.unstated``)."""
        unstated = self.model.aircraft.unstated
        return [*self.unknown, *(name for name in unstated if name not in self.unknown)]

    @model_validator(mode="after")
    def _check_replicates_recorded(self) -> "DiagnoseRequest":
        controlled = self.model.to_model().aircraft.controlled_inputs
        for i, replicate in enumerate(self.replicates):
            check_inputs_recorded("DiagnoseRequest", replicate, controlled, ("replicates", i))
            check_open_loop("DiagnoseRequest", replicate, ("replicates", i))
        return self

    @model_validator(mode="after")
    def _check_independent(self) -> "DiagnoseRequest":
        """422 at ``replicates.<i>`` when a replicate is the measurement again, or a slice of
        it (:mod:`app.identification.independence`); with ``replicate_records`` and no
        replicates, at ``measurement.records.<k>`` when a record is a slice of record 1."""
        problems: list[tuple[Location, str, Any]] = [
            (("replicates", i), why, None)
            for i, replicate in enumerate(self.replicates)
            if (why := _not_independent(self.measurement, replicate, i)) is not None
        ]
        measured = self.measurement
        if (
            self.replicate_records
            and not self.replicates
            and isinstance(measured, TimeHistoryMeasurement)
        ):
            first = measured.records[0].to_record()
            for k, record in enumerate(measured.records[1:], start=1):
                start = copied_run(first, record.to_record())
                if start is not None:
                    problems.append((
                        ("measurement", "records", k),
                        f"record {k + 1} is not independent of record 1: its samples are "
                        f"{_run_words(start, record)} of record 1, every signal equal, so it "
                        "cannot replicate it; give another run or flight, or set "
                        "replicate_records to false",
                        None,
                    ))  # fmt: skip
        if problems:
            raise invalid("DiagnoseRequest", problems)
        return self

    @model_validator(mode="after")
    def _check_effects(self) -> "DiagnoseRequest":
        if self.effects is None:
            return self
        allowed = candidates(self.model.to_model(), unknown=KNOWN_PROPERTIES)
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


def _not_independent(
    measurement: FrequencyResponseMeasurement | TimeHistoryMeasurement,
    replicate: FrequencyResponseMeasurement | TimeHistoryMeasurement,
    i: int,
) -> str | None:
    """Why replicate ``i`` is not independent of ``measurement`` (a copy or a slice), or None."""
    head = f"replicate {i} (record {i + 2}) is not independent of the measurement (record 1): "
    tail = "; a replicate must be another run or flight of the test point"
    if isinstance(measurement, TimeHistoryMeasurement) and isinstance(
        replicate, TimeHistoryMeasurement
    ):
        firsts = [r.to_record() for r in measurement.records]
        for j, record in enumerate(replicate.records):
            for m, first in enumerate(firsts):
                start = copied_run(first, record.to_record())
                if start is not None:
                    return (
                        f"{head}the samples of its record {j} are {_run_words(start, record)}"
                        f" of the measurement's record {m}, every signal equal{tail}"
                    )
    shared = same_response(measurement.to_measurement(), replicate.to_measurement())
    if shared:
        return (
            f"{head}its responses equal the measurement's at all {shared} shared frequencies, "
            f"on every shared pair (the same estimate, or a slice of it){tail}"
        )
    return None


def _run_words(start: int, record: MeasuredRecord) -> str:
    """``samples 500 to 1499`` (0-based, inclusive): where ``record`` lies in the first."""
    return f"samples {start} to {start + len(record.t) - 1}"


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


class ShiftOut(BaseModel):
    """The free derivative an effect moves most."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"parameter": "Cn_r", "percent": 4.0, "sigma": 2.1}]}
    )

    parameter: str = Field(description="Its name.")
    percent: float | None = Field(
        description="Its shift, % of its baseline value; null when that value is within 2 of "
        "its standard errors of zero (a percentage of a value near zero is no measure: see sigma)."
    )
    sigma: float | None = Field(
        description="Its shift over its standard error (corrected for model error and "
        "correlated residuals); null when it has none."
    )


class ReplicationOut(BaseModel):
    """A replicate's verdict on a candidate: does it predict that record better?"""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "record": 2,
                    "chi_square_baseline": 1830.0,
                    "chi_square_effect": 812.0,
                    "improvement": 1018.0,
                    "threshold": 6.63,
                    "confirmed": True,
                    "expected_improvement": 1040.0,
                    "power": 1.0,
                    "verdict": "confirmed",
                }
            ]
        }
    )

    record: int = Field(description="The record's number: 2 for the first replicate.")
    chi_square_baseline: float = Field(description="The baseline fit's chi-square on it.")
    chi_square_effect: float = Field(description="The refit with the effect's chi-square on it.")
    improvement: float = Field(
        description="Their difference over the variance scale and correlation factor."
    )
    threshold: float = Field(description="The improvement that confirms: chi2(k) 99 % quantile.")
    confirmed: bool = Field(description="improvement > threshold.")
    expected_improvement: float = Field(
        description="lambda: the improvement expected if the effect is real at its fitted "
        "size, sum of |(ln T_effect - ln T_baseline) / sigma|^2 over the record's usable points "
        "in its own standard deviations, over the same variance scale and correlation factor "
        "as improvement (dimensionless, a chi-square)."
    )
    power: float = Field(
        description="Probability, in [0, 1], that the test confirms a real effect of that "
        "size: P(noncentral chi2(k, lambda) > threshold)."
    )
    verdict: Literal[VERDICTS] = Field(  # type: ignore[valid-type]
        description="confirmed (improvement > threshold); not_confirmed (not confirmed at a "
        f"power of at least {POWER:g}: evidence against, the candidate is not_replicated); "
        f"inconclusive (not confirmed, power below {POWER:g}: the record could not show the "
        "effect, and counts neither for nor against it)."
    )


class CandidateOut(BaseModel):
    """One candidate effect, fitted and tested."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_CANDIDATE]})

    effect: str = Field(description="The effect's name.")
    description: str = Field(description="What the effect is.")
    parameters: dict[str, EstimateBrief] = Field(description="Its fitted parameters.")
    held: list[str] = Field(
        description="Its parameters held at their defaults: the data did not determine them "
        "(CIFER's model reduction, the least determined first), so the effect was refitted "
        "without them."
    )
    added_parameters: int = Field(description="Number of parameters it adds (fitted), k.")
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
    finding: Literal[CANDIDATE_FINDINGS] = Field(  # type: ignore[valid-type]
        description="missing: the verdict may name it; else the first test it fails."
    )
    share_of_excess: float = Field(
        description="Fraction of the baseline's chi-square beyond its degrees of freedom that "
        "the effect removes; 0 when the baseline is within the noise."
    )
    correlation_factor: float = Field(
        description="(1 + rho) / (1 - rho), rho the refit residual's lag-one correlation along "
        "frequency: the variance inflation the tests apply."
    )
    magnitude_change_db: float = Field(
        description="Largest change of the fitted |T| over the measured points, dB."
    )
    phase_change_deg: float = Field(
        description="Largest change of the fitted phase over the measured points, deg."
    )
    largest_shift: ShiftOut | None = Field(description="The free derivative it moves most.")
    undetermined: list[str] = Field(
        description="Its parameters the data do not determine (Cramer-Rao bound above 20 % or "
        "insensitivity above 10 % of the value)."
    )
    practical: bool = Field(description="It changes the model by more than the tolerance.")
    replication: list[ReplicationOut] = Field(description="Each replicate's verdict on it.")
    explanation: str = Field(description="One sentence on this candidate.")
    modes: list[FittedModeOut] | None = Field(
        None,
        description="The refit model's lateral modes with their standard deviations (as "
        "POST /v1/fit's modes), for the accepted candidate only (the first of the ranking "
        "that passes every test: finding missing); null for the others, whose refits the "
        "verdict does not adopt.",
    )


class FindingOut(BaseModel):
    """One thing the diagnosis found."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "kind": "minor",
                    "effects": ["time_delay"],
                    "explanation": "time_delay ...",
                    "proposal": None,
                }
            ]
        }
    )

    kind: Literal[FINDING_KINDS] = Field(  # type: ignore[valid-type]
        description="missing (named), not_replicated, minor (below the tolerance), "
        "not_determined, aliased (the free parameters reproduce it), implausible, inseparable "
        "(two effects the data cannot tell apart), out_of_catalog (misfit no candidate "
        "explains), partial (a candidate that explains less of it than the out-of-catalog "
        "correction)."
    )
    effects: list[str] = Field(description="The effects it is about.")
    explanation: str = Field(description="Sentences a person reads.")
    proposal: dict[str, Any] | None = Field(
        None,
        description="For out_of_catalog: an effect to add to the model's effects, as it is.",
    )


class MisfitOut(BaseModel):
    """What the baseline fit leaves, against the noise."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "reduced_chi_square": 6.2,
                    "noise_limit": 1.17,
                    "within_noise": False,
                    "residual_correlation": 0.4,
                }
            ]
        }
    )

    reduced_chi_square: float = Field(description="chi-square / degrees of freedom.")
    noise_limit: float = Field(
        description="The reduced chi-square a right model exceeds with probability 0.01."
    )
    within_noise: bool = Field(
        description="reduced_chi_square <= noise_limit at a known noise scale."
    )
    residual_correlation: float = Field(
        description="Lag-one correlation of the weighted residuals along frequency, [0, 0.98]."
    )


class Verdict(BaseModel):
    """The diagnosis in words."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "missing_effect": "unsteady_sidewash",
                    "kind": "missing_single_record",
                    "findings": [],
                    "explanation": "Missing: ...",
                }
            ]
        }
    )

    missing_effect: str | None = Field(
        description="The effect the data show is missing; null when none is significant, "
        "identifiable and plausible."
    )
    kind: Literal[VERDICT_KINDS] = Field(  # type: ignore[valid-type]
        description="missing_confirmed (named, confirmed on a replicate and refuted by none), "
        "missing_single_record (named from one record; any replicates were inconclusive: too "
        "noisy to show it), inseparable (cannot tell two explanations apart), not_replicated "
        "(found on record 1, not confirmed on another that had the power to show it), "
        "out_of_catalog (misfit no candidate explains: see the findings' proposal), "
        "not_determined, minor (significant but below the tolerance), nothing_missing."
    )
    findings: list[FindingOut] = Field(description="Every finding, the verdict's first.")
    explanation: str = Field(description="Sentences a person reads.")


EXAMPLE_STEP: dict[str, Any] = {
    "term": "unsteady_tail_sideforce",
    "parameters": ["unsteady_tail_sideforce.y", "unsteady_tail_sideforce.z"],
    "chi_square": 197.1,
    "p_value": 1e-191,
    "delta_bic": -871.1,
    "tried": 20,
}


class StepOut(BaseModel):
    """One term the stepwise selection entered."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_STEP]})

    term: str = Field(description="A derivative correction ('Cn_r') or an effect.")
    parameters: list[str] = Field(description="The parameters it freed.")
    chi_square: float = Field(description="Chi-square after it entered.")
    p_value: float = Field(
        description="F-to-enter p-value, Bonferroni-corrected for the terms tried at that step."
    )
    delta_bic: float = Field(description="The BIC change it brought (negative).")
    tried: int = Field(description="Terms tried at that step.")


class DerivativeMoveOut(BaseModel):
    """A derivative the baseline fit freed: how far it moved from its given value."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"parameter": "Cn_r", "given": -0.1, "fitted": -0.13, "percent": -30.0,
                 "sigma": -4.1}
            ]
        }
    )  # fmt: skip

    parameter: str = Field(description="The derivative.")
    given: float = Field(description="Its value in the model as given, per rad.")
    fitted: float = Field(description="The baseline fit's estimate, per rad.")
    percent: float | None = Field(
        description="(fitted - given) / |given|, %; null when the given value is 0."
    )
    sigma: float | None = Field(
        description="(fitted - given) / standard error; null when not determined."
    )


class StructureOut(BaseModel):
    """The stepwise selection from the model as given (app.identification.stepwise)."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "chi_square_given": 5594.2,
                    "steps": [EXAMPLE_STEP],
                    "derivatives": [],
                    "effects": ["unsteady_tail_sideforce"],
                    "shifts": [],
                    "status": "complete",
                }
            ]
        }
    )

    chi_square_given: float = Field(description="Chi-square of the model as given.")
    steps: list[StepOut] = Field(description="The terms entered, in order.")
    derivatives: list[str] = Field(
        description="The derivative corrections entered: the baseline's free derivatives "
        "(every other derivative held at its given value)."
    )
    effects: list[str] = Field(description="The effects that entered the selection.")
    shifts: list[DerivativeMoveOut] = Field(
        description="Each freed derivative's move in the baseline."
    )
    status: Literal["complete", "time_limit", "fallback"] = Field(
        description="time_limit: the selection's half of the budget ran out. fallback: the "
        "selected model stayed beyond the noise and the conventional set of free derivatives "
        "(see `free`) fits better (chi-square + k ln n): far from the data the F-to-enter "
        "test has little power, so the baseline frees that set with the selected ones."
    )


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
                    "misfit": {
                        "reduced_chi_square": 6.2,
                        "noise_limit": 1.17,
                        "within_noise": False,
                        "residual_correlation": 0.4,
                    },
                    "tolerance": {
                        "magnitude_db": 0.5,
                        "phase_deg": 3.8,
                        "derivative_percent": 10.0,
                    },
                    "replicates": 0,
                    "verdict": {
                        "missing_effect": "unsteady_sidewash",
                        "kind": "missing_single_record",
                        "findings": [],
                        "explanation": "...",
                    },
                    "untried": [],
                    "inapplicable": {},
                    "not_tried": {},
                    "unknown": ["Ixz"],
                    "assumed": {
                        "Ixz": "not stated (by the request or preset 'navion'): 0 "
                        "assumed, and its correction inertia_coupling tried"
                    },
                    "baseline_model": {"aircraft": {"preset": "navion"}, "effects": []},
                    "baseline_modes": [EXAMPLE_FITTED_MODE],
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
    misfit: MisfitOut = Field(
        description="The baseline fit's reduced chi-square against its noise limit."
    )
    tolerance: ToleranceSpec = Field(description="The modelling tolerance used.")
    replicates: int = Field(description="Number of replicate records candidates were checked on.")
    ranking: list[CandidateOut] = Field(
        description="Candidates, best first: acceptable ones (significant, identifiable, "
        "plausible) first, then by BIC."
    )
    verdict: Verdict = Field(description="The missing effect, or none, in words.")
    untried: list[str] = Field(description="Candidates not tried (time limit).")
    inapplicable: dict[str, str] = Field(
        default_factory=dict,
        description="Catalog effects left out because they cannot act on this aircraft, each "
        "with the reason (the seed's tail effects on an aircraft that gives no fin; an effect "
        "whose term the aircraft has among its own derivatives).",
    )
    structure: "StructureOut | None" = Field(
        None,
        description="With `free` null: the stepwise selection from the model as given that "
        "chose the baseline's free derivatives (effects competing for entry); null when the "
        "request named the free parameters.",
    )
    not_tried: dict[str, str] = Field(
        default_factory=dict,
        description="The other catalog effects not tried, each with why: already in the model, "
        "needing the user's data, replacing a term already replaced, correcting a stated "
        "property (held: list it in unknown to try it), or not among `effects`.",
    )
    unknown: list[str] = Field(
        default_factory=list,
        description="The known properties treated as unknown, whose corrections are "
        "candidates: those the request lists in `unknown`, and those its aircraft does not "
        "state (see `assumed`).",
    )
    assumed: dict[str, str] = Field(
        default_factory=dict,
        description="Properties neither the request nor its preset states, by name: the value "
        "assumed and what the diagnosis did about it; and inputs a time-history record lacks "
        "(delta_a, delta_r), held at trim as the request states (measurement.held), which the "
        "verdict's explanation repeats.",
    )
    baseline_model: dict[str, Any] = Field(
        description="The baseline fit's model (ModelSpec JSON), ready to POST again."
    )
    baseline_modes: list[FittedModeOut] | None = Field(
        None,
        description="The baseline fit's lateral modes with their standard deviations (as "
        "POST /v1/fit's modes). Null only in diagnoses a study stored before they were "
        "reported.",
    )


def diagnosis_data(d: Diagnosis, request: DiagnoseRequest) -> dict[str, Any]:
    """A :class:`Diagnosis` as plain data in the shape of :class:`DiagnoseResponse`; what the
    measurement assumed (inputs held at trim) is in ``assumed`` and closes the explanation."""
    baseline = comparison_data(d.baseline_comparison)
    accepted = next((c for c in d.ranking if c.acceptable), None)
    held = held_statements(request.measurement.to_measurement())
    return {
        "status": d.status,
        "significance_level": SIGNIFICANCE,
        "baseline": cost_data(
            baseline, d.baseline.chi_square_after, d.baseline.reduced_chi_square_after
        ),
        "failing_bands": baseline["failing_bands"],
        "noise_scale_estimated": d.baseline.noise_scale_estimated,
        "misfit": {
            "reduced_chi_square": d.baseline_residual.reduced_chi_square,
            "noise_limit": d.baseline_residual.upper_limit,
            "within_noise": d.baseline_residual.within_noise,
            "residual_correlation": d.baseline_residual.correlation,
        },
        "tolerance": asdict(d.tolerance),
        "replicates": d.replicates,
        "ranking": [_candidate(c, c is accepted) for c in d.ranking],
        "verdict": {
            "missing_effect": d.missing_effect,
            "kind": d.kind,
            "findings": [asdict(f) for f in d.findings],
            "explanation": _with_held(d.explanation, held),
        },
        "untried": list(d.untried),
        "inapplicable": d.inapplicable,
        "structure": None if d.structure is None else _structure(d),
        "not_tried": d.not_tried,
        "unknown": request.unknown_properties(),
        "assumed": {**_assumed(d, request), **held},
        "baseline_model": fitted_model(request.model, d.baseline.model),
        "baseline_modes": modes_data(d.baseline),
    }


def _with_held(explanation: str, held: dict[str, str]) -> str:
    """The explanation, followed by what the measurement assumed of inputs it lacks."""
    if not held:
        return explanation
    words = "; ".join(f"{name} {statement}" for name, statement in held.items())
    return f"{explanation} The measurement assumed: {words}."


def _structure(d: Diagnosis) -> dict[str, Any]:
    """The stepwise selection's steps, and what the baseline fit did to the derivatives it
    freed: each one's shift from its given value, % and in sigma."""
    assert d.structure is not None
    s = d.structure
    shifts = []
    for name, initial in s.given_values.items():
        estimate = d.baseline.estimates[name]
        change = estimate.value - initial
        shifts.append({
            "parameter": name, "given": initial, "fitted": estimate.value,
            "percent": 100.0 * change / abs(initial) if initial else None,
            "sigma": change / estimate.std if estimate.std else None,
        })  # fmt: skip
    return {
        "chi_square_given": s.chi_square_given,
        "steps": [asdict(step) for step in s.steps],
        "derivatives": list(s.derivatives),
        "effects": list(s.effects),
        "shifts": shifts,
        "status": s.status,
    }


def _assumed(d: Diagnosis, request: DiagnoseRequest) -> dict[str, str]:
    """What the diagnosis assumed of each property the aircraft does not state, and did."""
    aircraft = request.model.aircraft
    source = "the request" + ("" if aircraft.preset is None else f" or preset {aircraft.preset!r}")
    tried = {c.effect for c in d.ranking}
    notes = {}
    for name in aircraft.unstated:
        corrections = [e for e, effect in CATALOG.items() if effect.corrects_known == name]
        head = f"not stated (by {source}): {getattr(aircraft, name):g} assumed"
        left = [e for e in corrections if e not in tried]
        if not left:
            notes[name] = f"{head}, and its correction {' and '.join(corrections)} tried"
            continue
        why = "; ".join(f"{e}: {d.not_tried.get(e, 'not reached (time limit)')}" for e in left)
        notes[name] = f"{head} and unknown, but its correction was not tried ({why})"
    return notes


def _candidate(c: Candidate, accepted: bool) -> dict[str, Any]:
    """One :class:`CandidateOut`; the modes with their sigma only for the ``accepted`` one."""
    comparison = comparison_data(c.comparison)
    r = c.relevance
    return {
        "effect": c.effect,
        "description": CATALOG[c.effect].description,
        "parameters": {n: {"value": e.value, "std": e.std} for n, e in c.parameters.items()},
        "held": list(c.held),
        "added_parameters": c.added_parameters,
        "delta_chi_square": c.delta_chi_square,
        "statistic": c.statistic,
        "p_value": c.p_value,
        "delta_bic": c.delta_bic,
        "identifiable": c.identifiable,
        "aliases": list(c.aliases),
        "plausible": c.plausible,
        "fit_status": c.fit.status,
        "after": cost_data(comparison, c.fit.chi_square_after, c.fit.reduced_chi_square_after),
        "failing_bands_after": comparison["failing_bands"],
        "finding": c.finding,
        "share_of_excess": c.share_of_excess,
        "correlation_factor": c.residual.correlation_factor,
        "magnitude_change_db": r.magnitude_change_db,
        "phase_change_deg": r.phase_change_deg,
        "largest_shift": None
        if r.largest_shift is None
        else {
            "parameter": r.largest_shift,
            "percent": r.shift_percent if r.shift_resolved else None,
            "sigma": r.shift_sigma if math.isfinite(r.shift_sigma) else None,
        },
        "undetermined": list(r.undetermined),
        "practical": r.practical,
        "replication": [asdict(x) for x in c.replication],
        "explanation": c.explanation,
        "modes": modes_data(c.fit) if accepted else None,
    }

"""Which physical effect is missing? Fit every candidate effect of the catalog in turn, and ask
whether it explains the data better than the model without it, by enough to matter, and again
on records it was not fitted to.

For each candidate the model is refitted with the same free parameters plus the effect's own.
A candidate is named (``acceptable``) only when it is:

- **significant**: the drop of chi-square, tested as :mod:`app.identification.significance`
  says (likelihood ratio, or F with an estimated scale, both corrected for model error and for
  residuals correlated along frequency), Bonferroni-corrected for the candidates tried;
- **identifiable**: its signature is not reproduced by the free parameters;
- **plausible**: its fitted parameters inside their bounds, not pinned at one;
- **determined** and **practical** (:mod:`app.identification.relevance`): its parameters'
  Cramer-Rao bounds within 20 % of their values, and it changes the fitted response or a free
  derivative by more than the modelling tolerance;
- **replicated** (:mod:`app.identification.replication`), when other records of the same test
  point are given: it predicts each of them better than the baseline does.

Effects that correct a known mass property (``inertia_coupling``: ``Ixz``) are tried only when
the user marks the property unknown. The diagnosis only ever sees the model and the
measurements, never how the data was made.
"""

import math
import time
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from app.identification.compare import Comparison, compare_model, describe
from app.identification.fit import Estimate, FitResult, Prior, default_free, fit
from app.identification.jacobian import log_response_derivatives
from app.identification.measurement import FrequencyMeasurement
from app.identification.misfit import describe_misfit
from app.identification.relevance import Relevance, Tolerance, relevance
from app.identification.replication import Replication, replicate
from app.identification.residuals import WeightedData
from app.identification.significance import ResidualStatistics, drop_test
from app.identification.verdict import Evidence, Finding, Leftover, decide, explain
from app.physics.effects import CATALOG, Effect
from app.physics.model import LateralModel

SIGNIFICANCE = 0.01
"""Family-wise significance level of the diagnosis (after the Bonferroni correction)."""

ALIAS_RESIDUAL = 0.02
"""An effect is not identifiable when the free parameters reproduce all but this fraction of
the norm of one of its (weighted) sensitivity columns."""

ALIAS_SHARE = 0.2
"""A free parameter is named as an alias when it carries at least this share of the
reproduced signature."""

DEFAULT_TOLERANCE = Tolerance()
"""The modelling tolerance of :mod:`app.identification.relevance`: 0.5 dB, 3.8 deg, 10 %."""

KNOWN_PROPERTIES = ("Ixz",)
"""Aircraft properties known from weight and balance, which an effect may correct only when
the user marks them unknown."""

FINDINGS = ("missing", "not_replicated", "minor", "not_determined", "aliased", "implausible")
"""What a tested candidate can be, in the order the verdict weighs them (besides
``not_significant``)."""


@dataclass(frozen=True)
class Candidate:
    """One candidate effect, fitted and tested.

    Attributes
    ----------
    effect : its name
    parameters : the effect's fitted parameters, ``"<effect>.<param>"`` -> estimate
    held : its parameters held at their defaults because the data did not determine them
    fit : the refit with the effect added
    comparison : the refit model against the measurement (J, failing bands)
    residual : what the refit leaves (chi-square, correlation along frequency)
    added_parameters : ``k``, the number of parameters the effect adds
    delta_chi_square : drop of chi-square from the baseline fit (>= 0 for nested models)
    share_of_excess : the fraction of the baseline's excess chi-square (beyond its degrees of
        freedom) that the drop removes, in [0, 1]; 0 when the baseline is within the noise
    statistic : ``"chi2"`` (likelihood ratio) or ``"F"`` (estimated scale or model error)
    p_value : Bonferroni-corrected p-value of the drop
    delta_bic : ``BIC(candidate) - BIC(baseline)`` in units of the refit's variance scale and
        correlation factor; negative when the effect is worth its parameters
    identifiable : False when the free parameters can reproduce the effect's signature
    aliases : the free parameters it cannot be told from (empty when identifiable)
    plausible : every fitted parameter inside its bounds and not pinned at one
    relevance : how much it changes the fitted model; whether that matters
    replication : its verdict on each replicate (empty with one record)
    explanation : a sentence on this candidate
    """

    effect: str
    parameters: dict[str, Estimate]
    held: tuple[str, ...]
    fit: FitResult
    comparison: Comparison
    residual: ResidualStatistics
    added_parameters: int
    delta_chi_square: float
    share_of_excess: float
    statistic: str
    p_value: float
    delta_bic: float
    identifiable: bool
    aliases: tuple[str, ...]
    plausible: bool
    relevance: Relevance
    replication: tuple[Replication, ...]
    explanation: str

    @property
    def significant(self) -> bool:
        return self.p_value < SIGNIFICANCE

    @property
    def finding(self) -> str:
        """``"missing"`` when the verdict may name it, else the first test it fails:
        ``not_significant``, ``aliased``, ``implausible``, ``not_determined``, ``minor`` or
        ``not_replicated``."""
        if not self.significant:
            return "not_significant"
        if not self.identifiable:
            return "aliased"
        if not self.plausible:
            return "implausible"
        if self.relevance.undetermined:
            return "not_determined"
        if not self.relevance.practical:
            return "minor"
        if not all(r.confirmed for r in self.replication):
            return "not_replicated"
        return "missing"

    @property
    def acceptable(self) -> bool:
        """Passes every test (module docstring): a candidate the verdict may name."""
        return self.finding == "missing"


@dataclass(frozen=True)
class Diagnosis:
    """The outcome of :func:`diagnose`.

    Attributes
    ----------
    baseline : the fit of the model as given
    baseline_comparison : its comparison with the measurement
    baseline_residual : what the baseline fit leaves (chi-square against its distribution)
    ranking : every candidate, best first (acceptable ones first, then by BIC)
    missing_effect : the effect the verdict names, or None
    kind : the verdict as a word: ``missing_confirmed``, ``missing_single_record``,
        ``inseparable``, ``not_replicated``, ``out_of_catalog``, ``not_determined``, ``minor``
        or ``nothing_missing``
    findings : every finding, the verdict's first
    explanation : the verdict, in sentences
    tolerance : the modelling tolerance used
    replicates : number of other records the candidates were checked on
    status : ``"complete"``, or ``"time_limit"`` when some candidates were not tried
    untried : candidates not tried (time limit)
    inapplicable : catalog effects left out because they cannot act on the aircraft, each with
        the reason (e.g. the seed's tail effects on a whole-airframe aircraft)
    """

    baseline: FitResult
    baseline_comparison: Comparison
    baseline_residual: ResidualStatistics
    ranking: list[Candidate]
    missing_effect: str | None
    kind: str
    findings: list[Finding]
    explanation: str
    tolerance: Tolerance
    replicates: int
    status: str
    untried: tuple[str, ...]
    inapplicable: dict[str, str]


def candidates(model: LateralModel, unknown: Collection[str] = ()) -> list[str]:
    """Catalog effects that may be tried on ``model``: not already in it, not replacing a term
    an effect of the model already replaces, not needing user data (required settings, such as
    a transfer function or a table), able to act on its aircraft (:func:`inapplicable`), and
    not correcting a known property (``Ixz``) unless it is in ``unknown``."""
    present = {e.name for e in model.effects}
    replaced = {e.replaces for e in model.effects if e.replaces}
    left_out = inapplicable(model)
    return [
        name
        for name, effect in CATALOG.items()
        if name not in present
        and not effect.required_settings
        and effect.replaces not in replaced
        and name not in left_out
        and (effect.corrects_known is None or effect.corrects_known in unknown)
    ]


def inapplicable(model: LateralModel) -> dict[str, str]:
    """The catalog effects (without required settings) that cannot act on ``model``'s
    aircraft, each with the reason (:meth:`Effect.why_inapplicable`)."""
    reasons = {
        name: effect().why_inapplicable(model.aircraft)
        for name, effect in CATALOG.items()
        if not effect.required_settings
    }
    return {name: reason for name, reason in reasons.items() if reason}


@dataclass(frozen=True)
class _Context:
    """What every candidate is tested against."""

    measurement: FrequencyMeasurement
    data: WeightedData
    free: tuple[str, ...]
    priors: Mapping[str, Prior] | None
    baseline: FitResult
    baseline_residual: ResidualStatistics
    replicates: tuple[WeightedData, ...]
    tolerance: Tolerance
    tested: int


def diagnose(
    model: LateralModel,
    measurement: FrequencyMeasurement,
    free: Sequence[str] | None = None,
    priors: Mapping[str, Prior] | None = None,
    *,
    effects: Sequence[str] | None = None,
    replicates: Sequence[FrequencyMeasurement] = (),
    tolerance: Tolerance = DEFAULT_TOLERANCE,
    unknown: Collection[str] = (),
    time_limit_s: float = 30.0,
) -> Diagnosis:
    """Rank the catalog's effects by how well each explains what ``model`` misses.

    Parameters
    ----------
    model : the user's model (its values are the starting point of every fit)
    measurement : the measured frequency response (record 1: every fit is to it)
    free : the parameters free in every fit (default: :func:`default_free` of ``model``)
    priors : priors on free parameters, as in :func:`fit`
    effects : candidates to try (default: :func:`candidates`)
    replicates : other measurements of the same test point (records 2, 3, ...), on which a
        candidate must confirm itself (:mod:`app.identification.replication`)
    tolerance : the modelling tolerance below which an effect is minor
    unknown : known properties (:data:`KNOWN_PROPERTIES`) the user marks unknown, so that the
        effects correcting them are tried
    time_limit_s : wall-clock budget, s; candidates not reached are listed as untried

    Returns
    -------
    Diagnosis
    """
    deadline = time.perf_counter() + time_limit_s
    names = tuple(default_free(model, measurement.channels) if free is None else free)
    baseline = fit(model, measurement, names, priors, time_limit_s=time_limit_s)
    baseline_comparison = compare_model(baseline.model, measurement)
    data = WeightedData.from_measurement(measurement)
    tried = list(candidates(model, unknown) if effects is None else effects)
    context = _Context(
        measurement, data, names, priors, baseline,
        baseline.residual,
        tuple(WeightedData.from_measurement(m) for m in replicates), tolerance, len(tried),
    )  # fmt: skip
    ranking, untried = [], []
    for effect in tried:
        if deadline <= time.perf_counter():
            untried.append(effect)
            continue
        ranking.append(_try(context, CATALOG[effect](), deadline))
    ranking = [
        replace(c, explanation=explain(c, baseline_comparison, tolerance))
        for c in _with_bic(ranking)
    ]
    ranking.sort(key=lambda c: (not c.acceptable, FINDINGS.index(c.finding)
                                if c.significant else len(FINDINGS), c.delta_bic))  # fmt: skip
    accepted = next((c for c in ranking if c.acceptable), None)
    verdict = decide(
        Evidence(
            context.baseline_residual, baseline_comparison, ranking, len(tried), tolerance,
            _leftover(baseline, baseline_comparison, context.baseline_residual, measurement,
                      tolerance),
            None if accepted is None else _leftover(
                accepted.fit, accepted.comparison, accepted.residual, measurement, tolerance
            ),
        )
    )  # fmt: skip
    return Diagnosis(
        baseline=baseline,
        baseline_comparison=baseline_comparison,
        baseline_residual=context.baseline_residual,
        ranking=ranking,
        missing_effect=verdict.missing_effect,
        kind=verdict.kind,
        findings=verdict.findings,
        explanation=verdict.explanation,
        tolerance=tolerance,
        replicates=len(replicates),
        status="time_limit" if untried else "complete",
        untried=tuple(untried),
        inapplicable=inapplicable(model),
    )


def _try(context: _Context, effect: Effect, deadline: float) -> Candidate:
    """Refit with ``effect`` added (from the baseline estimates) and test it. While some of
    its parameters are not determined and more than one is free, the least determined is held
    at its default (CIFER's model reduction: drop what the data cannot estimate) and the
    effect refitted with the others; the candidate keeps the last refit."""
    added = tuple(f"{effect.name}.{p}" for p in effect.values)
    candidate = _refit(context, effect, added, deadline)
    while candidate.significant and candidate.relevance.undetermined and len(added) > 1:
        worst = max(candidate.relevance.undetermined, key=lambda n: _std_percent(candidate, n))
        added = tuple(n for n in added if n != worst)
        held = (*candidate.held, worst)
        candidate = replace(_refit(context, effect, added, deadline), held=held)
    return candidate


def _std_percent(candidate: Candidate, name: str) -> float:
    std = candidate.parameters[name].std_percent
    return math.inf if std is None else std


def _refit(context: _Context, effect: Effect, added: tuple[str, ...], deadline: float) -> Candidate:
    """The candidate of ``effect`` with the parameters ``added`` free (the others at their
    defaults)."""
    baseline = context.baseline
    model = LateralModel(baseline.model.aircraft, (*baseline.model.effects, effect))
    free = context.free + added
    refit = fit(
        model, context.measurement, free, context.priors,
        time_limit_s=max(deadline - time.perf_counter(), 1e-3),
    )  # fmt: skip
    residual = refit.residual
    drop = max(baseline.chi_square_after - refit.chi_square_after, 0.0)
    statistic, p_value = drop_test(drop, len(added), residual)
    excess = context.baseline_residual.excess
    aliases = _aliases(refit, context.data, context.free, added)
    return Candidate(
        effect=effect.name,
        parameters={name: refit.estimates[name] for name in added},
        held=(),
        fit=refit,
        comparison=compare_model(refit.model, context.measurement),
        residual=residual,
        added_parameters=len(added),
        delta_chi_square=drop,
        share_of_excess=min(drop / excess, 1.0) if excess > 0 else 0.0,
        statistic=statistic,
        p_value=min(1.0, p_value * context.tested),
        delta_bic=math.nan,
        identifiable=not aliases,
        aliases=aliases,
        plausible=all(_inside(effect, name, refit.estimates[name]) for name in added),
        relevance=relevance(baseline, refit, added, context.data, context.tolerance),
        replication=replicate(baseline.model, refit.model, len(added), context.replicates),
        explanation="",
    )


def _with_bic(ranking: list[Candidate]) -> list[Candidate]:
    """The candidates with their ``Delta BIC = -Delta chi^2 / (s^2 kappa) + k ln n``, on one
    scale for all: the variance scale and correlation factor of the best-fitting refit, the
    best estimate of the noise that a right model leaves (a model error shrinks every
    candidate's evidence alike, and the gaps between them with it)."""
    if not ranking:
        return ranking
    best = min(ranking, key=lambda c: c.residual.chi_square).residual
    scale = best.variance_scale * best.correlation_factor
    return [
        replace(
            c,
            delta_bic=-c.delta_chi_square / scale
            + c.added_parameters * math.log(c.fit.degrees_of_freedom + len(c.fit.estimates)),
        )
        for c in ranking
    ]


def _inside(effect: Effect, name: str, estimate: Estimate) -> bool:
    """True when ``estimate`` lies strictly inside its parameter's bounds (not pinned)."""
    spec = next(p for p in effect.parameters if f"{effect.name}.{p.name}" == name)
    margin = 1e-6 * (spec.upper - spec.lower)
    return spec.lower + margin < estimate.value < spec.upper - margin


def _aliases(
    refit: FitResult, data: WeightedData, free: tuple[str, ...], added: tuple[str, ...]
) -> tuple[str, ...]:
    """The free parameters that reproduce the effect's signature, or () when they cannot.

    The weighted sensitivity of the residuals to each of the effect's parameters is projected
    on the span of the free parameters' sensitivities (least squares on unit-norm columns);
    when the part left over is below :data:`ALIAS_RESIDUAL` of the column's norm, the effect
    cannot be told from the free parameters, which are named by their share of the projection.
    """
    values = refit.model.parameter_values()
    names = free + added
    theta = np.array([values[name] for name in names])
    _, derivatives = log_response_derivatives(refit.model, data.omega, names, theta, data.pairs)
    J = data.jacobian(derivatives)
    norms = np.linalg.norm(J, axis=0)
    norms[norms == 0] = 1.0
    J = J / norms
    base, signature = J[:, : len(free)], J[:, len(free) :]
    coefficients, *_ = np.linalg.lstsq(base, signature, rcond=None)
    leftover = np.linalg.norm(signature - base @ coefficients, axis=0)
    if np.all(leftover > ALIAS_RESIDUAL):
        return ()
    worst = int(np.argmin(leftover))
    share = np.abs(coefficients[:, worst]) / np.sum(np.abs(coefficients[:, worst]))
    order = np.argsort(-share)
    return tuple(free[i] for i in order if share[i] >= ALIAS_SHARE) or (free[order[0]],)


def _leftover(
    fit_result: FitResult,
    comparison: Comparison,
    residual: ResidualStatistics,
    measurement: FrequencyMeasurement,
    tolerance: Tolerance,
) -> Leftover | None:
    """The misfit a fit leaves beyond the noise and beyond the tolerance (a failing band whose
    mean error exceeds it), described (:func:`describe_misfit`), or None."""
    if residual.within_noise:
        return None
    large = [
        band
        for band in comparison.failing_bands
        if abs(band.magnitude_error_db) > tolerance.magnitude_db
        or abs(band.phase_error_deg) > tolerance.phase_deg
    ]
    if not large:
        return None
    misfit = None if fit_result.noise_scale_estimated else describe_misfit(fit_result, measurement)
    if misfit is None:  # the scale is unknown: the bands say where, nothing can say how much
        where = "; ".join(describe(band) for band in large[:3])
        return Leftover(f"The misfit left sits in {where}.", None, None, None)
    correction = misfit.low_order
    return Leftover(
        misfit.description,
        misfit.proposal,
        None if correction is None else correction.chi_square_after,
        None if correction is None else len(correction.values),
    )

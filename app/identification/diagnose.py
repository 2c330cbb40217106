"""Which physical effect is missing? Fit every candidate effect of the catalog in turn, and test
whether it explains the data significantly better than the model without it.

For each candidate the model is refitted with the same free parameters plus the effect's own.
The nested models are compared by the drop in chi-square: a likelihood-ratio test
(``Delta chi^2 ~ chi^2(k)``) when the measurement's noise scale is known, an F test
(``F = (Delta chi^2 / k) / (chi^2 / nu) ~ F(k, nu)``) when it was estimated from the residuals;
p-values are Bonferroni-corrected for the number of candidates tried. Before a candidate may be
named, its signature must not be reproducible by the free parameters (identifiability) and its
fitted parameters must be physically plausible (inside their bounds, not pinned at one).
The diagnosis only ever sees the model and the measurement, never how the data was made.
"""

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy import stats

from app.identification.compare import Comparison, compare_model
from app.identification.fit import Estimate, FitResult, Prior, default_free, fit
from app.identification.jacobian import log_response_derivatives
from app.identification.measurement import FrequencyMeasurement
from app.identification.residuals import WeightedData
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

DISTINGUISHABLE_BIC = 6.0
"""BIC difference above which two candidates count as distinguishable ("strong" evidence,
Kass and Raftery 1995)."""


@dataclass(frozen=True)
class Candidate:
    """One candidate effect, fitted and tested.

    Attributes
    ----------
    effect : its name
    parameters : the effect's fitted parameters, ``"<effect>.<param>"`` -> estimate
    fit : the refit with the effect added
    comparison : the refit model against the measurement (J, failing bands)
    added_parameters : ``k``, the number of parameters the effect adds
    delta_chi_square : drop of chi-square from the baseline fit (>= 0 for nested models)
    statistic : ``"chi2"`` (likelihood ratio, known noise) or ``"F"`` (estimated noise)
    p_value : Bonferroni-corrected p-value of the drop
    delta_bic : ``BIC(candidate) - BIC(baseline)``; negative when the effect is worth its
        parameters
    identifiable : False when the free parameters can reproduce the effect's signature
    aliases : the free parameters it cannot be told from (empty when identifiable)
    plausible : every fitted parameter inside its bounds and not pinned at one
    explanation : a sentence on this candidate
    """

    effect: str
    parameters: dict[str, Estimate]
    fit: FitResult
    comparison: Comparison
    added_parameters: int
    delta_chi_square: float
    statistic: str
    p_value: float
    delta_bic: float
    identifiable: bool
    aliases: tuple[str, ...]
    plausible: bool
    explanation: str

    @property
    def acceptable(self) -> bool:
        """Significant, identifiable and plausible: a candidate the verdict may name."""
        return self.p_value < SIGNIFICANCE and self.identifiable and self.plausible


@dataclass(frozen=True)
class Diagnosis:
    """The outcome of :func:`diagnose`.

    Attributes
    ----------
    baseline : the fit of the model as given
    baseline_comparison : its comparison with the measurement
    ranking : every candidate, best first (acceptable ones first, then by BIC)
    missing_effect : the effect the verdict names, or None
    explanation : the verdict, in sentences
    status : ``"complete"``, or ``"time_limit"`` when some candidates were not tried
    untried : candidates not tried (time limit)
    inapplicable : catalog effects left out because they cannot act on the aircraft, each with
        the reason (e.g. the seed's tail effects on a whole-airframe aircraft)
    """

    baseline: FitResult
    baseline_comparison: Comparison
    ranking: list[Candidate]
    missing_effect: str | None
    explanation: str
    status: str
    untried: tuple[str, ...]
    inapplicable: dict[str, str]


def candidates(model: LateralModel) -> list[str]:
    """Catalog effects that may be tried on ``model``: not already in it, not replacing a term
    an effect of the model already replaces, not needing user data (required settings, such as
    a transfer function or a table), and able to act on its aircraft (:func:`inapplicable`)."""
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


def diagnose(
    model: LateralModel,
    measurement: FrequencyMeasurement,
    free: Sequence[str] | None = None,
    priors: Mapping[str, Prior] | None = None,
    *,
    effects: Sequence[str] | None = None,
    time_limit_s: float = 30.0,
) -> Diagnosis:
    """Rank the catalog's effects by how well each explains what ``model`` misses.

    Parameters
    ----------
    model : the user's model (its values are the starting point of every fit)
    measurement : the measured frequency response
    free : the parameters free in every fit (default: :func:`default_free` of ``model``)
    priors : priors on free parameters, as in :func:`fit`
    effects : candidates to try (default: :func:`candidates`)
    time_limit_s : wall-clock budget, s; candidates not reached are listed as untried

    Returns
    -------
    Diagnosis
    """
    deadline = time.perf_counter() + time_limit_s
    names = tuple(default_free(model, measurement.channels) if free is None else free)
    baseline = fit(model, measurement, names, priors, time_limit_s=time_limit_s)
    baseline_comparison = compare_model(baseline.model, measurement)
    tried = list(candidates(model) if effects is None else effects)
    ranking, untried = [], []
    for effect in tried:
        remaining = deadline - time.perf_counter()
        if remaining <= 0:
            untried.append(effect)
            continue
        candidate = _try(baseline, measurement, names, priors, CATALOG[effect](), remaining)
        ranking.append(_explained(_corrected(candidate, len(tried)), baseline_comparison.J))
    ranking.sort(key=lambda c: (not c.acceptable, c.delta_bic))
    missing, explanation = _verdict(baseline, baseline_comparison, ranking, len(tried))
    status = "time_limit" if untried else "complete"
    return Diagnosis(baseline, baseline_comparison, ranking, missing, explanation, status,
                     tuple(untried), inapplicable(model))  # fmt: skip


def _try(
    baseline: FitResult,
    measurement: FrequencyMeasurement,
    free: tuple[str, ...],
    priors: Mapping[str, Prior] | None,
    effect: Effect,
    time_limit_s: float,
) -> Candidate:
    """Refit with ``effect`` added (from the baseline estimates) and test it."""
    model = LateralModel(baseline.model.aircraft, (*baseline.model.effects, effect))
    added = tuple(f"{effect.name}.{p}" for p in effect.values)
    refit = fit(model, measurement, free + added, priors, time_limit_s=time_limit_s)
    drop = max(baseline.chi_square_after - refit.chi_square_after, 0.0)
    statistic, p_value = _significance(drop, len(added), refit)
    points = refit.degrees_of_freedom + len(free) + len(added)
    delta_bic = -drop + len(added) * math.log(points)
    if baseline.noise_scale_estimated:  # chi-square in units of the estimated noise variance
        delta_bic = -drop / refit.noise_variance_factor + len(added) * math.log(points)
    aliases = _aliases(refit, measurement, free, added)
    plausible = all(_inside(effect, name, est) for name, est in _effect_estimates(refit, added))
    return Candidate(
        effect=effect.name,
        parameters=dict(_effect_estimates(refit, added)),
        fit=refit,
        comparison=compare_model(refit.model, measurement),
        added_parameters=len(added),
        delta_chi_square=drop,
        statistic=statistic,
        p_value=p_value,
        delta_bic=delta_bic,
        identifiable=not aliases,
        aliases=aliases,
        plausible=plausible,
        explanation="",
    )


def _corrected(c: Candidate, tested: int) -> Candidate:
    """``c`` with its p-value Bonferroni-corrected for ``tested`` candidates."""
    return replace(c, p_value=min(1.0, c.p_value * tested))


def _significance(drop: float, added: int, refit: FitResult) -> tuple[str, float]:
    """Uncorrected p-value of a chi-square drop ``drop`` from adding ``added`` parameters."""
    if not refit.noise_scale_estimated:
        return "chi2", float(stats.chi2.sf(drop, added))
    nu = refit.degrees_of_freedom
    F = (drop / added) / (refit.chi_square_after / nu)
    return "F", float(stats.f.sf(F, added, nu))


def _effect_estimates(refit: FitResult, added: tuple[str, ...]) -> list[tuple[str, Estimate]]:
    return [(name, refit.estimates[name]) for name in added]


def _inside(effect: Effect, name: str, estimate: Estimate) -> bool:
    """True when ``estimate`` lies strictly inside its parameter's bounds (not pinned)."""
    spec = next(p for p in effect.parameters if f"{effect.name}.{p.name}" == name)
    margin = 1e-6 * (spec.upper - spec.lower)
    return spec.lower + margin < estimate.value < spec.upper - margin


def _aliases(
    refit: FitResult,
    measurement: FrequencyMeasurement,
    free: tuple[str, ...],
    added: tuple[str, ...],
) -> tuple[str, ...]:
    """The free parameters that reproduce the effect's signature, or () when they cannot.

    The weighted sensitivity of the residuals to each of the effect's parameters is projected
    on the span of the free parameters' sensitivities (least squares on unit-norm columns);
    when the part left over is below :data:`ALIAS_RESIDUAL` of the column's norm, the effect
    cannot be told from the free parameters, which are named by their share of the projection.
    """
    data = WeightedData.from_measurement(measurement)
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


def _explained(c: Candidate, baseline_J: float) -> Candidate:
    """``c`` with its one-sentence explanation (``baseline_J``: J of the baseline fit)."""
    words = (
        f"{c.effect} ({c.added_parameters} parameter{'s' * (c.added_parameters > 1)}): "
        f"chi-square falls by {c.delta_chi_square:.1f}, J from {baseline_J:.1f} to "
        f"{c.comparison.J:.1f}, {_test_words(c)}, Delta BIC = {c.delta_bic:+.1f}"
    )
    if not c.identifiable:
        words += (
            f"; not identifiable: the free parameters {', '.join(c.aliases)} reproduce its "
            "signature (fix them or give them priors to test it)"
        )
    elif not c.plausible:
        words += "; its fitted parameters are not plausible (at or beyond a physical bound)"
    return replace(c, explanation=words + ".")


def _p(p: float) -> str:
    """``p < 1e-12`` or ``p = 0.0031``."""
    return "p < 1e-12" if p < 1e-12 else f"p = {p:.2g}"


def _verdict(
    baseline: FitResult, comparison: Comparison, ranking: list[Candidate], tested: int
) -> tuple[str | None, str]:
    """The missing effect (or None) and the explanation a person reads."""
    accepted = [c for c in ranking if c.acceptable]
    aliased = [c for c in ranking if not c.identifiable and c.p_value < SIGNIFICANCE]
    if not accepted:
        words = (
            f"No missing effect: none of the {tested} candidates tried lowers the misfit "
            f"significantly (family-wise level {SIGNIFICANCE:g}); the fitted model "
            f"(J = {comparison.J:.1f}, reduced chi-square "
            f"{baseline.reduced_chi_square_after:.2f}) is adequate within the noise."
        )
        if aliased:
            words += " " + " ".join(c.explanation for c in aliased)
        return None, words
    best = accepted[0]
    words = (
        f"Missing: {CATALOG[best.effect].description} Refitted as it is, the model has "
        f"J = {comparison.J:.1f} (reduced chi-square {baseline.reduced_chi_square_after:.2f}); "
        f"adding {best.effect} "
        f"({best.added_parameters} parameter{'s' * (best.added_parameters > 1)}) and refitting "
        f"lowers them to {best.comparison.J:.1f} ({best.fit.reduced_chi_square_after:.2f}); "
        f"{_test_words(best)}."
    )
    words += _bands_words(comparison, best.comparison)
    others = [c for c in ranking if c is not best and c.p_value < SIGNIFICANCE]
    if others:
        runner = others[0]
        gap = runner.delta_bic - best.delta_bic
        tell = "distinguishable" if gap > DISTINGUISHABLE_BIC else "NOT distinguishable"
        words += (
            f" Runner-up: {runner.effect}, {tell} (BIC higher by {gap:.1f}"
            f"{'' if gap > DISTINGUISHABLE_BIC else '; the data cannot tell the two apart'})."
        )
    return best.effect, words


def _test_words(c: Candidate) -> str:
    test = "likelihood-ratio" if c.statistic == "chi2" else "F-test"
    return f"{test} {_p(c.p_value)} after correcting for the candidates tried"


def _bands_words(before: Comparison, after: Comparison) -> str:
    """Which failing bands disappear with the effect."""
    if not before.failing_bands:
        return ""
    remaining = len(after.failing_bands)
    where = "; ".join(
        f"{b.channel} {b.start:.2g}-{b.stop:.2g} rad/s" for b in before.failing_bands[:3]
    )
    if remaining == 0:
        return f" The failing bands ({where}) disappear."
    return f" Failing bands before: {where}; {remaining} remain after."

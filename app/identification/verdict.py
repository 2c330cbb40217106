"""The diagnosis in words a person acts on, and as a kind a dashboard colours.

One measure throughout: the fit minimises chi-square, the tests judge its fall, and the verdict
quotes the reduced chi-square ``chi^2 / nu`` against the noise's limit, with CIFER's J (coherence
weighted, :mod:`app.identification.compare`) beside it. The two usually fall together; J can
rise while chi-square falls, because J weighs points by coherence and chi-square by their
stated standard deviations, and the verdict says so when it happens.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from app.identification.candidate import Candidate
from app.identification.compare import J_ACCEPTABLE, J_NEARLY_INDISTINGUISHABLE, Comparison
from app.identification.relevance import MAX_CRAMER_RAO_PERCENT, Tolerance
from app.identification.significance import ResidualStatistics
from app.physics.channels import pair_name
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.modes import Mode

DISTINGUISHABLE_BIC = 6.0
"""BIC difference above which two candidates count as distinguishable ("strong" evidence,
Kass and Raftery 1995)."""

KIND_OF_FINDING = {
    "not_replicated": "not_replicated",
    "aliased": "inseparable",
    "not_determined": "not_determined",
    "minor": "minor",
    "implausible": "minor",
}
"""The verdict's kind when nothing is named and the best finding is of this kind."""


@dataclass(frozen=True)
class Finding:
    """One thing the diagnosis found, for a dashboard to colour.

    Attributes
    ----------
    kind : ``missing``, ``not_replicated``, ``minor``, ``not_determined``, ``aliased``,
        ``implausible``, ``inseparable``, ``out_of_catalog`` or ``partial`` (a candidate that
        explains less than the out-of-catalog correction)
    effects : the effects it is about (two for ``inseparable``, none for ``out_of_catalog``)
    explanation : a sentence
    proposal : for ``out_of_catalog``, an effect (ModelSpec JSON) to add; else None
    """

    kind: str
    effects: tuple[str, ...]
    explanation: str
    proposal: dict[str, Any] | None = None


@dataclass(frozen=True)
class Leftover:
    """Misfit beyond the noise that the named effect (or, without one, the model) leaves.

    Attributes
    ----------
    description : where it sits and what it is the mark of, in words
    proposal : a ``custom_transfer`` on the channel where it sits (EffectSpec JSON), or None
    chi_square_after : the chi-square with that correction (the fit refitted to first order)
    parameters : the correction's number of parameters
    """

    description: str
    proposal: dict[str, Any] | None
    chi_square_after: float | None
    parameters: int | None

    def bic(self, points: int) -> float | None:
        """``chi^2 + m ln n`` of the model with the correction, or None without one."""
        if self.chi_square_after is None or self.parameters is None:
            return None
        return self.chi_square_after + self.parameters * math.log(points)


@dataclass(frozen=True)
class Verdict:
    kind: str
    missing_effect: str | None
    findings: list[Finding]
    explanation: str


def tolerance_words(tolerance: Tolerance) -> str:
    return (
        f"{tolerance.magnitude_db:g} dB or {tolerance.phase_deg:g} deg of response, "
        f"{tolerance.derivative_percent:g} % of a derivative"
    )


def misfit_words(residual: ResidualStatistics) -> str:
    """``reduced chi-square 2.31 (noise limit 1.17)``."""
    return (
        f"reduced chi-square {residual.reduced_chi_square:.2f} "
        f"(noise limit {residual.upper_limit:.2f})"
    )


def cifer_words(comparison: Comparison) -> str:
    """CIFER's per-pair guideline on ``comparison``: J <= 50 nearly indistinguishable from the
    data, <= 100 acceptable; the pairs above 100 named."""
    above = sorted(
        ((name, c.J) for name, c in comparison.channels.items() if c.J > J_ACCEPTABLE),
        key=lambda item: -item[1],
    )
    worst = max(c.J for c in comparison.channels.values())
    if above:
        listed = ", ".join(f"{pair_name(name)} {J:.0f}" for name, J in above)
        return f"By CIFER's guideline (J <= {J_ACCEPTABLE:g} per pair), not acceptable: {listed}."
    quality = "nearly indistinguishable" if worst <= J_NEARLY_INDISTINGUISHABLE else "acceptable"
    return f"By CIFER's guidelines every pair is {quality} (largest J {worst:.1f})."


def held_words(c: Candidate) -> str:
    """The parameters held, at what, and why that is an assumption."""
    if not c.held:
        return ""
    values = c.fit.model.parameter_values()
    defaults = {p.name: p.default for p in CATALOG[c.effect].parameters}
    parts = []
    for name in c.held:
        param = name.split(".", 1)[1]
        if values[name] != defaults[param]:
            origin = "the stepwise selection's estimate"
        elif c.effect in SEED_UNSTEADY:
            origin = "the seed's Navion's value: an assumption on another aircraft"
        else:
            origin = "the catalog's default"
        parts.append(f"{param} = {values[name]:.3g} ({origin})")
    return f"; held, as the data do not determine it beside the rest: {', '.join(parts)}"


def size_words(c: Candidate) -> str:
    """The fitted effect in physical words, then the Dutch roll without and with it."""
    effect = next(e for e in c.fit.model.effects if e.name == c.effect)
    values = {name.split(".", 1)[1]: e.value for name, e in c.parameters.items()}
    std = {name.split(".", 1)[1]: e.std for name, e in c.parameters.items()}
    words = effect.size_words(values, std, c.fit.model.aircraft) + held_words(c)
    if c.held_aliases:
        listed = ", ".join(c.held_aliases)
        words += (
            f"; the held {listed} together nearly reproduce its signature (multiple "
            "correlation >= 0.9 beyond the free parameters): its size rests on their given "
            "values (refit with them free, or with priors, if they are uncertain)"
        )
    before, after = c.dutch_roll_without, c.dutch_roll_with
    if before is not None and after is not None and effect.changes_dynamics:
        words += f"; Dutch roll {_dutch_roll(before)} without it, {_dutch_roll(after)} with it"
    return words


def _dutch_roll(mode: Mode) -> str:
    """The Dutch roll's natural frequency (rad/s) and damping ratio, or why there are none (a
    fit may move its roots onto the real axis, or the root search may not converge)."""
    if mode.natural_frequency_rad_s is None or mode.damping_ratio is None:
        root = complex(mode.eigenvalue)
        return f"not oscillatory (root {root.real if root.imag == 0 else root:.3g} 1/s)"
    return f"{mode.natural_frequency_rad_s:.3g} rad/s, damping ratio {mode.damping_ratio:.3f}"


def explain(c: Candidate, baseline: Comparison, tolerance: Tolerance) -> str:
    """One sentence on candidate ``c`` (``baseline``: the baseline fit's comparison)."""
    k = c.added_parameters
    r = c.relevance
    words = (
        f"{c.effect} ({k} parameter{'s' * (k > 1)}: {size_words(c)}): chi-square falls by "
        f"{c.delta_chi_square:.1f}"
        + (f" ({c.share_of_excess:.0%} of the excess)" if c.share_of_excess else "")
        + f", J from {baseline.J:.1f} to {c.comparison.J:.1f}, {_test_words(c)}, "
        f"Delta BIC = {c.delta_bic:+.1f}; it changes the fitted response by up to "
        f"{r.magnitude_change_db:.2g} dB and {r.phase_change_deg:.2g} deg"
    )
    if r.largest_shift is not None and r.shift_resolved:
        words += f" and {r.largest_shift} by {r.shift_percent:.2g} %"
    elif r.largest_shift is not None:
        words += (
            f" and {r.largest_shift} by {r.shift_sigma:.2g} sigma (its value is within "
            "2 sigma of zero, where a percentage is no measure)"
        )
    finding = c.finding
    if not c.identifiable:
        words += (
            f"; not identifiable: the free parameters {', '.join(c.aliases)} reproduce its "
            "signature (fix them, or give them priors, to test it)"
        )
    elif finding == "implausible":
        words += "; its fitted parameters are not plausible (at or beyond a physical bound)"
    elif finding == "not_determined":
        words += (
            f"; not determined: the data do not fix {', '.join(r.undetermined)} (Cramer-Rao "
            f"bound above {MAX_CRAMER_RAO_PERCENT:g} % of the value, or insensitivity above "
            "10 %)"
        )
    elif finding == "minor":
        words += f"; minor: within the modelling tolerance ({tolerance_words(tolerance)})"
    words += _replication_words(c)
    return words + "."


@dataclass(frozen=True)
class Evidence:
    """What the verdict weighs.

    Attributes
    ----------
    residual, comparison : what the baseline fit leaves, and its comparison
    ranking : every candidate, best first
    tested : the number of candidates tried
    tolerance : the modelling tolerance
    leftover : the baseline's misfit beyond the noise and the tolerance, or None
    leftover_after_best : what the best acceptable candidate leaves, or None
    together : the effects the stepwise selection entered together; each was tested by what it
        adds to the others, so two of them that pass are both missing, not rivals
    not_tried : catalog effects not tried (but applicable), each with why
    inapplicable : catalog effects that cannot act on the aircraft
    unknown : the known properties treated as unknown (their corrections are candidates)
    """

    residual: ResidualStatistics
    comparison: Comparison
    ranking: Sequence[Candidate]
    tested: int
    tolerance: Tolerance
    leftover: Leftover | None
    leftover_after_best: Leftover | None
    together: tuple[str, ...] = ()
    not_tried: Mapping[str, str] = field(default_factory=dict)
    inapplicable: Sequence[str] = ()
    unknown: Sequence[str] = ()


def decide(evidence: Evidence) -> Verdict:
    """The verdict (:func:`_decide`), its words ending with CIFER's per-pair guideline on the
    model it leaves: the named candidate's refit, else the baseline fit."""
    verdict = _decide(evidence)
    named = next((c for c in evidence.ranking if c.effect == verdict.missing_effect), None)
    final = evidence.comparison if named is None else named.comparison
    residual = evidence.residual if named is None else named.residual
    words = cifer_words(final)
    if residual.scale_known and not residual.within_noise:
        words += (
            f" (J measures the size of the misfit, not whether the data reject the model: "
            f"they do, {misfit_words(residual)})"
        )
    return replace(verdict, explanation=f"{verdict.explanation} {words}")


def _decide(evidence: Evidence) -> Verdict:
    """The verdict: a named effect, out-of-catalog misfit, the best finding, or nothing."""
    residual, comparison, ranking = evidence.residual, evidence.comparison, evidence.ranking
    tested, tolerance, leftover = evidence.tested, evidence.tolerance, evidence.leftover
    findings = [
        Finding(c.finding, (c.effect,), c.explanation)
        for c in ranking
        if c.significant and not c.acceptable
    ]
    accepted = [c for c in ranking if c.acceptable]
    undetermined = _better_but_undetermined(ranking)
    if accepted and undetermined is not None:
        return _undetermined_rival(undetermined, accepted[0], findings)
    if accepted and (evidence.leftover_after_best is None or not _beats(leftover, accepted[0])):
        also = [c for c in accepted[1:] if c.effect in evidence.together]
        if accepted[0].effect in evidence.together and also:
            return _named_together(residual, accepted[0], also, findings)
        return _named(residual, comparison, accepted, findings, evidence.leftover_after_best)
    if accepted and leftover is not None:
        best = accepted[0]
        words = (
            f"Not in the catalog: the best candidate, {best.effect}, explains only "
            f"{best.share_of_excess:.0%} of the excess chi-square (reduced chi-square "
            f"{residual.reduced_chi_square:.2f} to {best.residual.reduced_chi_square:.2f}), and "
            f"a correction outside the catalog explains more. {leftover.description}"
            f"{_not_tried_words(evidence)}"
        )
        finding = Finding(
            "out_of_catalog", (), leftover.description + _not_tried_words(evidence),
            leftover.proposal,
        )  # fmt: skip
        partial = Finding("partial", (best.effect,), best.explanation)
        return Verdict("out_of_catalog", None, [finding, partial, *findings], words)
    misfit = (
        [
            Finding(
                "out_of_catalog",
                (),
                leftover.description + _not_tried_words(evidence),
                leftover.proposal,
            )
        ]  # fmt: skip
        if leftover is not None
        else []
    )
    if findings and findings[0].kind == "not_replicated":
        words = (
            f"Not replicated: {findings[0].explanation} Not named: an effect found in one record "
            "that does not predict another record of the same test point better is that "
            "record's (its estimator, its instrumentation), not the aircraft's."
        )
        if leftover is not None:
            words += f" What record 1 leaves: {leftover.description}"
        return Verdict("not_replicated", None, [*findings, *misfit], words)
    if leftover is not None:
        words = (
            f"Not in the catalog: no candidate of the {tested} tried explains the misfit "
            f"(J = {comparison.J:.1f}, {misfit_words(residual)}). {leftover.description}"
            f"{_not_tried_words(evidence)}"
        )
        return Verdict("out_of_catalog", None, [*misfit, *findings], words)
    if residual.within_noise and findings:
        quality = (
            "within the noise as a whole (its reduced chi-square is inside the band noise "
            "allows), yet the test of a candidate's own signature, finer than that of the whole "
            "misfit, finds more"
        )
    elif residual.within_noise:
        quality = "adequate within the noise"
    elif not residual.scale_known:
        quality = (
            "within the modelling tolerance everywhere; whether it is within the noise cannot "
            "be said, as the measurement states no noise scale (give the number of averages or "
            "per-point standard deviations)"
        )
    else:
        quality = (
            "beyond the noise but within the modelling tolerance "
            f"({tolerance_words(tolerance)}) everywhere"
        )
    state = f"the fitted model (J = {comparison.J:.1f}, {misfit_words(residual)}) is {quality}"
    if findings:
        kind = KIND_OF_FINDING[findings[0].kind]
        words = f"Nothing named: {state}. " + " ".join(f.explanation for f in findings[:3])
        return Verdict(kind, None, findings, words)
    words = (
        f"Nothing missing: none of the {tested} candidates tried lowers the misfit "
        f"significantly (family-wise level 0.01); {state}."
    )
    return Verdict("nothing_missing", None, findings, words)


def _not_tried_words(evidence: Evidence) -> str:
    """The catalog effects an out-of-catalog verdict did not try, with why (those already in
    the model or needing the user's data left out): a correction of a stated property first,
    which the user can mark unknown; a correction of an unknown property not tried is one to
    try before any out-of-catalog proposal."""
    skipped = {
        name: why
        for name, why in evidence.not_tried.items()
        if why != "already in the model" and not CATALOG[name].required_settings
    }
    order = sorted(skipped, key=lambda name: CATALOG[name].corrects_known is None)
    parts = [f"{name} ({skipped[name]})" for name in order]
    if evidence.inapplicable:
        parts.append(
            f"{', '.join(evidence.inapplicable)} (cannot act on this aircraft: see inapplicable)"
        )
    if not parts:
        return ""
    words = " Not tried: " + "; ".join(parts) + "."
    pending = [
        f"{name} ({CATALOG[name].corrects_known})"
        for name in order
        if CATALOG[name].corrects_known in evidence.unknown
    ]
    if pending:
        words += (
            f" Before any out-of-catalog correction, try {', '.join(pending)}: the correction "
            "of an unknown property may explain this misfit."
        )
    return words


def _better_but_undetermined(ranking: Sequence[Candidate]) -> Candidate | None:
    """The candidate that explains the data best (lowest BIC among those that pass every test
    but determination and replication), when the data do not determine its parameters; else
    None. Naming another effect then would name one the data like less, or no better."""
    contenders = [c for c in ranking if c.finding in ("missing", "not_determined")]
    best = min(contenders, key=lambda c: c.delta_bic, default=None)
    return best if best is not None and best.finding == "not_determined" else None


def _undetermined_rival(
    undetermined: Candidate, accepted: Candidate, findings: list[Finding]
) -> Verdict:
    """The verdict when ``undetermined`` explains the data as well as or better than the best
    acceptable candidate: nothing is named."""
    gap = accepted.delta_bic - undetermined.delta_bic
    effects: tuple[str, ...]
    if gap <= DISTINGUISHABLE_BIC:
        kind, effects = "inseparable", (accepted.effect, undetermined.effect)
        head = (
            f"Cannot tell {accepted.effect} from {undetermined.effect}: both explain the misfit "
            f"(BIC differ by {gap:.1f}, at most {DISTINGUISHABLE_BIC:g}), and the data do not "
            f"determine {undetermined.effect}'s parameters, so neither is named."
        )
    else:
        kind, effects = "not_determined", (undetermined.effect,)
        head = (
            f"{undetermined.effect} explains the data best (BIC lower by {gap:.1f} than "
            f"{accepted.effect}), but the data do not determine its parameters "
            f"({', '.join(undetermined.relevance.undetermined)}): nothing is named."
        )
    words = (
        f"{head} {undetermined.explanation} {accepted.explanation} A prior on its parameters, "
        "free derivatives fixed where they are known, or a record that excites it more would "
        "determine it."
    )
    return Verdict(kind, None, [Finding(kind, effects, words), *findings], words)


def _beats(leftover: Leftover | None, best: Candidate) -> bool:
    """True when the out-of-catalog correction of the baseline's misfit is better than the
    best candidate by more than :data:`DISTINGUISHABLE_BIC` (both ``chi^2 + k ln n`` in the
    measurement's weights; the correction's with the fit refitted to first order only, which
    favours the candidate)."""
    points = best.fit.degrees_of_freedom + len(best.fit.estimates)
    bic = None if leftover is None else leftover.bic(points)
    if bic is None:
        return False
    candidate = best.fit.chi_square_after + best.added_parameters * math.log(points)
    return candidate - bic > DISTINGUISHABLE_BIC


def _named(
    baseline: ResidualStatistics,
    comparison: Comparison,
    accepted: Sequence[Candidate],
    findings: list[Finding],
    leftover: Leftover | None,
) -> Verdict:
    best = accepted[0]
    runner = accepted[1] if len(accepted) > 1 else None
    if runner is not None and runner.delta_bic - best.delta_bic <= DISTINGUISHABLE_BIC:
        gap = runner.delta_bic - best.delta_bic
        words = (
            f"Cannot tell {best.effect} from {runner.effect}: both pass every test and explain "
            f"the misfit alike (BIC differ by {gap:.1f}, at most {DISTINGUISHABLE_BIC:g}). "
            f"{best.effect}, the lower BIC, is offered as the effect to add; either fits these "
            f"data. {best.explanation} {runner.explanation} A record that excites them "
            "differently (the other control, a wider band) or a prior on one of them would "
            "separate them."
        )
        finding = Finding("inseparable", (best.effect, runner.effect), words)
        return Verdict("inseparable", best.effect, [finding, *findings], words)
    confirmed = any(r.confirmed for r in best.replication)
    k = best.added_parameters
    lead = (
        ""
        if baseline.within_noise or not baseline.scale_known
        else f"The model misses the data beyond the noise ({misfit_words(baseline)}). "
    )
    words = (
        f"{lead}Missing: {CATALOG[best.effect].description} {size_words(best)}. "
        f"Adding {best.effect} "
        f"({k} parameter{'s' * (k > 1)}) and refitting lowers the reduced chi-square from "
        f"{baseline.reduced_chi_square:.2f} to {best.residual.reduced_chi_square:.2f} "
        f"(noise limit {best.residual.upper_limit:.2f}) and J to {best.comparison.J:.1f}; "
        f"{_test_words(best)}"
    )
    words += (
        "; found in record 1" + _replication_words(best)
        if confirmed
        else "; from one record"
        + _replication_words(best)
        + ": give another record of the same test point, one that excites it, to confirm it"
    )
    words += "."
    if best.comparison.J > comparison.J:
        words += (
            f" J rises ({comparison.J:.1f} to {best.comparison.J:.1f}) while chi-square falls: "
            "J weighs points by their coherence, chi-square by their stated standard "
            "deviations, and the effect improves the points J weighs less."
        )
    if not best.residual.within_noise:
        words += (
            f" It explains {best.share_of_excess:.0%} of the excess chi-square; the rest is "
            "beyond the noise."
        )
        if leftover is not None:
            words += " " + leftover.description
    if runner is not None:
        words += (
            f" Runner-up: {runner.effect}, distinguishable (BIC higher by "
            f"{runner.delta_bic - best.delta_bic:.1f})."
        )
    kind = "missing_confirmed" if confirmed else "missing_single_record"
    named = Finding("missing", (best.effect,), best.explanation)
    extra = (
        [Finding("out_of_catalog", (), leftover.description, leftover.proposal)]
        if leftover is not None and not best.residual.within_noise
        else []
    )
    return Verdict(kind, best.effect, [named, *extra, *findings], words)


def _named_together(
    baseline: ResidualStatistics,
    best: Candidate,
    also: Sequence[Candidate],
    findings: list[Finding],
) -> Verdict:
    """Several effects the data ask for together, each significant beside the others."""
    others = ", ".join(c.effect for c in also)
    words = (
        f"Missing together: {best.effect} and {others}, each significant when the others are "
        f"in the model (the stepwise selection from the model as given entered them all; "
        f"{misfit_words(baseline)} without any). {best.effect}: "
        f"{CATALOG[best.effect].description} {size_words(best)}; {_test_words(best)}"
        f"{_replication_words(best)}. "
        + " ".join(f"{c.effect}: {size_words(c)}; {_test_words(c)}{_replication_words(c)}."
                   for c in also)
    )  # fmt: skip
    confirmed = bool(best.replication) and all(r.confirmed for r in best.replication)
    kind = "missing_confirmed" if confirmed else "missing_single_record"
    named = [Finding("missing", (c.effect,), c.explanation) for c in (best, *also)]
    return Verdict(kind, best.effect, [*named, *findings], words)


def _replication_words(c: Candidate) -> str:
    """``, confirmed on record 2 (its chi-square 1830 -> 812), inconclusive on record 3 (the
    effect would change its chi-square by 3.1, power 0.12 to show it)``; empty with one
    record."""
    if not c.replication:
        return ""
    parts = []
    for r in c.replication:
        if r.verdict == "confirmed":
            parts.append(
                f"confirmed on record {r.record} (its chi-square {r.chi_square_baseline:.0f} -> "
                f"{r.chi_square_effect:.0f})"
            )
        elif r.verdict == "inconclusive":
            parts.append(
                f"inconclusive on record {r.record} (the effect would change its chi-square by "
                f"{r.expected_improvement:.1f}, power {r.power:.2f} to show it)"
            )
        else:
            parts.append(
                f"NOT confirmed on record {r.record} (its chi-square {r.chi_square_baseline:.0f} "
                f"-> {r.chi_square_effect:.0f}; a real effect would improve it by "
                f"{r.expected_improvement:.1f}, power {r.power:.2f} to show it)"
            )
    return ", " + ", ".join(parts)


def _p(p: float) -> str:
    """``p < 1e-12`` or ``p = 0.0031``."""
    return "p < 1e-12" if p < 1e-12 else f"p = {p:.2g}"


def _test_words(c: Candidate) -> str:
    test = "likelihood-ratio" if c.statistic == "chi2" else "F-test"
    correction = (
        f", residuals correlated (x{c.residual.correlation_factor:.1f})"
        if c.residual.correlation_factor > 1.5
        else ""
    )
    return f"{test} {_p(c.p_value)} after correcting for the candidates tried{correction}"

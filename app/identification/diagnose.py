"""Which physical effect is missing? Fit every candidate effect of the catalog in turn, and ask
whether it explains the data better than the model without it, by enough to matter, and again
on records it was not fitted to.

The free derivatives are the user's, or, by default, those a stepwise selection from the model
as given enters (:mod:`app.identification.stepwise`), with the effects competing for entry, so
that an effect the data ask for is not absorbed first by derivative shifts that mimic it.
For each candidate the model is refitted with the same free parameters plus the effect's own.
A candidate is named (``acceptable``) only when it is:

- **significant**: the drop of chi-square, tested as :mod:`app.identification.significance`
  says (likelihood ratio, or F with an estimated scale, both corrected for model error and for
  residuals correlated along frequency), Bonferroni-corrected for the candidates tried;
- **identifiable**: its signature is not reproduced by the free parameters;
- **plausible**: its fitted parameters inside their bounds, not pinned at one that only ends
  the search range (a physical limit, such as ``y = 1`` for the whole fin force lagging, may
  be reached);
- **determined** and **practical** (:mod:`app.identification.relevance`): its parameters'
  Cramer-Rao bounds within 20 % of their values, and it changes the fitted response or a free
  derivative by more than the modelling tolerance;
- **replicated** (:mod:`app.identification.replication`), when other records of the same test
  point are given: it predicts each of them better than the baseline does.

Effects that correct a known mass property (``inertia_coupling``: ``Ixz``) are tried only when
the property is unknown (the user marks it so, or does not state it: the service adds it); the
verdict names those held, and the other effects not tried, with why. The diagnosis only ever
sees the model and the measurements, never how the data was made.
"""

import math
import time
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from app.identification.candidate import FINDINGS, Candidate
from app.identification.compare import Comparison, compare_model, describe
from app.identification.fit import Estimate, FitResult, Prior, default_free, fit
from app.identification.jacobian import log_response_derivatives
from app.identification.measurement import FrequencyMeasurement
from app.identification.misfit import describe_misfit
from app.identification.relevance import Tolerance, relevance
from app.identification.replication import replicate
from app.identification.residuals import WeightedData
from app.identification.significance import ResidualStatistics, drop_test
from app.identification.stepwise import Structure, correctable_derivatives, select
from app.identification.verdict import Evidence, Finding, Leftover, decide, explain
from app.physics.effects import CATALOG, Effect
from app.physics.effects import inapplicable as inapplicable_to
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel
from app.physics.modes import Mode, modes

ALIAS_RESIDUAL = 0.02
"""An effect is not identifiable when the free parameters reproduce all but this fraction of
the norm of one of its (weighted) sensitivity columns."""

HELD_ALIAS_CORRELATION = 0.9
"""Held derivatives are a candidate's rivals when together they reproduce its signature with
a multiple correlation of at least this (both orthogonal to the free parameters'): then an
error in their given values could pass for the effect, whose size would move by about
``1 / sqrt(1 - R^2)`` (2.3 at 0.9) times its own standard error; the words name them, and
they are freed for the candidate's test (:func:`_freeing`)."""

ALIAS_SHARE = 0.2
"""A free parameter is named as an alias when it carries at least this share of the
reproduced signature."""

DEFAULT_TOLERANCE = Tolerance()
"""The modelling tolerance of :mod:`app.identification.relevance`: 0.5 dB, 3.8 deg, 10 %."""

Progress = Callable[[str, int, int], None]
"""Told as each stage of :func:`diagnose` starts: what it does, how many stages are done, and
how many there are (the stepwise selection, the baseline fit, a refit per candidate). It may
raise to stop the diagnosis there: the exception propagates."""

KNOWN_PROPERTIES = ("Ixz",)
"""Aircraft properties known from weight and balance, which an effect may correct only when
the user marks them unknown."""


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
        the reason (e.g. the seed's tail effects on an aircraft without a fin)
    structure : the stepwise selection that chose the free derivatives, or None when the user
        named them
    not_tried : the other catalog effects not tried, each with why (:func:`not_tried`)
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
    structure: Structure | None = None
    not_tried: dict[str, str] = field(default_factory=dict)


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
    aircraft, each with the reason (:func:`app.physics.effects.inapplicable`)."""
    return inapplicable_to(model.aircraft)


def not_tried(
    model: LateralModel, tried: Collection[str], unknown: Collection[str] = ()
) -> dict[str, str]:
    """The catalog effects that can act on ``model``'s aircraft but are not among ``tried``,
    each with why: already in the model, needing user data, replacing a term already replaced,
    correcting a known property that is stated (held), or not among the requested effects."""
    present = {e.name: e for e in model.effects}
    replaced = {e.replaces: e.name for e in model.effects if e.replaces}
    left_out = inapplicable(model)
    reasons = {}
    for name, effect in CATALOG.items():
        if name in tried or name in left_out:
            continue
        if name in present:
            reasons[name] = "already in the model"
        elif effect.required_settings:
            reasons[name] = (
                f"needs data only the user has ({', '.join(effect.required_settings)}): never "
                "tried automatically"
            )
        elif effect.replaces in replaced:
            reasons[name] = f"{replaced[effect.replaces]} already replaces its {effect.replaces}"
        elif effect.corrects_known is not None and effect.corrects_known not in unknown:
            reasons[name] = (
                f"{effect.corrects_known} is stated, so held at its value: list "
                f"{effect.corrects_known!r} in unknown to try its correction"
            )
        else:
            reasons[name] = "not among the requested effects"
    return reasons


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
    dutch_roll: Mode | None
    selected: bool
    """the free set is the stepwise selection's (not the user's), so held aliases may be freed"""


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
    progress: Progress | None = None,
) -> Diagnosis:
    """Rank the catalog's effects by how well each explains what ``model`` misses.

    Parameters
    ----------
    model : the user's model (its values are the starting point of every fit)
    measurement : the measured frequency response (record 1: every fit is to it)
    free : the parameters free in every fit; default: the derivatives that a stepwise selection
        from the model as given enters (:func:`~app.identification.stepwise.select`), plus the
        parameters of the model's own effects; ``()``: the model as given
    priors : priors on free parameters, as in :func:`fit`
    effects : candidates to try (default: :func:`candidates`)
    replicates : other measurements of the same test point (records 2, 3, ...), on which a
        candidate must confirm itself (:mod:`app.identification.replication`)
    tolerance : the modelling tolerance below which an effect is minor
    unknown : known properties (:data:`KNOWN_PROPERTIES`) the user marks unknown, so that the
        effects correcting them are tried
    time_limit_s : wall-clock budget, s; candidates not reached are listed as untried
    progress : told as each stage starts (:data:`Progress`)

    Returns
    -------
    Diagnosis

    Examples
    --------
    A Navion whose aileron lags by 0.2 s, diagnosed against the Navion's model among two
    candidate effects:

    >>> from app.physics import CATALOG, NAVION, LateralModel
    >>> from app.identification import chirp, diagnose, estimate_frequency_response
    >>> from app.identification import noisy_time_histories
    >>> lagging = LateralModel(NAVION, (CATALOG["actuator_lag"]({"tau": 0.2}),))
    >>> aileron = chirp(0.02, (0.3, 12.0), duration=120.0, sample_rate=50.0)
    >>> noise = {"beta": 2e-4, "p": 1e-3, "r": 5e-4, "phi": 5e-4}
    >>> records = noisy_time_histories(lagging, aileron, 50.0, noise, seed=1)
    >>> measurement = estimate_frequency_response(records)
    >>> candidates = ["actuator_lag", "time_delay"]
    >>> diagnosis = diagnose(LateralModel(NAVION), measurement, effects=candidates)
    >>> diagnosis.missing_effect, diagnosis.kind  # one record: not replicated
    ('actuator_lag', 'missing_single_record')
    >>> tau = diagnosis.ranking[0].parameters["actuator_lag.tau"]
    >>> print(f"tau = {tau.value:.3f} +- {tau.std:.3f} s")
    tau = 0.202 +- 0.001 s
    """
    deadline = time.perf_counter() + time_limit_s
    tried = list(candidates(model, unknown) if effects is None else effects)
    stages = len(tried) + (1 if free is None else 0) + 1
    report = progress or (lambda stage, done, total: None)
    structure = None
    if free is None:
        report("selecting the free derivatives (stepwise)", 0, stages)
        structure = select(model, measurement, tried, priors, time_limit_s=time_limit_s / 2)
        own = [name for name in model.parameter_values() if "." in name]
        held_with_prior = [n for n in priors or {} if n not in structure.derivatives + tuple(own)]
        names = (*structure.derivatives, *own, *held_with_prior)
        conventional = _conventional(model, measurement, structure, priors, deadline)
        if conventional is not None:
            names = conventional
            structure = replace(structure, status="fallback")
    else:
        names = tuple(free)
    report("fitting the model without a new effect", stages - len(tried) - 1, stages)
    baseline = fit(model, measurement, names, priors, time_limit_s=time_limit_s)
    baseline_comparison = compare_model(baseline.model, measurement)
    data = WeightedData.from_measurement(measurement)
    context = _Context(
        measurement, data, names, priors, baseline,
        baseline.residual,
        tuple(WeightedData.from_measurement(m) for m in replicates), tolerance, len(tried),
        dutch_roll(baseline.model), free is None,
    )  # fmt: skip
    together = () if structure is None else structure.effects
    selected = {} if structure is None else {
        e.name: e for e in structure.fit.model.effects if e.name in together
    }  # fmt: skip
    bases: dict[frozenset[str], _Context] = {frozenset(): context}
    ranking, untried = [], []
    for done, effect in enumerate(tried, start=stages - len(tried)):
        if deadline <= time.perf_counter():
            untried.append(effect)
            continue
        report(f"trying {effect}", done, stages)
        # An effect the selection entered beside others is judged by what it adds to them,
        # and every other candidate by what it adds to all of them. With one selected effect
        # every candidate has the same baseline, so a rival of it (an actuator lag beside a
        # delay) shows as one.
        others = frozenset(together) - {effect} if len(together) > 1 else frozenset()
        if others and others not in bases:
            assert structure is not None
            bases[others] = _with_effects(context, structure.fit, effect, deadline)
        start = selected.get(effect) or CATALOG[effect]()
        ranking.append(_try(bases[others], start, deadline))
    ranking = [
        replace(c, explanation=explain(c, baseline_comparison, tolerance))
        for c in _with_bic(ranking, baseline)
    ]
    ranking.sort(key=lambda c: (not c.acceptable, FINDINGS.index(c.finding)
                                if c.significant else len(FINDINGS), c.delta_bic))  # fmt: skip
    accepted = next((c for c in ranking if c.acceptable), None)
    skipped = not_tried(model, tried, unknown)
    verdict = decide(
        Evidence(
            context.baseline_residual, baseline_comparison, ranking, len(tried), tolerance,
            _leftover(baseline, baseline_comparison, context.baseline_residual, measurement,
                      tolerance),
            None if accepted is None else _leftover(
                accepted.fit, accepted.comparison, accepted.residual, measurement, tolerance
            ),
            together=together,
            not_tried={**skipped, **dict.fromkeys(untried, "not reached (time limit)")},
            inapplicable=tuple(inapplicable(model)), unknown=tuple(unknown),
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
        structure=structure,
        not_tried=skipped,
    )


def _conventional(
    model: LateralModel,
    measurement: FrequencyMeasurement,
    structure: Structure,
    priors: Mapping[str, Prior] | None,
    deadline: float,
) -> tuple[str, ...] | None:
    """The conventional free set (:func:`default_free`, with the selection's derivatives) when
    it fits better than the selected model, else None.

    The selection stops when no single term passes the F-to-enter test; far from the data
    (several derivatives much off, a misfit large and correlated) that test has little power,
    and it may stop with a model the conventional set beats. The two are compared by
    ``chi^2 + k ln n`` in the measurement's weights (the selected model's ``k``: its
    derivatives and effects' parameters)."""
    if structure.fit.residual.within_noise:
        return None
    names = tuple(dict.fromkeys((*default_free(model, measurement.channels),
                                 *structure.derivatives)))  # fmt: skip
    budget = max(deadline - time.perf_counter(), 1e-3)
    wide = fit(model, measurement, names, priors, time_limit_s=budget)
    points = wide.degrees_of_freedom + len(wide.estimates)
    selected = structure.fit.chi_square_after + len(structure.fit.estimates) * math.log(points)
    return names if wide.chi_square_after + len(names) * math.log(points) < selected else None


def _with_effects(
    context: _Context, selected: FitResult, left_out: str, deadline: float
) -> _Context:
    """The context in which a candidate is tested when the stepwise selection entered other
    effects too: its baseline is the selected model without ``left_out``, refitted from the
    selection's estimates with the others' parameters free (each effect the data ask for is
    judged by what it adds to the others, as stepwise regression judges a term by its
    F-to-remove)."""
    model = selected.model
    own = {e.name for e in model.effects} - {left_out}
    kept = tuple(e for e in model.effects if e.name in own)
    reduced = LateralModel(model.aircraft, kept)
    added = tuple(
        f"{e.name}.{p}" for e in kept for p in e.values if f"{e.name}.{p}" not in context.free
    )
    free = context.free + added
    budget = max(deadline - time.perf_counter(), 1e-3)
    base = fit(reduced, context.measurement, free, context.priors, time_limit_s=budget)
    return replace(
        context, free=free, baseline=base, baseline_residual=base.residual,
        dutch_roll=dutch_roll(base.model),
    )  # fmt: skip


def _try(context: _Context, effect: Effect, deadline: float) -> Candidate:
    """Refit with ``effect`` added (from the baseline estimates) and test it. While it is
    significant and held derivatives nearly reproduce its signature, they are freed and it is
    refitted from its last fit (:func:`_freeing`; only in the stepwise selection's free set: a
    user's list is used as given, except against a derivative the form lacks); while some of
    its parameters are not determined and more than one is free, the least determined is held
    at its default (CIFER's model reduction: drop what the data cannot estimate) and the
    effect refitted with the others. The candidate keeps the last refit."""
    added = tuple(f"{effect.name}.{p}" for p in effect.values)
    held: tuple[str, ...] = ()
    frees = context.selected or effect.whole_airframe_derivative is not None
    candidate = _refit(context, effect, added, deadline)
    while candidate.significant:
        start = None
        if candidate.held_aliases and frees:
            context = _freeing(context, tuple(candidate.held_aliases), deadline)
            start = candidate.fit.model  # its chi-square can then only fall
        elif candidate.relevance.undetermined and len(added) > 1:
            worst = max(candidate.relevance.undetermined, key=lambda n: _std_percent(candidate, n))
            added = tuple(n for n in added if n != worst)
            held = (*held, worst)
        else:
            break
        candidate = replace(_refit(context, effect, added, deadline, start), held=held)
    return candidate


def _freeing(context: _Context, derivatives: tuple[str, ...], deadline: float) -> _Context:
    """The context with held ``derivatives`` freed, its baseline refitted. A candidate
    competes with the held derivatives that together reproduce its signature on equal terms:
    they are freed for its test, so that an error in their given values is not named as a
    missing effect. A derivative the aircraft's form lacks (``aileron_sideforce``: ``Cy_da``)
    and a dynamic effect (a lag, the unsteady tail) alike: a real lag stays significant with
    the damping derivatives free when the band reaches past its corner, and one that does not
    is a derivative error the data cannot tell from it."""
    free = context.free + derivatives
    budget = max(deadline - time.perf_counter(), 1e-3)
    base = fit(context.baseline.model, context.measurement, free, context.priors,
               time_limit_s=budget)  # fmt: skip
    return replace(
        context, free=free, baseline=base, baseline_residual=base.residual,
        dutch_roll=dutch_roll(base.model),
    )  # fmt: skip


def _std_percent(candidate: Candidate, name: str) -> float:
    std = candidate.parameters[name].std_percent
    return math.inf if std is None else std


def _refit(
    context: _Context,
    effect: Effect,
    added: tuple[str, ...],
    deadline: float,
    start: LateralModel | None = None,
) -> Candidate:
    """The candidate of ``effect`` with the parameters ``added`` free (the others at their
    defaults), fitted from ``start`` (default: the baseline with ``effect`` added)."""
    baseline = context.baseline
    model = start or LateralModel(baseline.model.aircraft, (*baseline.model.effects, effect))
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
        dutch_roll_without=context.dutch_roll,
        dutch_roll_with=dutch_roll(refit.model),
        held_aliases=_held_aliases(refit, context, added),
    )


def dutch_roll(model: LateralModel) -> Mode | None:
    """The model's Dutch roll, or None when it has no oscillatory one (or no root is found)."""
    try:
        return next((m for m in modes(model) if m.name == "dutch_roll"), None)
    except (PhysicsError, ArithmeticError, np.linalg.LinAlgError):
        return None


def _with_bic(ranking: list[Candidate], baseline: FitResult) -> list[Candidate]:
    """The candidates with their ``Delta BIC = -(chi^2_0 - chi^2) / (s^2 kappa) + k ln n``
    against one ``baseline`` (the diagnosis's, ``chi^2_0``) for all, ``k`` counting every
    parameter the candidate's refit frees beyond it (its own, and the held derivatives freed
    for its test), on one scale: the variance scale and correlation factor of the best-fitting
    refit, the best estimate of the noise that a right model leaves (a model error shrinks every
    candidate's evidence alike, and the gaps between them with it)."""
    if not ranking:
        return ranking
    best = min(ranking, key=lambda c: c.residual.chi_square).residual
    scale = best.variance_scale * best.correlation_factor
    return [
        replace(
            c,
            delta_bic=-(baseline.chi_square_after - c.fit.chi_square_after) / scale
            + (len(c.fit.estimates) - len(baseline.estimates))
            * math.log(c.fit.degrees_of_freedom + len(c.fit.estimates)),
        )
        for c in ranking
    ]


def _inside(effect: Effect, name: str, estimate: Estimate) -> bool:
    """True when ``estimate`` is plausible: inside its parameter's bounds, and not pinned at a
    bound that only ends the search range (a physical limit such as ``y = 1`` may be reached:
    :attr:`Parameter.attainable`)."""
    spec = next(p for p in effect.parameters if f"{effect.name}.{p.name}" == name)
    margin = 1e-6 * (spec.upper - spec.lower)
    low_ok, high_ok = spec.attainable
    above = estimate.value > spec.lower + margin or (low_ok and estimate.value >= spec.lower)
    below = estimate.value < spec.upper - margin or (high_ok and estimate.value <= spec.upper)
    return above and below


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


def _held_aliases(refit: FitResult, context: _Context, added: tuple[str, ...]) -> dict[str, float]:
    """The held derivatives (of the measured inputs) that together nearly reproduce one of the
    effect's parameters' signatures: when the multiple correlation of that signature with
    theirs (all taken orthogonal to the free parameters' sensitivities) reaches
    :data:`HELD_ALIAS_CORRELATION`, those carrying at least :data:`ALIAS_SHARE` of the
    reproduction, each with its share; {} otherwise."""
    model, data = refit.model, context.data
    held = [
        n for n in correctable_derivatives(model.aircraft, context.measurement.channels)
        if n not in context.free
    ]  # fmt: skip
    if not held:
        return {}
    values = model.parameter_values()
    names = (*context.free, *added, *held)
    theta = np.array([values[n] for n in names])
    _, derivatives = log_response_derivatives(model, data.omega, names, theta, data.pairs)
    J = data.jacobian(derivatives)
    free, signature, others = np.split(J, [len(context.free), len(context.free) + len(added)], 1)
    if free.shape[1]:
        q, _ = np.linalg.qr(free)
        signature = signature - q @ (q.T @ signature)
        others = others - q @ (q.T @ others)
    norms = np.linalg.norm(others, axis=0)
    norms[norms == 0] = 1.0
    others = others / norms
    coefficients, *_ = np.linalg.lstsq(others, signature, rcond=None)
    size = np.linalg.norm(signature, axis=0)
    size[size == 0] = 1.0
    correlation = np.linalg.norm(others @ coefficients, axis=0) / size
    worst = int(np.argmax(correlation))
    if correlation[worst] < HELD_ALIAS_CORRELATION:
        return {}
    share = np.abs(coefficients[:, worst]) / np.sum(np.abs(coefficients[:, worst]))
    return {n: float(x) for n, x in zip(held, share, strict=True) if x >= ALIAS_SHARE}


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

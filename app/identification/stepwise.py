"""Which derivative corrections and which effects the data ask for, from the model as given.

A simulator's, an import's or a handbook's derivatives are prior knowledge: the question is not
"what are all fifteen derivatives?" but "what does this model lack?". Forward stepwise selection
answers it (SIDPAC's stepwise regression, Morelli 2006; Klein and Morelli, *Aircraft System
Identification*, ch. 5): start with nothing free; at each step try every term not yet in the
model, a one-parameter correction of a derivative or a catalog effect with its parameters, and
enter the one with the lowest BIC when its fall of chi-square passes the F-to-enter test
(:func:`~app.identification.significance.drop_test`, Bonferroni-corrected for the terms tried
in that step) and lowers the BIC; stop when none does. One two-parameter effect that explains
the misfit then beats the many derivative shifts that would mimic it, because it enters first
and leaves the shifts nothing to explain.

Derivative terms are screened by the first-order fall of chi-square at the current fit (the
partial-F of stepwise regression on the linearised problem); the best one is then refitted in
full. Effects, nonlinear in their parameters, are each refitted in full, and an effect of ``k``
parameters competes only if it fits better than the best ``k`` derivative corrections would
(like for like: a flexible effect must not stand in for a few derivative errors). After each
entry every earlier term is tested for removal (F-to-remove at the same level), as stepwise
regression does.
"""

import math
import time
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from app.identification.fit import FitResult, Prior, fit
from app.identification.jacobian import log_response, log_response_derivatives
from app.identification.measurement import FrequencyMeasurement
from app.identification.residuals import WeightedData
from app.identification.significance import drop_test
from app.physics.aircraft import SEED_DERIVATIVES, WHOLE_AIRFRAME_DERIVATIVES, Aircraft
from app.physics.channels import pair_name, split_pair
from app.physics.effects import CATALOG
from app.physics.model import LateralModel

SIGNIFICANCE = 0.01
"""The F-to-enter level, family-wise over one step's terms (the diagnosis's own level)."""

HELD_SEED_DERIVATIVES = ("Cy_beta_v", "dsigma_dbeta")
"""Seed-form derivatives never offered as corrections: in the steady model they enter only as
``Cy_beta_v (1 - dsigma_dbeta)``, aliased with each other and nearly with ``Cn_beta_wf``
(:data:`~app.identification.fit.DEFAULT_FREE_DERIVATIVES`)."""


@dataclass(frozen=True)
class Step:
    """One term entered.

    Attributes
    ----------
    term : a derivative (``"Cn_r"``) or an effect (``"unsteady_tail_sideforce"``)
    parameters : the parameters it frees
    chi_square : chi-square after it entered, in the measurement's weights
    p_value : the F-to-enter test's p-value, Bonferroni-corrected for the terms tried
    delta_bic : the BIC change it brought (negative), in units of the refit's ``s^2 kappa``
    tried : the number of terms tried at this step
    """

    term: str
    parameters: tuple[str, ...]
    chi_square: float
    p_value: float
    delta_bic: float
    tried: int


@dataclass(frozen=True)
class Structure:
    """The outcome of :func:`select`.

    Attributes
    ----------
    derivatives : the derivative corrections entered, in order
    effects : the effects entered, in order
    steps : every step
    chi_square_given : chi-square of the model as given (nothing fitted)
    given_values : the given value of each derivative entered, per rad
    status : ``"complete"``, ``"time_limit"``, or ``"fallback"`` (set by the diagnosis when
        the conventional free set fits better than the selected model)
    fit : the fit of the selected model (the model as given when nothing entered)
    """

    derivatives: tuple[str, ...]
    effects: tuple[str, ...]
    steps: tuple[Step, ...]
    chi_square_given: float
    given_values: dict[str, float]
    status: str
    fit: FitResult


def correctable_derivatives(aircraft: Aircraft, channels: Collection[str]) -> tuple[str, ...]:
    """The derivatives a correction may enter for the measured ``channels``: every derivative of
    the aircraft's form but those of an input not measured (and, in the seed form,
    :data:`HELD_SEED_DERIVATIVES`)."""
    inputs = {split_pair(pair_name(c))[1] for c in channels}
    names = WHOLE_AIRFRAME_DERIVATIVES if not aircraft.has_seed_tail else SEED_DERIVATIVES
    suffixes = {"delta_a": "_da", "delta_r": "_dr"}
    unmeasured = [suffix for name, suffix in suffixes.items() if name not in inputs]
    return tuple(
        n
        for n in names
        if n not in HELD_SEED_DERIVATIVES and not any(n.endswith(s) for s in unmeasured)
    )


def select(
    model: LateralModel,
    measurement: FrequencyMeasurement,
    effects: Sequence[str],
    priors: Mapping[str, Prior] | None = None,
    *,
    time_limit_s: float = 30.0,
) -> Structure:
    """Forward stepwise selection of derivative corrections and ``effects``, with a backward
    look after each entry (module docstring).

    Parameters
    ----------
    model : the model as given: its values are the prior knowledge every fit starts from
    measurement : the measured frequency response
    effects : the catalog effects that may enter
    priors : priors on parameters, applied when they are free
    time_limit_s : wall-clock budget, s; the selection stops where it is when it is spent
    """
    deadline = time.perf_counter() + time_limit_s
    data = WeightedData.from_measurement(measurement)
    pool = [*correctable_derivatives(model.aircraft, measurement.channels), *effects]
    terms: list[str] = []
    current = fit(model, measurement, (), None)
    given = current.chi_square_after
    steps: list[Step] = []
    status = "complete"
    for _ in range(MAX_STEPS):
        if time.perf_counter() >= deadline:
            status = "time_limit"
            break
        left = [t for t in pool if t not in terms]
        if not left:
            break
        entered = _enter(model, measurement, data, priors, terms, current, left, deadline)
        if entered is None:
            break
        step, current = entered
        terms.append(step.term)
        steps.append(step)
        removed = _remove(model, measurement, priors, terms, current, deadline)
        if removed is not None:
            terms.remove(removed[0])
            current = removed[1]
            steps.append(replace(removed[2], term=f"-{removed[0]}"))  # a removal
    derivatives = tuple(t for t in terms if t not in CATALOG)
    values = model.parameter_values()
    return Structure(
        derivatives=derivatives,
        effects=tuple(t for t in terms if t in CATALOG),
        steps=tuple(steps),
        chi_square_given=given,
        given_values={name: values[name] for name in derivatives},
        status=status,
        fit=current,
    )


STRONG_EVIDENCE_BIC = 6.0
"""A new physical effect must beat as many derivative corrections by this BIC difference
("strong" evidence, Kass and Raftery 1995, as the verdict's DISTINGUISHABLE_BIC): the model's
own derivatives are the prior, simpler explanation of a misfit."""

SCREENED = 3
"""Derivatives refitted in full at each rung of the ladder, the best by the first-order screen:
the screen is exact for a model linear in its derivatives, and a lateral model is not (a
derivative moves the modes), so its order among close rivals is not to be trusted alone."""

MAX_STEPS = 40
"""Most entries and removals: far more than the terms a lateral model has (15 derivatives and
a few effects), so only a cycle of entry and removal would reach it."""


def _assemble(
    model: LateralModel, terms: Sequence[str], fitted: LateralModel
) -> tuple[LateralModel, tuple[str, ...]]:
    """The model with the effects among ``terms`` (at their values in ``fitted`` where it has
    them) and every other derivative at its given value; and the free parameters."""
    fitted_values = fitted.parameter_values()
    instances = []
    free: list[str] = []
    for term in terms:
        if term in CATALOG:
            effect = CATALOG[term]()
            names = [f"{term}.{p}" for p in effect.values]
            known = {n.split(".", 1)[1]: fitted_values[n] for n in names if n in fitted_values}
            instances.append(effect.with_values(known) if known else effect)
            free += names
        else:
            free.append(term)
    assembled = LateralModel(model.aircraft, (*model.effects, *instances))
    derivatives = {t: fitted_values[t] for t in terms if t not in CATALOG}
    return assembled.with_values(derivatives), tuple(free)


def _enter(
    model: LateralModel,
    measurement: FrequencyMeasurement,
    data: WeightedData,
    priors: Mapping[str, Prior] | None,
    terms: list[str],
    current: FitResult,
    left: list[str],
    deadline: float,
) -> tuple[Step, FitResult] | None:
    """The best term of ``left`` to enter, if one passes the F-to-enter test; an effect of
    ``k`` parameters only if it fits better than the best ``k`` derivative corrections
    (:func:`_ladder`)."""
    budget = max(deadline - time.perf_counter(), 1e-3)
    _, free = _assemble(model, terms, current.model)
    ladder = _Ladder(model, measurement, data, priors, terms, current,
                     [t for t in left if t not in CATALOG], budget)  # fmt: skip
    trials: list[tuple[Step, FitResult]] = []
    if (single := ladder.rung(1)) is not None:  # the best single derivative correction
        (name,), refit = single
        drop = current.chi_square_after - refit.chi_square_after
        trials.append((_step(name, (name,), drop, refit, len(left)), refit))
    for term in (t for t in left if t in CATALOG):
        trial_model, trial_free = _assemble(model, [*terms, term], current.model)
        added = tuple(n for n in trial_free if n not in free)
        refit = _fit(trial_model, measurement, trial_free, priors, budget)
        step = _step(term, added, current.chi_square_after - refit.chi_square_after, refit,
                     len(left))  # fmt: skip
        if not _passes(step):
            continue  # its rivals need not be fitted
        rival = ladder.rung(len(added))
        if rival is None or _strongly_better(refit, rival[1]):
            trials.append((step, refit))
    passing = [trial for trial in trials if _passes(trial[0])]
    return min(passing, key=lambda trial: trial[0].delta_bic) if passing else None


def _passes(step: Step) -> bool:
    """Whether a term's entry passes the F-to-enter test and lowers the BIC."""
    return step.p_value < SIGNIFICANCE and step.delta_bic < 0


def _strongly_better(effect: FitResult, rival: FitResult) -> bool:
    """Whether the effect's fit beats the rival derivative corrections' (as many parameters) by
    :data:`STRONG_EVIDENCE_BIC` in units of the effect's refit ``s^2 kappa``."""
    scale = effect.residual.variance_scale * effect.residual.correlation_factor
    return rival.chi_square_after - effect.chi_square_after > STRONG_EVIDENCE_BIC * scale


class _Ladder:
    """The best 1, 2, ... derivative corrections to add, greedily (each screened at the last
    rung's fit, then refitted): the rivals an effect of as many parameters must beat. A
    derivative correction is the model's own structure, the simpler explanation; a new
    physical effect enters only when it explains more than as many of them would. Rungs are
    fitted only when asked for: an effect that does not pass the F-to-enter test needs none."""

    def __init__(
        self,
        model: LateralModel,
        measurement: FrequencyMeasurement,
        data: WeightedData,
        priors: Mapping[str, Prior] | None,
        terms: list[str],
        current: FitResult,
        derivatives: list[str],
        budget: float,
    ) -> None:
        self.model, self.measurement, self.data, self.priors = model, measurement, data, priors
        self.terms, self.derivatives, self.budget = terms, derivatives, budget
        self.rungs: list[tuple[tuple[str, ...], FitResult]] = []
        self.last, self.exhausted = current, False

    def rung(self, k: int) -> tuple[tuple[str, ...], FitResult] | None:
        """The best ``k`` corrections (or as many as there are) and their fit; None if none."""
        while len(self.rungs) < k and not self.exhausted:
            self._climb()
        return self.rungs[min(k, len(self.rungs)) - 1] if self.rungs else None

    def _climb(self) -> None:
        chosen = self.rungs[-1][0] if self.rungs else ()
        _, free = _assemble(self.model, [*self.terms, *chosen], self.last.model)
        left = [d for d in self.derivatives if d not in chosen]
        picks = _screen(self.last, self.data, free, left) if left else []
        if not picks:
            self.exhausted = True
            return
        fits = []
        for pick in picks:
            trial_model, trial_free = _assemble(
                self.model, [*self.terms, *chosen, pick], self.last.model
            )
            fits.append(
                (pick, _fit(trial_model, self.measurement, trial_free, self.priors, self.budget))
            )
        pick, self.last = min(fits, key=lambda item: item[1].chi_square_after)
        self.rungs.append(((*chosen, pick), self.last))


def _remove(
    model: LateralModel,
    measurement: FrequencyMeasurement,
    priors: Mapping[str, Prior] | None,
    terms: list[str],
    current: FitResult,
    deadline: float,
) -> tuple[str, FitResult, Step] | None:
    """The earlier term that no longer passes (F-to-remove, uncorrected, at the same level),
    the one that matters least, with the refit without it; None when all still pass."""
    budget = max(deadline - time.perf_counter(), 1e-3)
    worst = None
    for term in terms[:-1]:
        kept = [t for t in terms if t != term]
        trial_model, trial_free = _assemble(model, kept, current.model)
        refit = _fit(trial_model, measurement, trial_free, priors, budget)
        added = tuple(n for n in _assemble(model, terms, current.model)[1] if n not in trial_free)
        step = _step(term, added, refit.chi_square_after - current.chi_square_after, current, 1)
        step = replace(step, chi_square=refit.chi_square_after)
        if step.p_value >= SIGNIFICANCE and (worst is None or step.p_value > worst[2].p_value):
            worst = (term, refit, step)
    return worst


def _step(term: str, added: tuple[str, ...], drop: float, refit: FitResult, tried: int) -> Step:
    """The test of a fall ``drop`` of chi-square from ``added`` parameters, ``refit`` the fit
    with them: F-to-enter p-value (Bonferroni over ``tried`` terms) and BIC change."""
    drop = max(drop, 0.0)
    _, p = drop_test(drop, len(added), refit.residual)
    scale = refit.residual.variance_scale * refit.residual.correlation_factor
    points = refit.degrees_of_freedom + len(refit.estimates)
    delta_bic = -drop / scale + len(added) * math.log(points)
    return Step(term, added, refit.chi_square_after, min(1.0, p * tried), delta_bic, tried)


def _fit(
    model: LateralModel,
    measurement: FrequencyMeasurement,
    names: tuple[str, ...],
    priors: Mapping[str, Prior] | None,
    budget: float,
) -> FitResult:
    own = {k: v for k, v in (priors or {}).items() if k in names}
    return fit(model, measurement, names, own or None, time_limit_s=budget)


def _screen(
    current: FitResult, data: WeightedData, free: tuple[str, ...], candidates: Sequence[str]
) -> list[str]:
    """The :data:`SCREENED` derivatives whose corrections lower chi-square most to first order
    at ``current``: ``(j_perp . r)^2 / |j_perp|^2``, ``j_perp`` the weighted sensitivity
    orthogonal to those of the free parameters (the partial-F numerator of stepwise
    regression); best first."""
    if not candidates:
        return []
    model = current.model
    values = model.parameter_values()
    names = (*free, *candidates)
    theta = np.array([values[n] for n in names])
    _, derivatives = log_response_derivatives(model, data.omega, names, theta, data.pairs)
    J = data.jacobian(derivatives)
    r = data.residuals(log_response(model, data.omega, {}, data.pairs))
    base, columns = J[:, : len(free)], J[:, len(free) :]
    if free:
        q, _ = np.linalg.qr(base)
        columns = columns - q @ (q.T @ columns)
        r = r - q @ (q.T @ r)
    norms = np.sum(columns**2, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        gain = np.where(norms > 0, (columns.T @ r) ** 2 / norms, 0.0)
    order = [int(k) for k in np.argsort(-gain) if gain[k] > 0]
    return [candidates[k] for k in order[:SCREENED]]

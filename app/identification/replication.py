"""Does an effect found in one record improve the prediction of another? Cross-validation.

An effect fitted to record 1 (the diagnosed measurement) is confirmed on an independent record
of the same test point (another run, another flight: a *replicate*) when the refit with the
effect predicts the replicate better than the baseline fit does, neither refitted to it. A
bias of one record's estimator (leakage at a peak, a transient, a turbulence patch) does not
repeat on an independent record, and an effect that absorbs it predicts the other record no
better, usually worse; physics repeats.

The test: the improvement ``Delta = chi^2_baseline - chi^2_effect`` on the replicate, over the
variance scale and correlation factor of what the effect's prediction leaves there
(:mod:`app.identification.significance`), must exceed the ``1 - LEVEL`` quantile of
``chi^2(k)``: the fall that noise alone gives ``k`` parameters fitted to that record with
probability ``LEVEL``. Out of sample the fall is smaller than in sample, so this is a demanding
test; it is the one a fit to the replicate itself would pass.

Power before judgement. A replicate that fails the test is evidence against the effect only if
it could have passed it. If the effect is real at its fitted size, the replicate's improvement
is expected to be ``lambda = sum |w (ln T_effect - ln T_baseline)|^2 / (s^2 kappa)`` over the
replicate's usable points, ``w`` its own weights (``1 / sigma``) and ``s^2 kappa`` the scale of
``Delta``: what the effect changes, measured in that record's noise. The test's power is then
``P(chi'^2(k, lambda) > threshold)`` (non-central chi-square, the likelihood-ratio statistic of
``k`` parameters whose true effect has non-centrality ``lambda``). Out of sample
``Delta = lambda + 2 d.e`` is nearer ``N(lambda, 4 lambda)``, mean ``k`` lower: at the design
power the two differ by a few hundredths (``tests/identification/test_replication.py``
measures it). A replicate that fails with power below :data:`POWER` (a turbulent flight, a record
whose band misses where the effect acts) is ``inconclusive``: it neither confirms the effect nor
counts against it.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from app.identification.jacobian import log_response
from app.identification.residuals import WeightedData, wrap
from app.identification.significance import LEVEL, residual_statistics
from app.physics.model import LateralModel

POWER = 0.8
"""Power below which a replicate that does not confirm an effect is ``inconclusive``: the
usual design power of a test (Cohen 1988: a miss rate of 1 in 5 against a false-alarm rate of
:data:`~app.identification.significance.LEVEL`). A record that would miss a real effect of the
fitted size more often than that says little by missing it."""

VERDICTS = ("confirmed", "not_confirmed", "inconclusive")
"""What a replicate can say of an effect."""


@dataclass(frozen=True)
class Replication:
    """One replicate's verdict on an effect.

    Attributes
    ----------
    record : the replicate's number as the user counts records (2 for the first replicate)
    chi_square_baseline : the baseline fit's prediction of the replicate, ``sum r^2``
    chi_square_effect : the refit with the effect's prediction of it
    improvement : ``chi_square_baseline - chi_square_effect`` over ``s^2 kappa`` (negative when
        the effect predicts it worse)
    threshold : the improvement that confirms the effect (``chi^2(k)`` quantile)
    confirmed : ``improvement > threshold``
    expected_improvement : ``lambda``, the improvement expected if the effect is real at its
        fitted size, on the scale of ``improvement``
    power : the probability that the test confirms a real effect of that size,
        ``P(chi'^2(k, lambda) > threshold)``
    verdict : ``"confirmed"``; ``"not_confirmed"`` (not confirmed although the power is at
        least :data:`POWER`: evidence against); ``"inconclusive"`` (not confirmed, power below)
    """

    record: int
    chi_square_baseline: float
    chi_square_effect: float
    improvement: float
    threshold: float
    confirmed: bool
    expected_improvement: float
    power: float
    verdict: str


def replicate(
    baseline: LateralModel,
    with_effect: LateralModel,
    added: int,
    replicates: Sequence[WeightedData],
) -> tuple[Replication, ...]:
    """Each replicate's verdict on the effect that turns ``baseline`` into ``with_effect``
    (``added`` parameters)."""
    threshold = float(stats.chi2.isf(LEVEL, added))
    out = []
    for number, data in enumerate(replicates, start=2):
        before = residual_statistics(baseline, data, 0)
        after = residual_statistics(with_effect, data, 0)
        scale = after.variance_scale * after.correlation_factor
        improvement = (before.chi_square - after.chi_square) / scale
        expected = effect_size(baseline, with_effect, data) / scale
        power = replication_power(expected, added, threshold)
        confirmed = improvement > threshold
        out.append(
            Replication(
                record=number,
                chi_square_baseline=before.chi_square,
                chi_square_effect=after.chi_square,
                improvement=improvement,
                threshold=threshold,
                confirmed=confirmed,
                expected_improvement=expected,
                power=power,
                verdict=judge(confirmed, power),
            )
        )
    return tuple(out)


def effect_size(baseline: LateralModel, with_effect: LateralModel, data: WeightedData) -> float:
    """``sum |w (ln T_effect - ln T_baseline)|^2`` over the usable points of ``data``, in its
    weights: the fall of chi-square on ``data`` if it were ``with_effect`` without noise."""
    before = log_response(baseline, data.omega, {}, data.pairs)
    after = log_response(with_effect, data.omega, {}, data.pairs)
    magnitude = (after.real - before.real) / data.sigma_log_magnitude
    phase = wrap(after.imag - before.imag) / data.sigma_phase
    return float(np.sum(magnitude[data.usable] ** 2) + np.sum(phase[data.usable] ** 2))


def replication_power(expected: float, added: int, threshold: float) -> float:
    """``P(chi'^2(added, expected) > threshold)``: the power of the replication test."""
    if expected <= 0.0:
        return float(stats.chi2.sf(threshold, added))
    return float(stats.ncx2.sf(threshold, added, expected))


def judge(confirmed: bool, power: float) -> str:
    """A replicate's verdict: confirmed, else not_confirmed at a power of at least
    :data:`POWER`, else inconclusive."""
    if confirmed:
        return "confirmed"
    return "not_confirmed" if power >= POWER else "inconclusive"

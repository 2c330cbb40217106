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
"""

from collections.abc import Sequence
from dataclasses import dataclass

from scipy import stats

from app.identification.residuals import WeightedData
from app.identification.significance import LEVEL, residual_statistics
from app.physics.model import LateralModel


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
    """

    record: int
    chi_square_baseline: float
    chi_square_effect: float
    improvement: float
    threshold: float
    confirmed: bool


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
        out.append(
            Replication(
                record=number,
                chi_square_baseline=before.chi_square,
                chi_square_effect=after.chi_square,
                improvement=improvement,
                threshold=threshold,
                confirmed=improvement > threshold,
            )
        )
    return tuple(out)

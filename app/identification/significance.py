"""When is a fall of chi-square evidence? Tests that stay honest when the residual is not noise.

A fit's weighted residuals ``r`` (:mod:`app.identification.residuals`) are independent standard
normal deviates only when the model is right and the stated standard deviations are. Real data
break both: a model that is structurally a little wrong leaves a smooth residual, correlated from
one frequency to the next, and a windowed estimate correlates neighbouring points through the
window's leakage. A likelihood-ratio test that counts every point as independent then turns any
systematic residual into overwhelming significance (p-values of 1e-49 for a 0.8 ms delay).

Two corrections, both measured on the residual the test is about:

- **Model error.** When the refit's chi-square is beyond its sampling distribution
  (:func:`within_noise` is False), the excess is treated as extra variance, as an F test does
  with an estimated scale: ``s^2 = max(1, chi^2 / nu)``.
- **Correlation.** The residual's lag-one autocorrelation along frequency, ``rho``
  (:func:`residual_correlation`), inflates the variance of every sum of residuals by about
  ``kappa = (1 + rho) / (1 - rho)`` (the variance of the mean of an AR(1) sequence; Bartlett
  1946, the same correction as Morelli and Klein's for coloured output-error residuals) and
  leaves ``nu / kappa`` effective degrees of freedom.

The drop ``Delta chi^2`` of ``k`` added parameters is then tested as
``Delta chi^2 / kappa ~ chi^2(k)`` when the refit is within the noise and its scale is known,
else as ``F = Delta chi^2 / (k s^2 kappa) ~ F(k, nu / kappa)``. White residuals of a right model
give ``rho ~ 0`` and ``s^2 = 1``: the ordinary likelihood-ratio test.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import signal, stats

from app.identification.jacobian import log_response
from app.identification.residuals import WeightedData
from app.physics.model import LateralModel

LEVEL = 0.01
"""Probability that a right model's chi-square is called beyond the noise (one-sided)."""

MAX_CORRELATION = 0.98
"""Largest lag-one correlation used: ``kappa <= 99``, so that a residual that is all structure
still leaves at least 1 % of its points as effective degrees of freedom."""


@dataclass(frozen=True)
class ResidualStatistics:
    """What a fit leaves.

    Attributes
    ----------
    chi_square : ``sum r^2`` over the data residuals (dimensionless)
    degrees_of_freedom : residuals minus free parameters, ``nu``
    correlation : lag-one autocorrelation of the residuals along frequency, ``rho`` in
        ``[0, MAX_CORRELATION]``
    scale_known : whether the standard deviations' scale is known (else estimated)
    """

    chi_square: float
    degrees_of_freedom: int
    correlation: float
    scale_known: bool

    @property
    def reduced_chi_square(self) -> float:
        return self.chi_square / self.degrees_of_freedom

    @property
    def correlation_factor(self) -> float:
        """``kappa = (1 + rho) / (1 - rho)``: the variance inflation of a sum of residuals."""
        return (1.0 + self.correlation) / (1.0 - self.correlation)

    @property
    def upper_limit(self) -> float:
        """The reduced chi-square a right model exceeds with probability :data:`LEVEL`."""
        return noise_limit(self.degrees_of_freedom)

    @property
    def within_noise(self) -> bool:
        """True when the scale is known and the chi-square is inside its distribution."""
        return self.scale_known and self.reduced_chi_square <= self.upper_limit

    @property
    def excess(self) -> float:
        """``chi^2 - nu``: the part of the chi-square beyond what noise gives on average."""
        return max(self.chi_square - self.degrees_of_freedom, 0.0)

    @property
    def variance_scale(self) -> float:
        """``s^2``: 1 within the noise, else ``chi^2 / nu`` (never below 1 at a known scale)."""
        if self.within_noise:
            return 1.0
        scale = self.reduced_chi_square
        return max(scale, 1.0) if self.scale_known else scale


def noise_limit(dof: int, level: float = LEVEL) -> float:
    """Upper ``1 - level`` quantile of a reduced chi-square with ``dof`` degrees of freedom."""
    return float(stats.chi2.isf(level, dof) / dof)


def residual_statistics(
    model: LateralModel, data: WeightedData, free_parameters: int
) -> ResidualStatistics:
    """The chi-square, degrees of freedom and correlation that ``model`` leaves on ``data``."""
    residuals = data.residuals(log_response(model, data.omega, {}, data.pairs))
    return statistics_of(residuals, data, free_parameters)


def statistics_of(
    residuals: np.ndarray, data: WeightedData, free_parameters: int
) -> ResidualStatistics:
    """:class:`ResidualStatistics` of ``residuals`` (as :meth:`WeightedData.residuals` lays
    them out) left by a fit of ``free_parameters`` parameters."""
    return ResidualStatistics(
        chi_square=float(residuals @ residuals),
        degrees_of_freedom=max(data.size - free_parameters, 1),
        correlation=residual_correlation(residuals, data.runs),
        scale_known=data.scale_known,
    )


def residual_correlation(residuals: np.ndarray, runs: Sequence[int]) -> float:
    """Lag-one autocorrelation of weighted residuals along frequency, pooled over the channels
    and over magnitude and phase: ``sum r_i r_(i+1) / sum r_i^2`` over neighbouring usable
    points of one channel (``runs``: :attr:`WeightedData.runs`). Not centred: a residual of
    constant sign is correlation, as it should be. Clipped into ``[0, MAX_CORRELATION]`` (a
    negative value would claim more information than independent points hold)."""
    squares = float(residuals @ residuals)
    if squares == 0.0:
        return 0.0
    products = sum(float(r[:-1] @ r[1:]) for r in _split(residuals, runs))
    return float(np.clip(products / squares, 0.0, MAX_CORRELATION))


def correlated_information(jacobian: np.ndarray, runs: Sequence[int], rho: float) -> np.ndarray:
    """``J^T R J`` for residuals whose correlation along each run is ``R_ij = rho^|i - j|``
    (AR(1), the model behind ``kappa``), ``(P, P)`` from ``jacobian`` ``(size, P)``.

    The middle of the sandwich covariance ``M^-1 J^T R J M^-1`` of a least-squares estimate
    whose residuals are correlated (Morelli and Klein, "Accuracy of aerodynamic model
    parameters estimated from flight test data", J. Guidance 20(1), 1997, for coloured
    output-error residuals). ``R x`` of one run is the forward and the backward first-order
    recursion ``f_i = x_i + rho f_(i-1)`` summed, minus ``x``.
    """
    products = np.zeros((jacobian.shape[1],) * 2)
    for block in _split(jacobian, runs):
        forward = signal.lfilter([1.0], [1.0, -rho], block, axis=0)
        backward = signal.lfilter([1.0], [1.0, -rho], block[::-1], axis=0)[::-1]
        products += block.T @ (forward + backward - block)
    return products


def _split(values: np.ndarray, runs: Sequence[int]) -> list[np.ndarray]:
    """``values`` cut along its first axis into consecutive pieces of the lengths ``runs``."""
    return np.split(values, np.cumsum(runs)[:-1])


def drop_test(drop: float, added: int, refit: ResidualStatistics) -> tuple[str, float]:
    """Uncorrected p-value of a fall ``drop`` of chi-square from ``added`` parameters, given what
    the refit leaves (module docstring): ``("chi2", p)`` or ``("F", p)``."""
    kappa = refit.correlation_factor
    if refit.within_noise:
        return "chi2", float(stats.chi2.sf(drop / kappa, added))
    F = drop / (added * refit.variance_scale * kappa)
    effective_dof = max(refit.degrees_of_freedom / kappa, 1.0)
    return "F", float(stats.f.sf(F, added, effective_dof))

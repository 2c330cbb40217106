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

from dataclasses import dataclass

import numpy as np
from scipy import stats

from app.identification.jacobian import log_response
from app.identification.residuals import WeightedData, wrap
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
    magnitude, phase = weighted_residuals(model, data)
    chi_square = float(sum(np.sum(part[data.usable] ** 2) for part in (magnitude, phase)))
    return ResidualStatistics(
        chi_square=chi_square,
        degrees_of_freedom=max(data.size - free_parameters, 1),
        correlation=residual_correlation(magnitude, phase, data.usable),
        scale_known=data.scale_known,
    )


def weighted_residuals(model: LateralModel, data: WeightedData) -> tuple[np.ndarray, np.ndarray]:
    """Magnitude and phase residuals of ``model`` over their standard deviations, ``(C, n)``
    each (model minus measurement; meaningful where ``data.usable``)."""
    log_model = log_response(model, data.omega, {}, data.pairs)
    magnitude = (log_model.real - data.log_magnitude) / data.sigma_log_magnitude
    phase = wrap(log_model.imag - data.phase) / data.sigma_phase
    return magnitude, phase


def residual_correlation(magnitude: np.ndarray, phase: np.ndarray, usable: np.ndarray) -> float:
    """Lag-one autocorrelation of weighted residuals along frequency, pooled over the channels
    and over magnitude and phase: ``sum r_i r_(i+1) / sum r_i^2`` over neighbouring usable points
    of one channel. Not centred: a residual of constant sign is correlation, as it should be.
    Clipped into ``[0, MAX_CORRELATION]`` (a negative value would claim more information than
    independent points hold)."""
    products = squares = 0.0
    for part in (magnitude, phase):
        for row, keep in zip(part, usable, strict=True):
            r = row[keep]
            products += float(np.dot(r[:-1], r[1:]))
            squares += float(np.dot(r, r))
    if squares == 0.0:
        return 0.0
    return float(np.clip(products / squares, 0.0, MAX_CORRELATION))


def drop_test(drop: float, added: int, refit: ResidualStatistics) -> tuple[str, float]:
    """Uncorrected p-value of a fall ``drop`` of chi-square from ``added`` parameters, given what
    the refit leaves (module docstring): ``("chi2", p)`` or ``("F", p)``."""
    kappa = refit.correlation_factor
    if refit.within_noise:
        return "chi2", float(stats.chi2.sf(drop / kappa, added))
    F = drop / (added * refit.variance_scale * kappa)
    effective_dof = max(refit.degrees_of_freedom / kappa, 1.0)
    return "F", float(stats.f.sf(F, added, effective_dof))

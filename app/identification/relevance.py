"""Does an effect matter? Practical significance beside the statistical.

With hundreds of points every small structural mismatch is statistically significant, so an
effect is named only if it also matters (:class:`Tolerance`, user options with these defaults):

- it changes the fitted response by more than a modelling tolerance somewhere in the measured
  band: ``0.5 dB`` or ``3.8 deg``. An error of that size at every point costs ``J = 20 (0.5^2)
  = 5`` or ``J = 20 (0.01745) 3.8^2 = 5`` (:mod:`app.identification.compare`), a tenth of CIFER's
  ``J <= 50`` for responses nearly indistinguishable from the data (Tischler and Remple,
  *Aircraft and Rotorcraft System Identification*, 2nd ed., ch. 11): a model that close is
  used as it is, and an effect that moves it by less is not worth naming; or
- it moves a free derivative by more than 10 % of its value and more than its standard error:
  10 % is the accuracy to which flight-test derivatives are quoted and compared (and CIFER's
  insensitivity limit below).

An effect whose own parameters are not determined is not named either: by CIFER's guidelines a
Cramer-Rao bound above 20 % of the value, or an insensitivity above 10 %, means the data do not
determine it. The standard errors are the fit's, which are corrected for what it leaves (model
error, correlated residuals: :mod:`app.identification.fit`).
"""

import math
from dataclasses import dataclass

import numpy as np

from app.identification.fit import Estimate, FitResult
from app.identification.jacobian import log_response
from app.identification.measurement import DB_PER_NEPER
from app.identification.residuals import WeightedData, wrap

MAX_CRAMER_RAO_PERCENT = 20.0
"""A parameter whose (corrected) Cramer-Rao bound exceeds this share of its value is not
determined (CIFER's guideline)."""

MAX_INSENSITIVITY_PERCENT = 10.0
"""A parameter whose insensitivity exceeds this share of its value is not determined."""


RESOLVED_SIGMA = 2.0
"""A derivative's value is resolved from zero beyond this many of its standard errors (|value|
/ std > 2: a two-sided 95 % test that it is not zero)."""


@dataclass(frozen=True)
class Tolerance:
    """The modelling tolerance: below it an effect is minor (module docstring).

    Attributes
    ----------
    magnitude_db : largest change of ``|T|`` that does not matter, dB (default 0.5)
    phase_deg : largest change of the phase that does not matter, deg (default 3.8)
    derivative_percent : largest shift of a free derivative that does not matter, % of its
        value (default 10)
    """

    magnitude_db: float = 0.5
    phase_deg: float = 3.8
    derivative_percent: float = 10.0


@dataclass(frozen=True)
class Relevance:
    """How much an effect changes the fitted model.

    Attributes
    ----------
    magnitude_change_db, phase_change_deg : largest change of the fitted response over the
        usable points of every measured pair, dB and deg
    largest_shift : the free derivative that moves most, relative to its value (None if none)
    shift_percent : its shift, % of its baseline value
    shift_sigma : its shift over its corrected standard error (inf without one)
    undetermined : the effect's parameters the data do not determine
    practical : changes the response or a derivative by more than the tolerance
    """

    magnitude_change_db: float
    phase_change_deg: float
    largest_shift: str | None
    shift_percent: float
    shift_sigma: float

    @property
    def shift_resolved(self) -> bool:
        """Whether the shifted derivative's baseline value is resolved from zero (beyond
        :data:`RESOLVED_SIGMA` standard errors): only then is a shift in % a measure; a value
        near zero moves by hundreds of % for any change, and its shift is told in sigma."""
        return self.shift_percent > 0.0 and 100.0 * self.shift_sigma / self.shift_percent > (
            RESOLVED_SIGMA
        )

    undetermined: tuple[str, ...]
    practical: bool


def relevance(
    baseline: FitResult,
    refit: FitResult,
    added: tuple[str, ...],
    data: WeightedData,
    tolerance: Tolerance,
) -> Relevance:
    """How much the effect whose parameters are ``added`` changes ``baseline`` into ``refit``."""
    before = log_response(baseline.model, data.omega, {}, data.pairs)
    after = log_response(refit.model, data.omega, {}, data.pairs)
    magnitude = float(DB_PER_NEPER * np.max(np.abs(after.real - before.real)[data.usable]))
    phase = math.degrees(float(np.max(np.abs(wrap(after.imag - before.imag))[data.usable])))
    name, percent, sigma = _largest_shift(baseline, refit)
    moves_derivative = percent > tolerance.derivative_percent and sigma > 1.0
    undetermined = tuple(n for n in added if not _determined(refit.estimates[n]))
    return Relevance(
        magnitude_change_db=magnitude,
        phase_change_deg=phase,
        largest_shift=name,
        shift_percent=percent,
        shift_sigma=sigma,
        undetermined=undetermined,
        practical=magnitude > tolerance.magnitude_db
        or phase > tolerance.phase_deg
        or moves_derivative,
    )


def _largest_shift(baseline: FitResult, refit: FitResult) -> tuple[str | None, float, float]:
    """The free derivative that moves most relative to its value: name, %, sigmas."""
    best: tuple[str | None, float, float] = (None, 0.0, 0.0)
    for name, before in baseline.estimates.items():
        shift = abs(refit.estimates[name].value - before.value)
        percent = _ratio(100.0 * shift, abs(before.value))
        sigma = _ratio(shift, before.std or 0.0)
        if percent > best[1]:
            best = (name, percent, sigma)
    return best


def _ratio(x: float, scale: float) -> float:
    """``x / scale``; infinite for a non-zero ``x`` over a zero scale, 0 for ``0 / 0``."""
    if scale > 0.0:
        return x / scale
    return math.inf if x > 0.0 else 0.0


def _determined(estimate: Estimate) -> bool:
    """Standard error within 20 % of the value, insensitivity within 10 %."""
    if estimate.std_percent is None or estimate.insensitivity_percent is None:
        return False
    return (
        estimate.std_percent <= MAX_CRAMER_RAO_PERCENT
        and estimate.insensitivity_percent <= MAX_INSENSITIVITY_PERCENT
    )

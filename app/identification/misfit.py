"""What a fit leaves beyond the noise ("out-of-catalog misfit"): where it sits, in which band,
and the low-order channel correction that removes it, as an effect ready to add.

From the fitted model's weighted residuals against the measurement (those the fit minimised,
:mod:`app.identification.residuals`), the misfit is tested, located and described:

1. **Test.** ``chi^2`` against the upper ``1 - significance`` quantile of the chi-square
   distribution with the fit's degrees of freedom (one-sided: a chi-square below its band says
   the stated noise is too large, not that the model misses something). Within it: no misfit.
2. **Pairs.** Each measured pair's ``chi^2_c`` with its share ``d_c = n_c dof / N`` of the
   degrees of freedom (``n_c`` of the ``N`` residuals are its own) and its share of the excess
   ``chi^2 - dof``; a pair is significant on its own when ``chi^2_c`` passes the upper
   ``1 - significance / C`` quantile (Bonferroni over the ``C`` pairs).
3. **Pattern.** For each measured output and input, the chi-square left if that channel were
   multiplied by a free correction at every frequency (any sensor or actuator transfer) and
   the fit's parameters were refitted (to first order, by projection off the fit's Jacobian).
   The channel explains the misfit when what is left of the excess is at most
   :data:`CHANNEL_EXCESS_LEFT` of it, or within the noise; the channel leaving least is the
   pattern, ``"output:<name>"`` or ``"input:<name>"``. Else ``"dynamics"`` when at least
   :data:`DYNAMICS_PAIR_SHARE` of the pairs are significant on their own, else
   ``"scattered"``. With one input measured, an output's correction is free on its only pair
   and explains any misfit held by that pair: the pattern then says where, not why (the
   description says what the other input would settle).
4. **Band.** The smallest contiguous band of frequencies holding :data:`BAND_SHARE` of the
   excess, on the located channel's pairs (on every pair without a channel).
5. **Correction.** On a channel, the family of :mod:`app.identification.channel_correction`
   (gain, lag, delay, pole/zero) ranked by BIC; the best becomes a ``custom_transfer`` proposal.
"""

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy.stats import chi2

from app.identification.channel_correction import (
    ChannelCorrection,
    Linearization,
    fit_corrections,
    orthonormal_columns,
)
from app.identification.errors import MeasurementError
from app.identification.fit import FitResult
from app.identification.jacobian import log_response, log_response_derivatives
from app.identification.measurement import FrequencyMeasurement
from app.identification.residuals import WeightedData
from app.physics.channels import INPUTS, OUTPUTS, PAIRS, split_pair

CHANNEL_EXCESS_LEFT = 0.1
"""A channel explains the misfit when a free correction on it leaves at most a tenth of the
excess (or no more than the noise would). A tenth, because what the user does next is the same
whatever that remainder is: add the channel's correction and refit, and the refit judges the
rest; and a channel effect of any shape is covered, so a true one leaves only the noise, while
a misfit of the aircraft's dynamics, different on every pair, leaves most of its excess."""

DYNAMICS_PAIR_SHARE = 0.75
"""No channel explains it, and at least three quarters of the measured pairs show misfit on
their own: a mode the model places wrong shows in every response exciting it, though a pair
dominated by another mode or by kinematics (``phi`` at low frequency) may stay in the noise."""

BAND_SHARE = 0.8
"""The band reported holds four fifths of the excess: where the misfit mostly sits, without
the tails that noise spreads over the whole grid."""


@dataclass(frozen=True)
class PairMisfit:
    """One measured pair's part of the misfit.

    Attributes
    ----------
    pair : ``"<output>/<input>"``, e.g. ``"p/delta_a"``
    chi_square : its residuals' sum of squares
    degrees_of_freedom : its share ``n_c dof / N`` of the fit's degrees of freedom
    excess_share : ``(chi_square - degrees_of_freedom) / (chi^2 - dof)``; negative for a pair
        below its noise
    significant : whether ``chi_square`` passes its own upper ``1 - significance / C`` quantile
    """

    pair: str
    chi_square: float
    degrees_of_freedom: float
    excess_share: float
    significant: bool


@dataclass(frozen=True)
class ChannelTest:
    """What a free correction at every frequency on one channel would leave.

    Attributes
    ----------
    channel : ``"output:<name>"`` or ``"input:<name>"``
    chi_square_left : the chi-square left, the fit's parameters refitted to first order
    degrees_of_freedom_left : residuals minus the correction's and the fit's parameters
    excess_explained_share : ``1 - (chi_square_left - dof_left) / (chi^2 - dof)``
    explains : whether the channel explains the misfit (:data:`CHANNEL_EXCESS_LEFT`)
    """

    channel: str
    chi_square_left: float
    degrees_of_freedom_left: int
    excess_explained_share: float
    explains: bool


@dataclass(frozen=True)
class Misfit:
    """The misfit a fit leaves beyond the noise.

    Attributes
    ----------
    chi_square, degrees_of_freedom : the fit's, in the measurement's weights
    chi_square_limit : the upper ``1 - significance`` quantile of ``chi^2(dof)`` it exceeds
    excess_chi_square : ``chi_square - degrees_of_freedom``: the part beyond the noise
    pairs : each measured pair's part, in ``PAIRS`` order
    channel_tests : every measured output and input, best explanation first
    pattern : ``"output:<name>"``, ``"input:<name>"``, ``"dynamics"`` or ``"scattered"``
    band_rad_s : ``(low, high)``, rad/s: the smallest band holding :data:`BAND_SHARE` of the
        excess on the pattern's pairs
    low_order : the best correction by BIC on a channel pattern, else None
    corrections : every form fitted, best first (empty without a channel)
    proposal : ``low_order`` as a ``custom_transfer`` ``EffectSpec`` dict, else None
    description : one paragraph for the flight-test engineer
    """

    chi_square: float
    degrees_of_freedom: int
    chi_square_limit: float
    excess_chi_square: float
    pairs: tuple[PairMisfit, ...]
    channel_tests: tuple[ChannelTest, ...]
    pattern: str
    band_rad_s: tuple[float, float]
    low_order: ChannelCorrection | None
    corrections: tuple[ChannelCorrection, ...]
    proposal: dict[str, Any] | None
    description: str

    @property
    def low_order_excess_removed(self) -> float | None:
        """Share of the excess the best correction removes; None without one."""
        if self.low_order is None:
            return None
        c = self.low_order
        return (c.chi_square_before - c.chi_square_after) / self.excess_chi_square


def describe_misfit(
    fit: FitResult, measurement: FrequencyMeasurement, *, significance: float = 0.01
) -> Misfit | None:
    """The misfit ``fit`` leaves on ``measurement``, or None when it is within the noise.

    Parameters
    ----------
    fit : a fit of a model to ``measurement`` (its model and free parameters are used)
    measurement : the measurement it was fitted to
    significance : false-alarm probability of the chi-square test (and, split over the pairs,
        of each pair's), in (0, 0.5)

    Returns
    -------
    None when ``chi^2 <= chi2.ppf(1 - significance, dof)``; else a :class:`Misfit`.

    Raises
    ------
    MeasurementError
        At ``averages`` when the noise scale is unknown (no number of averages, no per-point
        standard deviations): the chi-square cannot then be judged against the noise.

    Notes
    -----
    The refits to first order free the fit's parameters (``fit.estimates``) without its
    priors, which a :class:`FitResult` does not hold; the test and the shares do not depend on
    them. The refit with the proposal added (:func:`~app.identification.fit.fit`) is the exact
    check.
    """
    if not 0.0 < significance < 0.5:
        raise ValueError(f"{significance=} must lie in (0, 0.5)")
    if fit.noise_scale_estimated:
        raise MeasurementError(
            "the misfit is judged against the noise, whose scale this measurement does not "
            "state: give the number of averages or per-point standard deviations",
            field="averages",
        )
    data = WeightedData.from_measurement(measurement)
    log_T = log_response(fit.model, data.omega, {}, data.pairs)
    residuals = data.residuals(log_T)
    total, dof = float(residuals @ residuals), fit.degrees_of_freedom
    limit = float(chi2.ppf(1.0 - significance, dof))
    if total <= limit:
        return None
    excess = total - dof
    per_point = _per_point(data, residuals)
    pairs = _pair_misfits(data, per_point, dof, excess, significance)
    theta, linearize = _linearization(fit, data)
    basis = orthonormal_columns(linearize(theta)[1])
    tests = sorted(
        (_channel_test(data, residuals, basis, c, m, excess, significance)
         for c, m in _channels(data).items()),
        key=lambda t: t.chi_square_left - t.degrees_of_freedom_left,
    )  # fmt: skip
    pattern = _pattern(tests, pairs)
    on = _channels(data).get(pattern, np.ones(data.pairs.size, dtype=bool))
    band = _band(data, per_point, on, dof)
    corrections = (
        tuple(fit_corrections(data, linearize, theta, on, pattern, band))
        if pattern.startswith(("output:", "input:"))
        else ()
    )
    best = corrections[0] if corrections else None
    misfit = Misfit(
        chi_square=total, degrees_of_freedom=dof, chi_square_limit=limit,
        excess_chi_square=excess, pairs=pairs, channel_tests=tuple(tests), pattern=pattern,
        band_rad_s=band, low_order=best, corrections=corrections,
        proposal=best.effect_spec() if best else None, description="",
    )  # fmt: skip
    return replace(misfit, description=_description(misfit, significance))


def _linearization(fit: FitResult, data: WeightedData) -> tuple[np.ndarray, Linearization]:
    """The fit's estimates, and its model's ``(ln T, data Jacobian)`` at any values of them."""
    names = list(fit.estimates)

    def linearize(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        log_T, derivatives = log_response_derivatives(
            fit.model, data.omega, names, theta, data.pairs
        )
        return log_T, data.jacobian(derivatives)

    return np.array([e.value for e in fit.estimates.values()]), linearize


def _per_point(data: WeightedData, residuals: np.ndarray) -> np.ndarray:
    """``r_mag^2 + r_phase^2`` per pair and frequency, ``(C, n)``; 0 at unusable points."""
    return np.asarray(_unflatten(data, residuals**2).sum(axis=0))


def _unflatten(data: WeightedData, vector: np.ndarray) -> np.ndarray:
    """A residual-layout vector as ``(2, C, n)`` (magnitude, phase), 0 at unusable points."""
    out = np.zeros((2, *data.usable.shape), dtype=vector.dtype)
    m = np.count_nonzero(data.usable)
    out[0][data.usable], out[1][data.usable] = vector[:m], vector[m:]
    return out


def _pair_misfits(
    data: WeightedData, per_point: np.ndarray, dof: int, excess: float, significance: float
) -> tuple[PairMisfit, ...]:
    """Each pair's chi-square, degrees of freedom, share of the excess and own test."""
    counts = 2 * data.usable.sum(axis=1)
    found = []
    for c, index in enumerate(data.pairs):
        x, d = float(per_point[c].sum()), float(counts[c] * dof / data.size)
        limit = chi2.ppf(1.0 - significance / data.pairs.size, d)
        found.append(PairMisfit(PAIRS[index], x, d, (x - d) / excess, bool(x > limit)))
    return tuple(found)


def _channels(data: WeightedData) -> dict[str, np.ndarray]:
    """Every measured output and input: the mask ``(C,)`` of its pairs."""
    names = [split_pair(PAIRS[i]) for i in data.pairs]
    channels = {f"output:{o}": np.array([n[0] == o for n in names]) for o in OUTPUTS}
    channels |= {f"input:{i}": np.array([n[1] == i for n in names]) for i in INPUTS}
    return {name: mask for name, mask in channels.items() if mask.any()}


def _channel_test(
    data: WeightedData,
    residuals: np.ndarray,
    basis: np.ndarray,
    channel: str,
    on: np.ndarray,
    excess: float,
    significance: float,
) -> ChannelTest:
    """What a free correction ``ln C(omega_k)`` (magnitude and phase at every frequency) on the
    pairs ``on`` leaves, with the fit's parameters refitted to first order.

    Notes
    -----
    The correction spans the columns ``E``: at each frequency and component, ``1 / sigma`` on
    the channel's usable points. Their supports are disjoint, so projecting off ``E`` is a
    weighted mean removal per frequency; what is left of ``r`` after ``E`` and the Jacobian
    ``J`` is the least-squares residual of ``P_E' r`` on ``P_E' J``.
    """
    weights = np.where(data.usable & on[:, None], 1.0, 0.0)
    sigmas = np.stack([data.sigma_log_magnitude, data.sigma_phase])
    column = weights / sigmas  # (2, C, n): the columns of E, frequency by frequency
    norm2 = (column**2).sum(axis=1)  # (2, n)

    def off_correction(vector: np.ndarray) -> np.ndarray:
        v = _unflatten(data, vector)
        coefficient = np.divide((column * v).sum(axis=1), norm2, where=norm2 > 0,
                                out=np.zeros_like(norm2))  # fmt: skip
        v = v - column * coefficient[:, None, :]
        return np.concatenate([v[0][data.usable], v[1][data.usable]])

    r = off_correction(residuals)
    jacobian = np.zeros((r.size, basis.shape[1]))
    for k, b in enumerate(basis.T):
        jacobian[:, k] = off_correction(b)
    b, _, rank, _ = np.linalg.lstsq(jacobian, r, rcond=1e-10)
    left = float(np.sum((r - jacobian @ b) ** 2))
    dof_left = data.size - int(np.count_nonzero(norm2 > 0)) - int(rank)
    noise = float(chi2.ppf(1.0 - significance, dof_left)) - dof_left if dof_left > 0 else 0.0
    excess_left = left - dof_left
    return ChannelTest(
        channel=channel, chi_square_left=left, degrees_of_freedom_left=dof_left,
        excess_explained_share=1.0 - excess_left / excess,
        explains=excess_left <= max(CHANNEL_EXCESS_LEFT * excess, noise),
    )  # fmt: skip


def _pattern(tests: list[ChannelTest], pairs: tuple[PairMisfit, ...]) -> str:
    """The channel that explains the misfit best (``tests`` best first), else ``"dynamics"``
    or ``"scattered"`` (see :data:`DYNAMICS_PAIR_SHARE`)."""
    explaining = [t for t in tests if t.explains]
    if explaining:
        return explaining[0].channel
    significant = sum(p.significant for p in pairs)
    return "dynamics" if significant >= DYNAMICS_PAIR_SHARE * len(pairs) else "scattered"


def _band(
    data: WeightedData, per_point: np.ndarray, on: np.ndarray, dof: int
) -> tuple[float, float]:
    """The smallest contiguous band of ``data.omega`` whose excess (chi-square minus expected,
    ``dof / N`` per residual) on the pairs ``on`` is at least :data:`BAND_SHARE` of theirs."""
    expected = 2.0 * data.usable[on].sum(axis=0) * dof / data.size
    excess = per_point[on].sum(axis=0) - expected
    cumulative = np.concatenate([[0.0], np.cumsum(excess)])
    target = BAND_SHARE * cumulative[-1]
    if target <= 0.0:
        return float(data.omega[0]), float(data.omega[-1])
    best = (0, excess.size - 1)
    for start in np.flatnonzero(excess > 0):
        reached = np.flatnonzero(cumulative[start + 1 :] - cumulative[start] >= target)
        if reached.size and reached[0] < best[1] - best[0]:
            best = (int(start), int(start + reached[0]))
    return float(data.omega[best[0]]), float(data.omega[best[1]])


def _description(m: Misfit, significance: float) -> str:
    """One paragraph: where the misfit sits, what that points to, what to do."""
    low, high = m.band_rad_s
    band = f"it is largest between {low:.2g} and {high:.2g} rad/s"
    size = (
        f"The model leaves a chi-square of {m.chi_square:.0f} for {m.degrees_of_freedom} "
        f"degrees of freedom, where noise alone stays below {m.chi_square_limit:.0f} with "
        f"probability {1.0 - significance:.3g}"
    )
    side, _, name = m.pattern.partition(":")
    where = _where(m)
    text = f"{size}; {where}; {band}."
    if m.low_order is not None and m.proposal is not None:
        removed = m.low_order_excess_removed or 0.0
        text += (
            f" {_form_words(m.low_order)} on {name} removes {removed:.0%} of the excess; add "
            "the proposal (a custom_transfer on that channel) to the model and refit."
        )
    elif side == "dynamics":
        text += (
            " Try the catalog's effects that move the modes (changes_dynamics true in GET "
            "/v1/effects), or free more derivatives, and refit."
        )
    else:
        text += (
            " No sensor or actuator explains it: check those pairs' data (coherence, "
            "averaging), then look for an effect acting on those responses (POST /v1/diagnose)."
        )
    return text


def _where(m: Misfit) -> str:
    """Where the misfit sits, and what that is the mark of."""
    side, _, name = m.pattern.partition(":")
    split = [split_pair(p.pair) for p in m.pairs]
    if side == "output":
        inputs = [i for o, i in split if o == name]
        if len(inputs) > 1:
            return (
                f"the misfit sits in {name} alone, across both inputs: the mark of a sensor, "
                "not of the aircraft"
            )
        return (
            f"the misfit sits in {name} alone, on its only measured input, {inputs[0]}: the "
            "mark of a sensor, though with one input an aerodynamic effect that shows mostly in "
            f"this response looks the same (the other input's {name} response would tell)"
        )
    if side == "input":
        outputs = ", ".join(o for o, i in split if i == name)
        doubt = (
            " (with one input measured, a change of the modes that every response shares looks "
            "the same; the other input's responses would tell)"
            if len({i for _, i in split}) == 1
            else ""
        )
        return (
            f"the misfit sits alike in every response to {name} ({outputs}): the mark of the "
            f"actuator or of the input's measurement, not of the aircraft{doubt}"
        )
    if side == "dynamics":
        return (
            "the misfit is spread over the measured pairs, and no single sensor or actuator "
            "explains it: the mark of the aircraft's dynamics (a mode the model places wrong)"
        )
    top = sorted(m.pairs, key=lambda p: -p.excess_share)[:2]
    return "the misfit is neither on one channel nor on every pair; most of it is in " + (
        " and ".join(f"{p.pair} ({p.excess_share:.0%})" for p in top)
    )


def _form_words(c: ChannelCorrection) -> str:
    """The correction in words, with its parameters and units."""
    v = c.values
    if c.form == "lag":
        return (
            f"A first-order lag of {v['tau_s']:.3g} s (corner {1.0 / v['tau_s']:.3g} rad/s, "
            f"gain {v['k']:.3g})"
        )
    if c.form == "delay":
        return f"A pure delay of {v['tau_s']:.3g} s (gain {v['k']:.3g})"
    if c.form == "pole_zero":
        return (
            f"A first-order pole/zero pair (zero {v['zero_rad_s']:.3g} rad/s, pole "
            f"{v['pole_rad_s']:.3g} rad/s, gain {v['k']:.3g})"
        )
    return f"A gain of {v['k']:.3g}"

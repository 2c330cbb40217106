"""The lateral modes of a fitted model with their standard deviations, by the delta method.

Each mode quantity ``q(theta)`` -- the natural frequency ``omega_n = |s|`` (rad/s) and damping
ratio ``zeta = -Re(s) / |s|`` of an oscillatory mode (the Dutch roll; with unsteady effects the
root of ``det(s I - A(s)) = 0`` that :func:`~app.physics.modes.modes` follows), the time
constant ``T = -1 / Re(s)`` (s) of a real root (roll, spiral, directional) -- is linearised at
the estimate ``theta``:

    var q = J C J^T,    J_k = (q(theta + h_k e_k) - q(theta - h_k e_k)) / (2 h_k),

with ``C`` the fit's parameter covariance (:attr:`~app.identification.fit.FitResult.covariance`)
and the step ``h_k = STEP_SIGMA min(sigma_k, |theta_k|)``, small against both the parameter's
uncertainty (over which the linearisation is used) and its value. A step the parameter's bounds
refuse is taken on one side only. The linearisation is then checked at one sigma along each
principal axis of ``C`` (:func:`_nonlinearity`): where it fails, the answer says so.

Cost: ``4 P`` calls of :func:`~app.physics.modes.modes` for ``P`` free parameters, 0.5 ms each
on a rational model and 5 ms with the seed's unsteady effects (Navion): 16 ms for 11 free
derivatives, 0.22 s for 10 derivatives and the unsteady sidewash's 3 parameters.

References
----------
Casella, G. and Berger, R. L., *Statistical Inference*, 2nd ed., Duxbury, 2002, sec. 5.5.4
(the delta method). Morelli, E. A. and Klein, V., *Aircraft System Identification: Theory and
Practice*, 2nd ed., Sunflyte, 2016 (parameter covariance of an estimate and the accuracy of
quantities computed from it).
"""

import math
from dataclasses import dataclass

import numpy as np

from app.identification.fit import FitResult
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel
from app.physics.modes import Mode, modes

STEP_SIGMA = 1e-2
"""Central-difference step as a fraction of each parameter's standard deviation (or of its
value, when that is smaller: a parameter known to 1000 % moves by 1 % of itself): its
truncation error is about ``1e-4`` of the curvature over one sigma, and its round-off (roots
to ``1e-12`` of ``|s|``) some ``1e-8`` of the derivative for a parameter known to 1 %."""

UNDETERMINED_STEP = 1e-6
"""Step, relative to ``max(|theta_k|, 1)``, that tests whether a mode depends at all on a
parameter the data do not determine."""

DEPENDENCE = 1e-9
"""Relative change of a mode quantity over ``UNDETERMINED_STEP`` below which it is taken not to
depend on the parameter (the modes are exact to about ``1e-12``)."""

SIGN_CHANGE_SIGMA = 2.0
"""A real root within this many standard deviations of zero may be stable or divergent within
its uncertainty: its time constant ``-1/Re(s)`` runs through infinity there and gets no
standard deviation."""

LINEARITY_TOLERANCE = 0.2
"""Largest departure, in units of the delta method's sigma, of the one-sigma secant spread or
curvature shift of a mode quantity (:func:`_nonlinearity`) at which its sigma is taken as
meant; beyond it the answer notes that the sigma is only indicative. On the Navion's steady
fit (11 derivatives, coherence 0.9, 20 averages) they agree within 2 %."""

ONE_SIGMA_NOTE = "the standard deviation is only indicative"

QUANTITIES = {
    True: ("natural_frequency_rad_s", "damping_ratio"),
    False: ("time_constant_s",),
}
"""The quantities of an oscillatory mode (True) and of a real root (False)."""


@dataclass(frozen=True)
class ModeUncertainty:
    """One mode of the fitted model and the standard deviations of its quantities.

    Attributes
    ----------
    mode : the mode (:class:`~app.physics.modes.Mode`)
    natural_frequency_std_rad_s, damping_ratio_std : of an oscillatory mode, rad/s and
        dimensionless; None when the quantity does not apply or its derivative is not known
    time_constant_std_s : of a real root, s; None likewise
    std_note : why a standard deviation that applies is None, or why those given are only
        indicative (far from linear within one sigma); None when they are as meant
    """

    mode: Mode
    natural_frequency_std_rad_s: float | None
    damping_ratio_std: float | None
    time_constant_std_s: float | None
    std_note: str | None


def fitted_modes(result: FitResult) -> list[ModeUncertainty]:
    """The modes of a fit's model with the standard deviations its covariance gives them."""
    return mode_uncertainty(result.model, tuple(result.estimates), result.covariance)


def mode_uncertainty(
    model: LateralModel, names: tuple[str, ...], covariance: np.ndarray
) -> list[ModeUncertainty]:
    """The modes of ``model`` with standard deviations from the covariance of ``names``.

    Parameters
    ----------
    model : the model at the estimate
    names : its estimated parameters (names as in :meth:`LateralModel.parameter_values`)
    covariance : ``(P, P)`` covariance of those parameters, in their units; NaN in the rows
        and columns of parameters the data do not determine

    Returns
    -------
    One :class:`ModeUncertainty` per mode of :func:`~app.physics.modes.modes`, in its order.
    A standard deviation is None, with the reason, when its mode's root search did not
    converge, when the root is lost or changes kind within a step, when it depends on an
    undetermined parameter, or for a time constant whose root is within
    :data:`SIGN_CHANGE_SIGMA` sigma of zero. One that is only indicative (the check of
    :func:`_nonlinearity`) carries the note why.
    """
    nominal = modes(model)
    theta = np.array([model.parameter_values()[n] for n in names], dtype=float)
    std = np.sqrt(np.diag(covariance)) if len(names) else np.zeros(0)
    determined = np.isfinite(std)
    rows = [{q: np.zeros(len(names)) for q in QUANTITIES[_oscillatory(m)]} for m in nominal]
    lost: list[str | None] = [
        None if m.converged else f"the root search did not converge ({m.reason})" for m in nominal
    ]
    for k, name in enumerate(names):
        step = (
            STEP_SIGMA * min(std[k], abs(theta[k]) or std[k]) if determined[k] and std[k] > 0
            else UNDETERMINED_STEP * max(abs(theta[k]), 1.0)
        )  # fmt: skip
        slopes = _slopes(model, name, theta[k], step, nominal)
        for i, slope in enumerate(slopes):
            if isinstance(slope, str):
                lost[i] = lost[i] or slope
            elif determined[k]:
                for quantity, value in slope.items():
                    rows[i][quantity][k] = value
            elif _depends(slope, nominal[i], step):
                lost[i] = lost[i] or f"it depends on {name}, which the data do not determine"
    keep = np.flatnonzero(determined)
    block = covariance[np.ix_(keep, keep)]
    variances = [{q: float(j[keep] @ block @ j[keep]) for q, j in row.items()} for row in rows]
    notes = _nonlinearity(model, tuple(names[k] for k in keep), theta[keep], block, nominal,
                          variances)  # fmt: skip
    return [_with_std(mode, variances[i], lost[i], notes[i]) for i, mode in enumerate(nominal)]


def _nonlinearity(
    model: LateralModel,
    names: tuple[str, ...],
    theta: np.ndarray,
    covariance: np.ndarray,
    nominal: list[Mode],
    variances: list[dict[str, float]],
) -> list[str | None]:
    """Per mode, why its delta-method standard deviations are only indicative, else None.

    Along each principal axis ``a_j = sqrt(lambda_j) u_j`` of the covariance (``C = sum
    lambda_j u_j u_j^T``) a quantity takes ``q_j+-`` at ``theta +- a_j``. Were it linear
    within one sigma, the secant spread ``sqrt(sum ((q_j+ - q_j-) / 2)^2)`` would equal the
    delta method's sigma and the curvature shift ``sum ((q_j+ + q_j-) / 2 - q)`` (the
    second-order bias of the mean) would be 0; either off by more than
    :data:`LINEARITY_TOLERANCE` sigma makes the note. So does a one-sigma point outside a
    parameter's bounds or where the root changes kind.
    """
    notes: list[str | None] = [None] * len(nominal)
    if not names:
        return notes
    eigenvalues, vectors = np.linalg.eigh(covariance)
    axes = (vectors * np.sqrt(np.clip(eigenvalues, 0.0, None))).T
    spread = [{q: 0.0 for q in v} for v in variances]
    shift = [{q: 0.0 for q in v} for v in variances]
    for axis in axes:
        try:
            plus, minus = (
                _matched(modes(model.with_values(dict(zip(names, (theta + h).tolist(),
                                                          strict=True)))), nominal)
                for h in (axis, -axis)
            )  # fmt: skip
        except (PhysicsError, np.linalg.LinAlgError) as err:
            return [f"{ONE_SIGMA_NOTE}: a point one standard deviation from the estimate is "
                    f"outside the model's bounds ({err})"] * len(nominal)  # fmt: skip
        for i, (reference, above, below) in enumerate(zip(nominal, plus, minus, strict=True)):
            if above is None or below is None:
                notes[i] = notes[i] or (
                    f"{ONE_SIGMA_NOTE}: the {reference.name} root changes kind or is lost one "
                    "standard deviation from the estimate"
                )
                continue
            for q in spread[i]:
                spread[i][q] += ((getattr(above, q) - getattr(below, q)) / 2.0) ** 2
                shift[i][q] += (getattr(above, q) + getattr(below, q)) / 2.0 - getattr(reference, q)
    for i, variance in enumerate(variances):
        for q, v in variance.items():
            sigma = math.sqrt(max(v, 0.0))
            secant = math.sqrt(spread[i][q])
            if notes[i] is None and (
                abs(secant - sigma) > LINEARITY_TOLERANCE * sigma
                or abs(shift[i][q]) > LINEARITY_TOLERANCE * sigma
            ):
                notes[i] = (
                    f"{ONE_SIGMA_NOTE}: within one standard deviation {q} of the "
                    f"{nominal[i].name} is far from linear in the parameters (secant spread "
                    f"{secant:.3g} against {sigma:.3g}, curvature shift {shift[i][q]:.3g}); "
                    "the parameters it depends on are poorly determined"
                )
    return notes


def _slopes(
    model: LateralModel, name: str, value: float, step: float, nominal: list[Mode]
) -> list[dict[str, float] | str]:
    """Per mode, ``d q / d name`` of each quantity (a central difference, one-sided where the
    bounds refuse a side), or why it cannot be had."""
    sides: list[tuple[float, list[Mode | None]]] = []
    for h in (step, -step):
        try:
            found = modes(model.with_values({name: value + h}))
        except (PhysicsError, np.linalg.LinAlgError):  # a bound, or a model made invalid
            continue
        sides.append((h, _matched(found, nominal)))
    if not sides:
        return [f"the model is invalid on both sides of {name} = {value:.6g}"] * len(nominal)
    if len(sides) == 1:
        sides.append((0.0, list(nominal)))
    (h_plus, plus), (h_minus, minus) = sides
    slopes: list[dict[str, float] | str] = []
    for reference, above, below in zip(nominal, plus, minus, strict=True):
        if above is None or below is None:
            slopes.append(
                f"the {reference.name} root changes kind or is lost when {name} moves by {step:.3g}"
            )
            continue
        slopes.append({
            q: (getattr(above, q) - getattr(below, q)) / (h_plus - h_minus)
            for q in QUANTITIES[_oscillatory(reference)]
        })  # fmt: skip
    return slopes


def _matched(found: list[Mode], nominal: list[Mode]) -> list[Mode | None]:
    """For each nominal mode, the perturbed mode of the same name and kind (the same
    occurrence among modes of that name), or None when it is lost or not converged."""
    matched: list[Mode | None] = []
    for i, reference in enumerate(nominal):
        occurrence = sum(m.name == reference.name for m in nominal[:i])
        same = [m for m in found if m.name == reference.name]
        mode = same[occurrence] if occurrence < len(same) else None
        kind = _oscillatory(reference)
        ok = (
            mode is not None and mode.converged and _oscillatory(mode) == kind
            and all(getattr(mode, q) is not None for q in QUANTITIES[kind])
        )  # fmt: skip
        matched.append(mode if ok else None)
    return matched


def _oscillatory(mode: Mode) -> bool:
    return mode.natural_frequency_rad_s is not None


def _depends(slope: dict[str, float], mode: Mode, step: float) -> bool:
    """Whether the quantities of ``mode`` change by more than :data:`DEPENDENCE` over
    ``step``."""
    return any(
        abs(value * step) > DEPENDENCE * abs(getattr(mode, q) or 1.0) for q, value in slope.items()
    )


def _with_std(
    mode: Mode, variance: dict[str, float], reason: str | None, note: str | None
) -> ModeUncertainty:
    """The :class:`ModeUncertainty` of ``mode`` from its quantities' variances, with the reason
    a standard deviation is missing, else the note of :func:`_nonlinearity`."""

    def std(quantity: str) -> float | None:
        return None if reason is not None else math.sqrt(max(variance[quantity], 0.0))

    tau = mode.time_constant_s
    tau_std = None if tau is None else std("time_constant_s")
    if tau is not None and tau_std is not None:
        root_std = tau_std / tau**2  # d(-1/T)/dT = 1/T^2
        if abs(1.0 / tau) < SIGN_CHANGE_SIGMA * root_std:
            reason = (
                f"the {mode.name} root {-1.0 / tau:.3g} +- {root_std:.2g} 1/s lies within "
                f"{SIGN_CHANGE_SIGMA:g} standard deviations of 0: within its uncertainty the "
                "mode may be neutral or divergent, and its time constant -1/Re(s) runs through "
                "infinity, so it has no standard deviation"
            )
            tau_std = None
    oscillatory = _oscillatory(mode)
    return ModeUncertainty(
        mode=mode,
        natural_frequency_std_rad_s=std("natural_frequency_rad_s") if oscillatory else None,
        damping_ratio_std=std("damping_ratio") if oscillatory else None,
        time_constant_std_s=tau_std,
        std_note=reason or note,
    )

"""Low-order multiplicative corrections of one measured channel, fitted to what a fit left.

A sensor (or an actuator) that the model lacks multiplies every response of its output (or to
its input) by one transfer ``C(s)``. In the fit's residuals ``ln C`` is additive:

    r(phi) = (ln T_model + ln C(j omega; phi) - ln T_meas) / sigma

in magnitude (Np) and wrapped phase (rad), on the channel's pairs, with the weights of
:mod:`app.identification.residuals`. The fit's own parameters ``theta`` would move with ``C``
(they absorbed part of it): the correction is fitted to the residuals projected off the
columns of the fit's Jacobian ``J``, ``|(I - P_J) r(phi)|^2`` (the fit's parameters refitted
to first order), by scipy's ``least_squares``, alternated with Gauss-Newton steps of
``theta``, which bring both to their joint minimum. The family, each with a gain ``k > 0``:

    gain        k
    lag         k / (tau s + 1)
    delay       k exp(-s tau)
    pole_zero   k (s / z + 1) / (s / p + 1)

fitted in the logarithms of their parameters (all positive), and ranked by the Bayesian
information criterion ``BIC = chi^2 + m ln N`` (``m`` parameters, ``N`` residuals; with known
noise ``-2 ln L = chi^2`` up to a constant), which charges each added parameter ``ln N``.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from app.identification.residuals import WeightedData
from app.physics.effects.custom_transfer import CustomTransfer
from app.physics.errors import PhysicsError

LOG_BOUNDS = {
    "k": (math.log(0.01), math.log(100.0)),
    "tau_s": (math.log(1e-4), math.log(10.0)),
    "zero_rad_s": (math.log(1e-3), math.log(1e4)),
    "pole_rad_s": (math.log(1e-3), math.log(1e4)),
}
"""Bounds of the fitted logarithms: ``k`` within the 0.01 to 100 that ``custom_transfer``
accepts, time constants 0.1 ms to 10 s (its longest delay), corners 1e-3 to 1e4 rad/s."""

ALIASED_GAIN = 1e-6
"""When the fit's parameters can scale the channel's responses alone (an input's gain is the
scale of its control derivatives), the part of the gain's residual direction they leave is a
rounding error: below this fraction of its norm, ``k`` is held at 1 and not fitted."""


def _gain(s: np.ndarray, v: dict[str, float]) -> np.ndarray:
    return np.full(s.shape, math.log(v["k"]), dtype=complex)


def _lag(s: np.ndarray, v: dict[str, float]) -> np.ndarray:
    return np.asarray(math.log(v["k"]) - np.log(v["tau_s"] * s + 1.0))


def _delay(s: np.ndarray, v: dict[str, float]) -> np.ndarray:
    return np.asarray(math.log(v["k"]) - s * v["tau_s"])


def _pole_zero(s: np.ndarray, v: dict[str, float]) -> np.ndarray:
    return np.asarray(
        math.log(v["k"]) + np.log(s / v["zero_rad_s"] + 1.0) - np.log(s / v["pole_rad_s"] + 1.0)
    )


FORMS: dict[str, tuple[tuple[str, ...], Callable[[np.ndarray, dict[str, float]], np.ndarray]]] = {
    "gain": (("k",), _gain),
    "lag": (("k", "tau_s"), _lag),
    "delay": (("k", "tau_s"), _delay),
    "pole_zero": (("k", "zero_rad_s", "pole_rad_s"), _pole_zero),
}
"""Each form: its parameters and ``ln C(s)`` (the delay's phase is not wrapped: the residuals
wrap the total)."""


@dataclass(frozen=True)
class ChannelCorrection:
    """One fitted correction ``C(s)`` of a channel.

    Attributes
    ----------
    form : ``"gain"``, ``"lag"``, ``"delay"`` or ``"pole_zero"`` (see the module docstring)
    channel : ``"output:<name>"`` or ``"input:<name>"``
    values : parameter -> value: ``k`` (1), ``tau_s`` (s), ``zero_rad_s``, ``pole_rad_s``
    std : parameter -> standard error, same unit (from the Jacobian in the logarithms, the fit's
        parameters refitted to first order); None where undetermined
    chi_square_before : the fit's chi-square, before the correction
    chi_square_after : with the correction and the fit's parameters refitted (first order)
    bic : ``chi_square_after + m ln N``
    """

    form: str
    channel: str
    values: dict[str, float]
    std: dict[str, float | None]
    chi_square_before: float
    chi_square_after: float
    bic: float

    def effect_spec(self) -> dict[str, Any]:
        """The correction as a ``custom_transfer`` effect, shaped as a request's ``EffectSpec``
        (``{"name", "params", "settings"}``): add it to a model's ``effects`` as it is."""
        v = self.values
        numerator, denominator, delay_s = [1.0], [1.0], 0.0
        if self.form == "lag":
            denominator = [v["tau_s"], 1.0]
        elif self.form == "delay":
            delay_s = v["tau_s"]
        elif self.form == "pole_zero":
            numerator, denominator = [1.0 / v["zero_rad_s"], 1.0], [1.0 / v["pole_rad_s"], 1.0]
        settings = {"target": self.channel, "numerator": numerator,
                    "denominator": denominator, "delay_s": delay_s}  # fmt: skip
        CustomTransfer({"k": v["k"]}, **settings)  # the proposal must be valid as it stands
        return {"name": CustomTransfer.name, "params": {"k": v["k"]}, "settings": settings}


Linearization = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
"""The fit's parameters ``theta`` -> ``(ln T, J)``: the model's ``ln T`` on the data's pairs,
``(C, n)``, and the Jacobian of its data residuals, ``(N, P)``."""

REFIT_ITERATIONS = 3
"""Gauss-Newton steps of the fit's parameters alternating with the correction's fit: the
fit's parameters move little (they only give back what they absorbed). With a hidden 30 ms lag
on ``p`` (chi-square 15,574 before), three steps end within 0.01 of the chi-square of the exact
refit with the lag found (1,611.1), where the projection alone, one step, ends at 1,607 with a
time constant one standard error off."""


def fit_corrections(
    data: WeightedData,
    linearize: Linearization,
    theta: np.ndarray,
    on_channel: np.ndarray,
    channel: str,
    band_rad_s: tuple[float, float],
) -> list[ChannelCorrection]:
    """Every form of the family fitted to one channel, best (lowest BIC) first.

    Parameters
    ----------
    data : the measurement's weighted points
    linearize : the fitted model's response and Jacobian at parameters ``theta``
    theta : the fit's estimates, ``(P,)``
    on_channel : ``(C,)`` True for the pairs of the channel the correction multiplies
    channel : the channel's name, ``"output:p"`` or ``"input:delta_a"``
    band_rad_s : where the misfit sits, rad/s: the starting time constants and corners

    Notes
    -----
    For each form, :data:`REFIT_ITERATIONS` times: the correction is fitted to the residuals
    projected off the Jacobian at the current ``theta`` (the fit's parameters refitted to first
    order), then ``theta`` takes the Gauss-Newton step that projection stands for. The
    chi-square after is the exact one at the last ``theta``; standard errors are those of the
    last projected fit (the fit's parameters free).
    """
    log_T0, jacobian0 = linearize(theta)
    before = float(np.sum(data.residuals(log_T0) ** 2))
    held = {"k": 1.0} if _gain_is_aliased(data, on_channel, orthonormal_columns(jacobian0)) else {}
    corrections = []
    for form, (all_names, _) in FORMS.items():
        names = tuple(n for n in all_names if n not in held)
        if names:
            problem = _CorrectionProblem(data, form, names, held, on_channel)
            corrections.append(
                problem.solve(linearize, theta, (log_T0, jacobian0), channel, before, band_rad_s)
            )
    return sorted(corrections, key=lambda c: c.bic)


def orthonormal_columns(matrix: np.ndarray) -> np.ndarray:
    """Orthonormal basis ``(N, r)`` of the column space of ``matrix`` (``r``: its numerical
    rank, singular values above 1e-10 of the largest)."""
    u, singular, _ = np.linalg.svd(matrix, full_matrices=False)
    if not singular.size:  # no columns: an empty basis
        return u
    return u[:, singular > 1e-10 * singular[0]]


class _CorrectionProblem:
    """One form's fit: residuals of ``ln T + ln C`` on the channel, in logarithms of its
    parameters ``names`` (``held`` fixed)."""

    def __init__(
        self,
        data: WeightedData,
        form: str,
        names: tuple[str, ...],
        held: dict[str, float],
        on_channel: np.ndarray,
    ) -> None:
        self.data, self.form, self.names, self.held = data, form, names, held
        self.on_channel = on_channel
        self.bounds = tuple(np.array([LOG_BOUNDS[n] for n in names]).T)

    def values(self, logs: np.ndarray) -> dict[str, float]:
        """Every parameter's value at the logarithms ``logs``."""
        return self.held | dict(zip(self.names, np.exp(logs).tolist(), strict=True))

    def residuals(self, log_T: np.ndarray, logs: np.ndarray) -> np.ndarray:
        """The data residuals of ``ln T`` corrected on the channel."""
        log_C = FORMS[self.form][1](1j * self.data.omega, self.values(logs))
        return self.data.residuals(log_T + np.where(self.on_channel[:, None], log_C, 0.0))

    def solve(
        self,
        linearize: Linearization,
        theta: np.ndarray,
        start: tuple[np.ndarray, np.ndarray],
        channel: str,
        before: float,
        band_rad_s: tuple[float, float],
    ) -> ChannelCorrection:
        """The correction alternated with Gauss-Newton steps of ``theta`` (see
        :func:`fit_corrections`)."""
        log_T, jacobian = start
        starts = _starts(self.names, band_rad_s)
        for _ in range(REFIT_ITERATIONS):
            basis = orthonormal_columns(jacobian)

            def projected(
                logs: np.ndarray, log_T: np.ndarray = log_T, basis: np.ndarray = basis
            ) -> np.ndarray:
                r = self.residuals(log_T, logs)
                return np.asarray(r - basis @ (basis.T @ r))

            result = min(
                (least_squares(projected, np.clip(x, *self.bounds), bounds=self.bounds,
                               jac="3-point", method="trf") for x in starts),
                key=lambda result: result.cost,
            )  # fmt: skip
            starts = [result.x]
            step = np.linalg.lstsq(jacobian, self.residuals(log_T, result.x), rcond=1e-10)[0]
            moved = _step(linearize, theta, step)
            if moved is None:
                break
            theta, (log_T, jacobian) = moved
        after = float(np.sum(self.residuals(log_T, result.x) ** 2))
        return ChannelCorrection(
            form=self.form, channel=channel, values=self.values(result.x),
            std=self._std(result), chi_square_before=before, chi_square_after=after,
            bic=after + len(self.names) * math.log(self.data.size),
        )  # fmt: skip

    def _std(self, result: Any) -> dict[str, float | None]:
        """Standard errors from the projected fit's Jacobian (in logarithms); None for the
        held parameters and undetermined ones."""
        values = self.values(result.x)
        try:
            log_std = np.sqrt(np.diag(np.linalg.inv(result.jac.T @ result.jac)))
        except np.linalg.LinAlgError:
            log_std = np.full(len(self.names), np.nan)
        std: dict[str, float | None] = dict.fromkeys(self.held)
        for name, e in zip(self.names, log_std, strict=True):
            std[name] = float(values[name] * e) if math.isfinite(e) else None
        return std


STEP_HALVINGS = 4
"""Times a Gauss-Newton step of the fit's parameters is halved when it leaves the model without
a response on the grid (a mode put on a measured frequency, or a parameter out of its
bounds), before the alternation stops at the last parameters that have one."""


def _step(
    linearize: Linearization, theta: np.ndarray, step: np.ndarray
) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]] | None:
    """``theta - step`` (halved up to :data:`STEP_HALVINGS` times until the model has a response
    there) and its linearization; None when it has none at any of those."""
    for halvings in range(STEP_HALVINGS + 1):
        moved = theta - step / 2.0**halvings
        try:
            return moved, linearize(moved)
        except PhysicsError:
            continue
    return None


def _gain_is_aliased(data: WeightedData, on_channel: np.ndarray, basis: np.ndarray) -> bool:
    """Whether the fit's parameters can scale the channel's responses alone
    (:data:`ALIASED_GAIN`)."""
    ones = np.where(on_channel[:, None], 1.0 + 0.0j, 0.0)
    direction = data.residuals(ones) - data.residuals(np.zeros_like(ones))
    left = direction - basis @ (basis.T @ direction)
    return bool(np.linalg.norm(left) < ALIASED_GAIN * np.linalg.norm(direction))


def _starts(names: tuple[str, ...], band_rad_s: tuple[float, float]) -> list[np.ndarray]:
    """Starting logarithms (``k = 1``): time constants ``1 / omega`` at the band's ends and
    middle; for a pole/zero pair, a lead and a lag across the band."""
    low, high = band_rad_s
    middle = math.sqrt(low * high)
    if "tau_s" in names:
        corners = [[1.0 / w] for w in (low, middle, high)]
    elif "zero_rad_s" in names:
        corners = [[low, high], [high, low]]
    else:
        corners = [[]]
    gain = [1.0] if "k" in names else []
    return [np.log(gain + c) for c in corners]

"""A user-given rational term, with an optional delay, added to one derivative or multiplying
one measured channel (a sensor's output or an actuator's input)."""

from collections.abc import Mapping
from typing import Any

import numpy as np

from app.physics.aircraft import Aircraft, Value
from app.physics.channels import INPUTS, OUTPUTS
from app.physics.effects.base import ChannelFilter, Effect, Parameter
from app.physics.effects.settings import finite_number, finite_vector
from app.physics.errors import ParameterError
from app.physics.terms import DERIVATIVE_SLOTS, LateralTerms

MAX_DEGREE = 4
"""Highest denominator degree accepted."""

CHANNEL_TARGETS = (*(f"output:{o}" for o in OUTPUTS), *(f"input:{i}" for i in INPUTS))
"""The channel targets: ``"output:<beta|p|r|phi|ay>"`` (a sensor) and
``"input:<delta_a|delta_r>"`` (an actuator)."""

TARGETS = (*DERIVATIVE_SLOTS, *CHANNEL_TARGETS)
"""Every accepted ``target``: the derivative slots, then the channel targets."""

MAX_DELAY_S = 10.0
"""Longest delay accepted, s."""

AXIS_TOLERANCE = 1e-9
"""A root with ``|Re| <= AXIS_TOLERANCE * max(1, |root|)`` counts as on the imaginary axis."""


class CustomTransfer(Effect):
    """A rational transfer ``k N(s) / D(s) exp(-s delay)`` added to one derivative slot, or
    multiplying one measured output or input.

    For aerodynamics, sensors or actuators the catalog does not name: the user gives the term
    as data (never code) and a fit estimates its gain ``k``. The term is validated when the
    effect is made.

    Parameters
    ----------
    k : float
        Gain of the term, dimensionless (it scales the user's ``N / D``). Default 1: the term
        as given; bounds +-100.
    target : str (setting)
        Where the term acts. A derivative slot, to which it adds: one of ``Cy_beta, Cl_beta,
        Cn_beta, Cy_p, Cl_p, Cn_p, Cy_r, Cl_r, Cn_r, Cy_da, Cl_da, Cn_da, Cy_dr, Cl_dr,
        Cn_dr``; the term then has that derivative's unit (per rad; per ``p b / 2V`` or
        ``r b / 2V`` for the rate derivatives). Or a channel, which it multiplies
        (dimensionless): ``"output:<beta|p|r|phi|ay>"``, the measured output's sensor (every
        response of that output), or ``"input:<delta_a|delta_r>"``, the actuator (every
        response to that input).
    numerator, denominator : list of float (settings)
        Coefficients of ``N`` and ``D``, highest power first, ``s`` in rad/s. ``D`` has a
        non-zero leading coefficient and degree 1 to 4 on a derivative, 0 to 4 on a channel
        (degree 0: a pure gain, or a pure delay with ``delay_s``); ``N`` is non-zero and of
        degree at most that of ``D`` (a proper term).
    delay_s : float (setting, optional)
        Delay of the term, s, 0 to 10; default 0. A non-zero delay makes the model
        non-rational.
    stable : bool (setting, optional)
        Default True: every root of ``D`` must lie in the open left half-plane. When False,
        unstable roots are allowed, roots on the imaginary axis never are (the term would be
        infinite at a real frequency).

    Notes
    -----
    On a derivative: ``C_target(s) -> C_target(s) + k N(s) / D(s) exp(-s delay_s)``. On a
    channel: ``y_o -> k N(s) / D(s) exp(-s delay_s) y_o`` for ``"output:o"`` (every input),
    ``T_(., i) -> k N(s) / D(s) exp(-s delay_s) T_(., i)`` for ``"input:i"`` (every output).
    A term on a control slot (``*_da``, ``*_dr``) or on a channel acts outside the airframe's
    motion and moves no mode (``changes_dynamics`` is False).

    References
    ----------
    .. [1] Seed: "Model for Unsteadiness in Lateral Dynamics for Use in Parameter
       Estimation", J. Aircraft synoptic C80-122, eqs. 11-14 (derivatives that depend on
       frequency).
    .. [2] V. Klein and E. A. Morelli, *Aircraft System Identification: Theory and
       Practice*, AIAA, 2006 (sensor and actuator dynamics in the measured responses).
    """

    name = "custom_transfer"
    description = (
        "User-given term k N(s)/D(s) exp(-s delay) added to a derivative or multiplying a channel."
    )
    parameters = (Parameter("k", "1", 1.0, -100.0, 100.0, "Gain of the user's term"),)

    required_settings = ("target", "numerator", "denominator")
    optional_settings = ("delay_s", "stable")

    def configure(self, settings: Mapping[str, Any]) -> None:
        self.target = _target(settings["target"])
        on_channel = self.target in CHANNEL_TARGETS
        self.denominator = _denominator(
            settings["denominator"], settings.get("stable", True), min_degree=0 if on_channel else 1
        )
        self.numerator = _numerator(settings["numerator"], degree=self.denominator.size - 1)
        self.delay_s = finite_number(
            settings.get("delay_s", 0.0), field=f"{self.name}.delay_s", lower=0.0,
            upper=MAX_DELAY_S, unit="s",
        )  # fmt: skip
        # What the effect does to the model follows from its settings, so these are set per
        # instance (the base declares them per class).
        self.rational = self.delay_s == 0.0
        self.changes_dynamics = not (on_channel or self.target.endswith(("_da", "_dr")))

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        s = terms.s
        ratio = np.polyval(self.numerator, s) / np.polyval(self.denominator, s)
        term = values["k"] * ratio * np.exp(-s * self.delay_s)
        side, _, channel = self.target.partition(":")
        if side == "output":
            i = OUTPUTS.index(channel)
            terms.output_filter[i] = terms.output_filter[i] * term
        elif side == "input":
            j = INPUTS.index(channel)
            terms.input_filter[j] = terms.input_filter[j] * term
        else:
            terms.add(self.target, term)

    def channel_filters(self) -> tuple[ChannelFilter, ...]:
        if self.target not in CHANNEL_TARGETS:
            return ()
        numerator = tuple(float(c) * self.values["k"] for c in self.numerator)
        return (ChannelFilter(self.target, numerator, tuple(map(float, self.denominator)),
                              self.delay_s),)  # fmt: skip


def _target(value: Any) -> str:
    if value not in TARGETS:
        raise ParameterError(
            f"custom_transfer.target={value!r} must be a derivative slot, one of "
            f"{list(DERIVATIVE_SLOTS)}, or a channel, one of {list(CHANNEL_TARGETS)}",
            field="custom_transfer.target",
        )
    return str(value)


def _denominator(value: Any, stable: Any, *, min_degree: int) -> np.ndarray:
    field = "custom_transfer.denominator"
    den = finite_vector(value, field=field, min_length=min_degree + 1, max_length=MAX_DEGREE + 1)
    if den[0] == 0.0:
        raise ParameterError(f"{field} must have a non-zero leading coefficient", field=field)
    if not isinstance(stable, bool):
        raise ParameterError(
            f"custom_transfer.stable must be true or false, got {stable!r}",
            field="custom_transfer.stable",
        )
    roots = np.roots(den)
    on_axis = np.abs(roots.real) <= AXIS_TOLERANCE * np.maximum(1.0, np.abs(roots))
    if np.any(on_axis):
        raise ParameterError(
            f"{field} has a root on the imaginary axis ({roots[on_axis][0]:.6g} rad/s): the "
            "term would be infinite at a real frequency",
            field=field,
        )
    if stable and np.any(roots.real > 0.0):
        raise ParameterError(
            f"{field} has a root in the right half-plane ({roots[roots.real > 0][0]:.6g} "
            "rad/s) while custom_transfer.stable is true",
            field=field,
        )
    return den


def _numerator(value: Any, *, degree: int) -> np.ndarray:
    field = "custom_transfer.numerator"
    num = np.trim_zeros(
        finite_vector(value, field=field, min_length=1, max_length=MAX_DEGREE + 1), "f"
    )
    if num.size == 0:
        raise ParameterError(f"{field} must have a non-zero coefficient", field=field)
    if num.size - 1 > degree:
        raise ParameterError(
            f"{field} has degree {num.size - 1} above the denominator's {degree}: the term "
            "must be proper",
            field=field,
        )
    return num

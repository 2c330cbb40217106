"""A tabulated indicial response replacing the seed's sidewash or tail side-force function."""

from collections.abc import Mapping
from typing import Any

import numpy as np

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import Effect, Parameter
from app.physics.effects.settings import choice, finite_vector
from app.physics.errors import ParameterError
from app.physics.terms import LateralTerms

MIN_SAMPLES = 4
MAX_SAMPLES = 20_000
CHUNK_ELEMENTS = 2**20
"""Frequencies x segments evaluated at once: bounds the transform's temporary memory."""


def step_transform(s: np.ndarray, time_s: np.ndarray, value: np.ndarray) -> np.ndarray:
    """``s L[f](s)`` of the piecewise-linear function through the samples, last value held.

    Parameters
    ----------
    s : Laplace variable, rad/s (complex, any shape)
    time_s : strictly increasing sample times, s (``>= 0``)
    value : samples of the indicial response ``f`` (any unit)

    Returns
    -------
    The transfer from the input to the response (unit of ``value`` per unit input), shaped
    like ``s``.

    Notes
    -----
    ``f`` is ``value[0]`` on ``[0, t_0]``, linear between samples and ``value[-1]`` after the
    last. Then ``s L[f](s) = f(0) + L[f'](s)`` and ``f'`` is the slope ``m_k`` on each segment,
    so, exactly, ``s L[f](s) = f_0 + sum_k m_k (exp(-s t_k) - exp(-s t_{k+1})) / s
    = f_0 + sum_k (f_{k+1} - f_k) exp(-s t_k) phi(s (t_{k+1} - t_k))`` with
    ``phi(z) = (1 - exp(-z)) / z`` (``phi(0) = 1``), evaluated through ``expm1`` so that small
    ``|s|`` loses no digits. It tends to ``f`` at the last sample as ``s -> 0``.
    """
    s = np.asarray(s, dtype=complex)
    flat = s.reshape(-1, 1)
    start, step, rise = time_s[:-1], np.diff(time_s), np.diff(value)
    total = np.full(flat.shape[0], value[0], dtype=complex)
    chunk = max(1, CHUNK_ELEMENTS // max(flat.shape[0], 1))
    for first in range(0, step.size, chunk):
        k = slice(first, first + chunk)
        total += (rise[k] * np.exp(-flat * start[k]) * _phi(flat * step[k])).sum(axis=1)
    return total.reshape(s.shape)


SETTLED_TOLERANCE = 1e-9
"""Relative to the table's largest ``|value|``: the samples that stay this close to the last
value, to the end of the table, are its settled tail (:func:`settled_table`).

Nine significant figures: far finer than any measured or computed indicial response (wind
tunnel and CFD give three to five), so nothing physical is taken for settled, and far coarser
than the round-off of the values (1.1e-16 of a double, some 1e-14 after the arithmetic that
made them), so round-off always is. A tail still moving by more (a solver's residual, a slow
approach such as the ``1 / t`` wake term of seed eq. 1) is kept, and
:func:`transform_error_bound` says whether the root found with it can be trusted."""


def settled_table(
    time_s: np.ndarray, value: np.ndarray, tolerance: float = SETTLED_TOLERANCE
) -> tuple[np.ndarray, np.ndarray]:
    """The table with its settled tail replaced by its last value, for the search of roots.

    Returns the samples up to the first of the settled tail (the samples within ``tolerance``
    times the largest ``|value|`` of the last value, to the end), that one set to the last
    value; at least ``MIN_SAMPLES`` samples (the later ones, if needed, also at the last value).

    Notes
    -----
    On the frequency axis the table defines its transform well: ``exp(-s t)`` has modulus 1,
    and the tail changes the transform by no more than the tail's own variation. A mode is a
    root off the axis, at ``Re s = sigma < 0`` when damped, where :func:`step_transform`
    weighs the rise at time ``t`` by ``exp(|sigma| t)``: a rise of one unit in the last place
    of ``-2.08`` at 200 s weighs 4e-16 exp(0.56 x 200) = 2e33 at the Navion's Dutch roll.
    Such rises are round-off, not aerodynamics, and the continuation they make is meaningless;
    replaced by the value the tail has settled to, they contribute nothing, as the
    aerodynamics after the response has settled does. The interpolant changes by at most
    ``tolerance`` of the table's scale, and only after it has settled to that.
    """
    scale = float(np.max(np.abs(value)))
    outside = np.flatnonzero(np.abs(value - value[-1]) > tolerance * scale)
    first = int(outside[-1]) + 1 if outside.size else 0
    stop = min(max(first + 1, MIN_SAMPLES), value.size)
    t, f = time_s[:stop].copy(), value[:stop].copy()
    f[first:] = value[-1]
    return t, f


def transform_error_bound(
    s: np.ndarray, time_s: np.ndarray, value: np.ndarray, tolerance: float = SETTLED_TOLERANCE
) -> np.ndarray:
    """The largest change of :func:`step_transform` at ``s`` when each sample moves by up to
    ``tolerance`` times the table's largest ``|value|`` (its stated precision).

    Notes
    -----
    ``s L[f](s) = sum_k f_k c_k`` with ``c_0 = 1 - w_0``, ``c_k = w_(k-1) - w_k`` and
    ``c_(n-1) = w_(n-2)``, ``w_k = exp(-s t_k) phi(s (t_(k+1) - t_k))``; the bound is
    ``tolerance max|f| sum_k |c_k|``. On the frequency axis it is of the order of ``tolerance``
    (times ``omega`` times the table's length at most); off it, at ``Re s < 0``, it grows as
    ``exp(|Re s| t_end)``. Infinite where that overflows.
    """
    s = np.asarray(s, dtype=complex)
    flat = s.reshape(-1, 1)
    with np.errstate(over="ignore", invalid="ignore"):
        w = np.exp(-flat * time_s[:-1]) * _phi(flat * np.diff(time_s))
        c = np.concatenate([1.0 - w[:, :1], w[:, :-1] - w[:, 1:], w[:, -1:]], axis=1)
        total = np.abs(c).sum(axis=1)
    total = np.where(np.isnan(total), np.inf, total)
    return (tolerance * float(np.max(np.abs(value))) * total).reshape(s.shape)


def _phi(z: np.ndarray) -> np.ndarray:
    """``(1 - exp(-z)) / z``, 1 at ``z = 0``."""
    safe = np.where(z == 0, 1.0, z)
    return np.where(z == 0, 1.0, -np.expm1(-safe) / safe)


class TabulatedIndicial(Effect):
    """A user's indicial response (e.g. from CFD or a wind tunnel) for one tail term.

    It replaces the seed's analytic indicial sidewash (eq. 1) or tail side-force build-up
    (eq. 2) with samples, and so conflicts with ``unsteady_sidewash`` or
    ``unsteady_tail_sideforce`` respectively. Through Duhamel's integral (seed eqs. 3-4) the
    frequency-domain term is ``s`` times the Laplace transform of the indicial function,
    computed numerically (:func:`step_transform`).

    Parameters
    ----------
    k : float
        Scale of the tabulated response, dimensionless. Default 1 (the table as given);
        bounds 0 to 5.
    replaces_term : {"sidewash", "tail_sideforce"} (setting)
        The term the table replaces.
    time_s : list of float (setting)
        Sample times, s: at least 4, strictly increasing, the first ``>= 0``.
    value : list of float (setting)
        The indicial response at ``time_s``: for ``"sidewash"`` the sidewash per unit step in
        sideslip, rad/rad (seed eq. 1, ``dsigma(t)``); for ``"tail_sideforce"`` the tail
        side-force coefficient per unit step in its angle of attack, per rad (seed eq. 2,
        ``dCy_v(t)``). The table includes the steady value (its last sample, held after it),
        so the aircraft's ``dsigma_dbeta`` or ``Cy_beta_v`` no longer enters the model.

    Notes
    -----
    ``sigma / beta = k s L[dsigma](s)`` or ``(Cy)_v / alpha_v = k s L[dCy_v](s)``, with the
    samples joined linearly (exact transform of that interpolant, see
    :func:`step_transform`). Sample densely where the response varies fast: the error of the
    interpolant falls as the square of the sample spacing.

    References
    ----------
    .. [1] Seed: "Model for Unsteadiness in Lateral Dynamics for Use in Parameter
       Estimation", J. Aircraft synoptic C80-122, eqs. 1-4 and 14, and Fig. 1 (a tabulated,
       linearly interpolated indicial sidewash).
    .. [2] R. T. Jones, "Operational Treatment of the Nonuniform-Lift Theory in Airplane
       Dynamics", NACA Report 667, 1938.
    """

    name = "tabulated_indicial"
    description = "User-tabulated indicial sidewash or tail side force, transformed numerically."
    parameters = (
        Parameter("k", "1", 1.0, 0.0, 5.0, "Scale of the tabulated response", (True, False)),
    )
    rational = False

    required_settings = ("replaces_term", "time_s", "value")

    tail_fields = ()

    def configure(self, settings: Mapping[str, Any]) -> None:
        term = choice(
            settings["replaces_term"], field=f"{self.name}.replaces_term",
            options=("sidewash", "tail_sideforce"),
        )  # fmt: skip
        # The replaced term is data of the instance; LateralModel reads it per instance to
        # reject a second effect replacing the same term.
        self.replaces = term
        self.time_s, self.value = _samples(settings["time_s"], settings["value"])
        self._last: tuple[np.ndarray, np.ndarray] | None = None

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        response = values["k"] * self._transform(np.asarray(terms.s))
        steady = values["k"] * self.value[-1]  # the transform's limit as s -> 0
        if self.replaces == "sidewash":
            terms.sidewash, terms.steady_sidewash = response, steady
        else:
            terms.tail_sideforce, terms.steady_tail_sideforce = response, steady

    def _transform(self, s: np.ndarray) -> np.ndarray:
        """:func:`step_transform` of the table, reusing the last result at the same ``s``.

        The transform does not depend on the parameter ``k``, and a fit evaluates the model
        again and again on one frequency grid.
        """
        last = self._last
        if last is not None and last[0].shape == s.shape and np.array_equal(last[0], s):
            return last[1]
        transform = step_transform(s, self.time_s, self.value)
        self._last = (s.copy(), transform)
        return transform


def _samples(time_s: Any, value: Any) -> tuple[np.ndarray, np.ndarray]:
    """Validated sample times and values."""
    name = TabulatedIndicial.name
    t = finite_vector(
        time_s, field=f"{name}.time_s", min_length=MIN_SAMPLES, max_length=MAX_SAMPLES
    )
    if t[0] < 0.0 or np.any(np.diff(t) <= 0.0):
        raise ParameterError(
            f"{name}.time_s must be strictly increasing from a time >= 0 s",
            field=f"{name}.time_s",
        )
    f = finite_vector(value, field=f"{name}.value", min_length=t.size, max_length=t.size)
    return t, f

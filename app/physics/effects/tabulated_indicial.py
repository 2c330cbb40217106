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
    parameters = (Parameter("k", "1", 1.0, 0.0, 5.0, "Scale of the tabulated response"),)
    rational = False

    required_settings = ("replaces_term", "time_s", "value")

    needs_seed_tail = True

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
        if self.replaces == "sidewash":
            terms.sidewash = response
        else:
            terms.tail_sideforce = response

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

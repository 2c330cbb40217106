"""Derivatives of a model's log frequency response with respect to its parameters, from complex
parameter values, in one batched evaluation.

Why not the plain complex step
------------------------------
The complex step ``f'(theta) = Im f(theta + i h) / h`` (h = 1e-30) is exact only for a function
that is real for real ``theta`` and computed in real arithmetic. A frequency response is
complex: ``T(j omega; theta + i h)`` has real and imaginary parts of order one, and the step's
contribution, ``h T'`` of relative size 1e-30, is lost in rounding the moment the response is
stored. Combining ``T(j omega)`` with ``T(-j omega) = conj T(j omega)`` (real coefficients) into
real functions such as ``(ln T(j omega) + ln T(-j omega)) / 2 = ln|T|`` does not bring it back:
the sum cancels two numbers of order one and leaves rounding error. (An exact step would need a
second, independent imaginary unit: bicomplex arithmetic, which the numpy model cannot run.)

What is done instead
--------------------
``T`` is holomorphic in each parameter (every term of the model is an analytic expression in
the parameters: rational functions, exponentials, the seed's ``Ei`` term is linear in ``F``...).
Cauchy's integral formula, discretised by the trapezoidal rule on a circle of radius ``r``
around ``theta_k`` (Lyness and Moler [1]_), gives

    dT/dtheta_k = 1 / (N r) sum_q T(theta_k + r w^q) w^-q,   w = exp(2 pi j / N),

with an error ``sum_m T^(1 + mN) r^(mN) / (1 + mN)!``, of relative size ``(r / rho)^N`` for
``rho`` the distance from ``theta_k`` to the nearest singularity (a value of ``theta_k`` that
would put a pole on the frequency), and a rounding error ``~ eps rho / r``. With ``N = 8`` and
``r = max(1e-3 |theta_k|, 1e-4)``, ``r / rho`` stays below about 0.02 for the Navion even with a
Dutch-roll damping ratio of 0.05, so both errors are below 1e-12 relative: exact for every
purpose of the fit (tests check it against an exact Moebius-fit derivative and against central
differences). ``d ln T = T' / T`` then holds ``d ln|T|`` in its real part and ``d arg T`` in its
imaginary part, without any branch of the logarithm.

The aircraft derivatives need no contour: each enters one column of ``s I - A`` (or only
``B``), so ``T`` is a Moebius function of it and two real evaluations give its derivative
exactly (:func:`log_response_derivatives`, Notes).

All the parameter sets go through one call of
:meth:`~app.physics.model.LateralModel.response`: each parameter's value is an array of shape
``(R, 1)``, which broadcasts against the frequency axis. Effects must therefore be analytic in
their parameters (no ``abs``, ``real`` or branch tests on them).

References
----------
.. [1] J. N. Lyness and C. B. Moler, "Numerical differentiation of analytic functions", SIAM
   J. Numer. Anal. 4 (1967) 202-210.
"""

from collections.abc import Collection, Mapping, Sequence

import numpy as np

from app.physics.model import LateralModel

CONTOUR_POINTS = 8
"""``N``: points on the circle around each parameter value."""

RELATIVE_RADIUS = 1e-3
"""Radius of the circle relative to ``|theta_k|`` ..."""

ABSOLUTE_RADIUS = 1e-4
"""... and its floor, in the parameter's unit, for parameters at or near zero."""

MOEBIUS_STEP = 1e-2
"""Step of the two-point exact derivative, relative to ``|theta_k|`` (floor ABSOLUTE_RADIUS):
exact for any step; a small one keeps ``u`` and ``v`` well away from cancellation."""

BATCH_ELEMENTS = 2**17
"""Parameter sets x frequencies evaluated in one call: bounds the model's temporary arrays
(a few MB each) for long grids; frequencies are taken in chunks."""


def log_response(
    model: LateralModel, omega: np.ndarray, values: Mapping[str, float], pairs: np.ndarray
) -> np.ndarray:
    """``ln T`` at ``s = j omega`` with some parameters set to ``values``: shape ``(C, n)``.

    Real part ``ln|T|`` (Np), imaginary part the phase (rad, principal branch); ``pairs``
    indexes :data:`~app.physics.channels.PAIRS` (the measured input/output pairs).
    """
    return np.asarray(
        np.log(_pairs(model.response(1j * np.asarray(omega, dtype=float), values), pairs))
    )


def _pairs(response: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """The ``(outputs, inputs, ...)`` response flattened to ``PAIRS`` and indexed by ``pairs``."""
    return np.asarray(response.reshape(-1, *response.shape[2:])[pairs])


def log_response_derivatives(
    model: LateralModel,
    omega: np.ndarray,
    names: Sequence[str],
    theta: np.ndarray,
    pairs: np.ndarray,
    *,
    one_column: Collection[str] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """``ln T`` and its derivatives with respect to the parameters ``names`` at ``theta``.

    Parameters
    ----------
    model : the model; parameters not in ``names`` keep its values
    omega : frequencies, rad/s, shape ``(n,)``
    names : parameter names (as in :meth:`LateralModel.parameter_values`), ``P`` of them
    theta : their values, shape ``(P,)``, in each parameter's unit
    pairs : indices into :data:`~app.physics.channels.PAIRS` of the responses wanted, ``(C,)``
    one_column : parameters that enter only one column of ``s I - A(s)`` or only ``B(s)``,
        differentiated exactly from two evaluations (see Notes); the others by the contour.
        Default: the aircraft's derivatives

    Returns
    -------
    log_T : ``ln T`` at ``theta``, shape ``(C, n)`` (see :func:`log_response`)
    derivatives : ``d ln T / d theta_k``, shape ``(P, C, n)``: real part ``d ln|T|`` (Np per
        unit of ``theta_k``), imaginary part ``d arg T`` (rad per unit)

    Notes
    -----
    Each aircraft derivative enters one column of ``s I - A(s)`` (the motion variable it
    multiplies, seed eqs. 11-13, primed by ``Ixz`` or not) or only ``B`` (``Cl_da``,
    ``Cn_da``). By the Sherman-Morrison formula every ``T`` is then a Moebius function
    ``T(theta + t) = T0 + k t / (1 + m t)``, and from ``u = T(theta + d) - T0`` and
    ``v = T0 - T(theta - d)``, ``1/u + 1/v = 2 / (k d)``: ``T' = k = 2 u v / (d (u + v))``
    exactly, for any step ``d``. Two evaluations per parameter instead of the contour's eight.
    Every effect of the catalog keeps this structure (a test checks each against the contour).
    """
    omega = np.asarray(omega, dtype=float)
    theta = np.asarray(theta, dtype=float)
    if not len(names):  # no parameters: ln T, and an empty (0, C, n) stack of derivatives
        log_T = log_response(model, omega, {}, pairs)
        return log_T, np.zeros((0, *log_T.shape), dtype=complex)
    if one_column is None:
        one_column = model.aircraft.derivative_names
    offsets = [
        _offsets(name in one_column, value) for name, value in zip(names, theta, strict=True)
    ]
    # Row 0 of the batch is theta itself; then, per parameter k, theta with theta_k moved by
    # each of its offsets.
    rows = [np.zeros(theta.size, dtype=complex)]
    for k, steps in enumerate(offsets):
        rows += [np.eye(theta.size)[k] * step for step in steps]
    batch = theta + np.array(rows)
    T = _evaluate(model, omega, names, batch, pairs)
    T0, first = T[:, 0], 1
    derivatives = []
    for steps in offsets:
        derivatives.append(_derivative(T[:, first : first + steps.size], T0, steps))
        first += steps.size
    return np.log(T0), np.stack(derivatives) / T0


def _offsets(one_column: bool, value: float) -> np.ndarray:
    """The offsets of one parameter: ``+-d`` (Moebius) or ``r w^q`` (contour)."""
    if one_column:
        step = max(MOEBIUS_STEP * abs(value), ABSOLUTE_RADIUS)
        return np.array([step, -step], dtype=complex)
    radius = max(RELATIVE_RADIUS * abs(value), ABSOLUTE_RADIUS)
    return radius * np.exp(2j * np.pi * np.arange(CONTOUR_POINTS) / CONTOUR_POINTS)


def _derivative(T: np.ndarray, T0: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """``dT / dtheta_k`` (shape ``(C, n)``) from ``T`` at ``theta_k + steps`` (``(C, q, n)``)."""
    if steps.size == 2:  # Moebius: T at theta_k + d and theta_k - d
        d = steps[0].real
        u, v = T[:, 0] - T0, T0 - T[:, 1]
        total = u + v
        safe = np.where(total == 0, 1.0, total)
        return np.where(total == 0, 0.0, 2.0 * u * v / (d * safe))
    radius = abs(steps[0])
    return np.asarray(np.einsum("cqn,q->cn", T, (steps / radius).conj()) / (steps.size * radius))


def _evaluate(
    model: LateralModel,
    omega: np.ndarray,
    names: Sequence[str],
    batch: np.ndarray,
    pairs: np.ndarray,
) -> np.ndarray:
    """``T`` for every row of ``batch`` (parameter sets, ``(R, P)``): shape ``(C, R, n)``, in
    chunks of frequencies of at most :data:`BATCH_ELEMENTS` elements."""
    values = {name: batch[:, k : k + 1] for k, name in enumerate(names)}
    chunk = max(1, BATCH_ELEMENTS // batch.shape[0])
    return np.concatenate(
        [
            _pairs(model.response(1j * omega[i : i + chunk], values), pairs)
            for i in range(0, omega.size, chunk)
        ],
        axis=-1,
    )

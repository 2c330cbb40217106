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

All ``N P`` complex parameter sets go through one call of
:meth:`~app.physics.model.LateralModel.response`: each parameter's value is an array of shape
``(N P, 1)``, which broadcasts against the frequency axis. Effects must therefore be analytic in
their parameters (no ``abs``, ``real`` or branch tests on them).

References
----------
.. [1] J. N. Lyness and C. B. Moler, "Numerical differentiation of analytic functions", SIAM
   J. Numer. Anal. 4 (1967) 202-210.
"""

from collections.abc import Mapping, Sequence

import numpy as np

from app.physics.model import LateralModel

CONTOUR_POINTS = 8
"""``N``: points on the circle around each parameter value."""

RELATIVE_RADIUS = 1e-3
"""Radius of the circle relative to ``|theta_k|`` ..."""

ABSOLUTE_RADIUS = 1e-4
"""... and its floor, in the parameter's unit, for parameters at or near zero."""

BATCH_ELEMENTS = 2**17
"""Parameter sets x frequencies evaluated in one call: bounds the model's temporary arrays
(a few MB each) for long grids; frequencies are taken in chunks."""


def log_response(model: LateralModel, omega: np.ndarray, values: Mapping[str, float]) -> np.ndarray:
    """``ln T`` at ``s = j omega`` with some parameters set to ``values``: shape ``(4, n)``.

    Real part ``ln|T|`` (Np), imaginary part the phase (rad, principal branch); channels
    ``beta, p, r, phi``.
    """
    return np.log(model.response(1j * np.asarray(omega, dtype=float), values))


def log_response_derivatives(
    model: LateralModel, omega: np.ndarray, names: Sequence[str], theta: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``ln T`` and its derivatives with respect to the parameters ``names`` at ``theta``.

    Parameters
    ----------
    model : the model; parameters not in ``names`` keep its values
    omega : frequencies, rad/s, shape ``(n,)``
    names : parameter names (as in :meth:`LateralModel.parameter_values`), ``P`` of them
    theta : their values, shape ``(P,)``, in each parameter's unit

    Returns
    -------
    log_T : ``ln T`` at ``theta``, shape ``(4, n)`` (see :func:`log_response`)
    derivatives : ``d ln T / d theta_k``, shape ``(P, 4, n)``: real part ``d ln|T|`` (Np per
        unit of ``theta_k``), imaginary part ``d arg T`` (rad per unit)
    """
    omega = np.asarray(omega, dtype=float)
    theta = np.asarray(theta, dtype=float)
    P, N = theta.size, CONTOUR_POINTS
    radius = np.maximum(RELATIVE_RADIUS * np.abs(theta), ABSOLUTE_RADIUS)
    circle = np.exp(2j * np.pi * np.arange(N) / N)
    # Row (k, q) of the batch: theta with theta_k moved to theta_k + radius_k circle_q.
    batch = theta + np.eye(P)[:, None, :] * (radius[:, None, None] * circle[None, :, None])
    batch = batch.reshape(P * N, P)
    values = {name: batch[:, k : k + 1] for k, name in enumerate(names)}
    chunk = max(1, BATCH_ELEMENTS // (P * N))
    dT = np.concatenate(
        [
            _contour_sum(model, omega[i : i + chunk], values, circle) / (N * radius[:, None, None])
            for i in range(0, omega.size, chunk)
        ],
        axis=-1,
    )
    T0 = model.response(1j * omega, dict(zip(names, theta, strict=True)))
    return np.log(T0), dT / T0


def _contour_sum(
    model: LateralModel, omega: np.ndarray, values: Mapping[str, np.ndarray], circle: np.ndarray
) -> np.ndarray:
    """``sum_q T(theta_k + r_k w^q) w^-q`` for each parameter ``k``: shape ``(P, 4, n)``."""
    P = next(iter(values.values())).shape[0] // circle.size
    T = model.response(1j * omega, values).reshape(4, P, circle.size, omega.size)
    return np.einsum("cpqn,q->pcn", T, circle.conj())

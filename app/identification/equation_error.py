"""A start for the output-error fit by equation error (SIDPAC's ``oe`` starts from ``lesq``).

Output error is a non-convex cost in the parameters: from a start 20 % off, on a closed-loop
record whose roll derivatives are nearly collinear, the minimiser can wander down a flat valley
to an absurd point (``Cl_da`` of the wrong sign) and spend its iterations there. Equation error
instead fits the state equations ``x' = A(theta) x + B(theta) u`` to the measured states
``x = (beta, p, r, phi)`` (rad, rad/s, rad/s, rad) and inputs ``u`` (rad): a cost quadratic in
the steady derivatives, whose minimum does not depend on the start, and close to the
output-error one when the states are measured well.

The measured states and inputs are low-passed by the same zero-phase filter (forward and
backward Butterworth, :data:`FILTER_ORDER`) and the states differentiated by central
differences. A linear filter commutes with a linear system: the filtered signals obey the same
state equation exactly, so the cutoff trades only noise against the samples kept, and the
estimate does not hinge on it. The cutoff is :data:`CUTOFF_FACTOR` times the frequency below
which :data:`INPUT_POWER_FRACTION` of the inputs' power lies: above it the states carry the
measurement noise and little response. Each state equation is weighted by the inverse RMS of
its filtered derivative (the equations are in different units), and each residual row of each
record is taken less its mean: a constant bias of a measured state or a trim error of an input
adds a constant to the equation (variable projection, as the output-error fit's output biases).

Noise in the regressors biases equation error (errors in variables); the estimate is only a
start: :func:`app.identification.output_error.fit_output_error` keeps whichever of it and the
given start has the lower output-error cost.
"""

from collections.abc import Mapping, Sequence

import numpy as np
import scipy.fft
from scipy import signal

from app.identification.fit import Budget, ParameterProblem, Prior, solve
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel
from app.physics.state_space import realise

STATES = ("beta", "p", "r", "phi")
"""The airframe's states, which equation error needs measured in every record."""

INPUT_POWER_FRACTION = 0.999
"""The band of a record's inputs: the frequency below which this share of their power lies."""

CUTOFF_FACTOR = 2.0
"""The low-pass cutoff over the input band: an octave above it, where a second-order-or-faster
airframe's response to the inputs has fallen by at least 4 (a factor 2 in frequency, per
order), and the filter (:data:`FILTER_ORDER`) leaves the band's response within 0.1 %."""

FILTER_ORDER = 4
"""Butterworth order of the low-pass; forward and backward: zero phase, 8th-order roll-off."""

DIFFERENCE_STEP = 1e-6
"""Central-difference step of a parameter, relative to ``max(|theta|, 1e-2)``: the cost is a
closed form in ``A, B`` (round-off 1e-16), so truncation and round-off are both below 1e-8."""


def equation_error_start(
    model: LateralModel,
    records: Sequence[tuple[float, np.ndarray, Mapping[str, np.ndarray]]],
    names: tuple[str, ...],
    priors: Mapping[str, Prior],
    budget: Budget,
) -> np.ndarray | None:
    """The equation-error estimate of ``names``, from ``model``'s values; None when it does
    not apply: a model without a 4-state realisation (an unsteady term, a channel filter),
    a record that lacks one of :data:`STATES`, or a minimisation that fails.

    ``records``: per record, its sample interval (s), its inputs less trim ``(2, n)`` (rad) and
    its measured outputs by name (the outputs' units). ``budget`` is shared with the caller.
    """
    try:
        system = realise(model)
    except PhysicsError:
        return None
    delayed = np.any(system.input_delay_s) or np.any(system.output_delay_s)
    if system.A.shape != (4, 4) or delayed:
        return None
    if not names or any(s not in outputs for _, _, outputs in records for s in STATES):
        return None
    problem = _EquationErrorProblem(model, [_filtered(*r) for r in records], names, priors)
    start = np.clip([model.parameter_values()[n] for n in names], *problem.bounds)
    theta, status, _ = solve(problem, np.asarray(start, dtype=float), budget)
    return theta if status != "failed" and np.all(np.isfinite(theta)) else None


def input_band(dt: float, u: np.ndarray) -> float:
    """Frequency below which :data:`INPUT_POWER_FRACTION` of the power of ``u`` ``(2, n)``
    less its mean lies, rad/s (from the periodogram; ``dt`` in s)."""
    centred = u - u.mean(axis=1, keepdims=True)
    power = np.sum(np.abs(scipy.fft.rfft(centred, axis=1)) ** 2, axis=0)
    omega = 2 * np.pi * scipy.fft.rfftfreq(u.shape[1], dt)
    cumulative = np.cumsum(power)
    if cumulative[-1] <= 0:
        return float(omega[-1])
    return float(omega[np.searchsorted(cumulative, INPUT_POWER_FRACTION * cumulative[-1])])


def _filtered(
    dt: float, u: np.ndarray, outputs: Mapping[str, np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x', x, u)`` low-passed alike (module docstring), ``(4, n)``, ``(4, n)``, ``(2, n)``."""
    x = np.stack([np.asarray(outputs[s], dtype=float) for s in STATES])
    nyquist = np.pi / dt
    cutoff = CUTOFF_FACTOR * input_band(dt, u)
    if cutoff < nyquist:
        sos = signal.butter(FILTER_ORDER, cutoff / nyquist, output="sos")
        x, u = signal.sosfiltfilt(sos, x, axis=1), signal.sosfiltfilt(sos, u, axis=1)
    return np.gradient(x, dt, axis=1), x, u


class _EquationErrorProblem(ParameterProblem):
    """Residuals ``(x' - A x - B u)`` per state equation, over its scale, less their mean."""

    trial_errors = (PhysicsError,)

    def __init__(
        self,
        model: LateralModel,
        records: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
        names: tuple[str, ...],
        priors: Mapping[str, Prior],
    ) -> None:
        super().__init__(model, names, priors)
        self.records = records
        derivative = np.concatenate([d for d, _, _ in records], axis=1)
        scale = np.sqrt(np.mean(derivative**2, axis=1))
        self.weights = 1.0 / np.where(scale > 0, scale, 1.0)[:, None]

    @property
    def size(self) -> int:
        return sum(d.size for d, _, _ in self.records)

    def data_residuals(self, theta: np.ndarray) -> np.ndarray:
        model = self.model.with_values(dict(zip(self.names, theta.tolist(), strict=True)))
        system = realise(model)
        pieces = []
        for derivative, x, u in self.records:
            e = derivative - system.A @ x - system.B @ u
            pieces.append(((e - e.mean(axis=1, keepdims=True)) * self.weights).ravel())
        return np.concatenate(pieces)

    def data_jacobian(self, theta: np.ndarray) -> np.ndarray:
        columns = []
        lower, upper = self.bounds
        for k in range(theta.size):
            h = DIFFERENCE_STEP * max(abs(theta[k]), 1e-2)
            high, low = theta.copy(), theta.copy()
            high[k], low[k] = min(theta[k] + h, upper[k]), max(theta[k] - h, lower[k])
            columns.append(
                (self.data_residuals(high) - self.data_residuals(low)) / (high[k] - low[k])
            )
        return np.stack(columns, axis=1)

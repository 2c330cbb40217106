"""The time response of a model to sampled inputs, from trim (zero initial state).

Two methods (docs/simulation.md):

- ``"exact"``: for a model with an exact state space (:func:`app.physics.state_space.realise`),
  the discretisation of the input hold by the matrix exponential (split at a delay's fraction
  of a sample), exact for the held input up to round-off;
- ``"fft"``: for any other model, the response of its high-frequency state space
  (:func:`app.physics.state_space.high_frequency`) as above, plus the rest
  ``T(s) - T_ref(s)`` by an exponentially damped FFT convolution.
"""

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import scipy.fft
from scipy import signal
from scipy.linalg import expm

from app.physics.channels import INPUTS, OUTPUTS
from app.physics.errors import NotRationalError, PhysicsError
from app.physics.model import LateralModel
from app.physics.modes import fastest_growth
from app.physics.state_space import StateSpace, high_frequency, realise

HOLDS = ("zoh", "foh")
"""Input holds: ``"zoh"`` holds each sample until the next; ``"foh"`` joins samples by
straight lines (the triangle hold of ``scipy.signal.cont2discrete(method="foh")``)."""

EXACT_ERROR = 1e-9
"""The exact method's tested error, a fraction of each output's RMS (tests/physics)."""

OVERSAMPLING = 4
"""Fine samples per input sample of the FFT convolution; the aliasing error of what is left
after the high-frequency state space falls about as ``OVERSAMPLING**-3`` (as its inverse for
``ay`` of the seed's singular sidewash, whose indicial response is infinite at ``T0``)."""

WRAP_TOLERANCE = 1e-9
"""Size, relative to the response, of the damped impulse response when it wraps around the
FFT's period: ``exp(-(sigma - growth) T_fft)``."""

FLOOR = 10 * WRAP_TOLERANCE
"""Added to the FFT's error bound, a fraction of the RMS: the wrap-around and the round-off
(a residual of the damped impulse response is relative to its peak, not to the RMS)."""

HIGH_FREQUENCY = 1e4
"""``s_high = HIGH_FREQUENCY / dt``, rad/s: where the reference state space is taken."""

DAMPING_MARGIN = 0.1
"""Rate, 1/s, by which a reference's fastest mode is moved below the model's (:func:`_damped`)."""

MODAL_CONDITION = 1e6
"""Largest condition number of the eigenvectors of ``exp(A dt)`` for which the exact method
follows the modes one by one (fast) rather than the state step by step."""

DELAY_TOLERANCE = 1e-9
"""A delay within this fraction of a sample of a whole number of samples counts as whole."""


@dataclass(frozen=True)
class Simulation:
    """A simulated time history.

    Attributes
    ----------
    outputs : ``(5, n)``: ``beta`` rad, ``p``, ``r`` rad/s, ``phi`` rad, ``ay`` ft/s^2 (m/s^2)
    method : ``"exact"`` or ``"fft"``
    relative_error : per output, the error bound as a fraction of the output's RMS: the exact
        method's tested :data:`EXACT_ERROR`; for the FFT, twice the RMS difference between the
        responses at ``OVERSAMPLING`` and at half of it, plus :data:`FLOOR`: the error falls as
        the cube of the fine step (then the bound is about 14 times it) or at least as the
        step (ay of the seed's singular sidewash; then the bound is about twice it)
    """

    outputs: np.ndarray
    method: str
    relative_error: np.ndarray


def simulate(
    model: LateralModel, dt: float, inputs: np.ndarray, *, hold: str = "zoh"
) -> Simulation:
    """The response of ``model`` to ``inputs`` sampled every ``dt`` seconds, from trim.

    Parameters
    ----------
    model : the lateral model
    dt : sample interval, s (> 0)
    inputs : ``(2, n)``: ``delta_a``, ``delta_r``, rad; zero (trim) before the first sample
    hold : ``"zoh"`` or ``"foh"`` (:data:`HOLDS`)

    Returns
    -------
    Simulation
        The outputs at the input's sample times, the method and its error bound.

    Notes
    -----
    The state starts at zero at the first sample; an input's first sample that is not zero is
    a step there (for both holds, as ``scipy.signal.lsim``).
    """
    u = np.asarray(inputs, dtype=float)
    if u.ndim != 2 or u.shape[0] != len(INPUTS):
        raise PhysicsError(f"inputs must have shape (2, n), got {u.shape}", field="inputs")
    if hold not in HOLDS:
        raise PhysicsError(f"{hold=} must be one of {HOLDS}", field="hold")
    reference, exact = reference_state_space(model, dt)
    if exact:
        y = _finite(exact_response(reference, dt, u, hold), dt)
        return Simulation(y, "exact", np.full(len(OUTPUTS), EXACT_ERROR))

    def rest(s: np.ndarray) -> np.ndarray:
        return model.response(s) - reference.response(s)

    growth = max(fastest_growth(model), _growth_rate_of(reference))
    exact_part = exact_response(reference, dt, u, hold)
    fine, coarse = (
        exact_part + y
        for y in fft_responses(rest, dt, u, hold, (OVERSAMPLING, OVERSAMPLING // 2), growth)
    )
    scale = np.sqrt(np.mean(_finite(fine, dt) ** 2, axis=1))
    difference = 2.0 * np.sqrt(np.mean((fine - coarse) ** 2, axis=1))
    error = np.divide(difference, scale, out=np.zeros_like(scale), where=scale > 0)
    return Simulation(fine, "fft", error + FLOOR)


def discretise(A: np.ndarray, B: np.ndarray, dt: float, hold: str) -> tuple[np.ndarray, ...]:
    """``Phi, Gamma0, Gamma1`` of ``x[k+1] = Phi x[k] + Gamma0 u[k] + Gamma1 (u[k+1] - u[k])``.

    Notes
    -----
    The exponential of ``[[A, B, 0], [0, 0, I / dt], [0, 0, 0]] dt`` is the exact transition
    over one sample of the state and of an input ``u[k] + (u[k+1] - u[k]) tau / dt``: its
    first block row holds ``Phi = exp(A dt)``, ``Gamma0 = int_0^dt exp(A t) dt B`` and
    ``Gamma1``. A zero-order hold has ``Gamma1 = 0``. Valid for unstable ``A`` (a divergent
    spiral) as for stable ones.
    """
    n, m = B.shape
    block = np.zeros((n + 2 * m, n + 2 * m))
    block[:n, :n], block[:n, n : n + m] = A * dt, B * dt
    block[n : n + m, n + m :] = np.eye(m)
    exponential = expm(block)
    gamma1 = exponential[:n, n + m :] if hold == "foh" else np.zeros((n, m))
    return exponential[:n, :n], exponential[:n, n : n + m], gamma1


def exact_response(system: StateSpace, dt: float, u: np.ndarray, hold: str) -> np.ndarray:
    """``(5, n)`` response of ``system`` to ``u`` ``(2, n)``, exact for the held input.

    Each output-input pair is delayed by ``input_delay + output_delay`` (the pair is linear
    and time-invariant, so the output's delay may act on the input). The inputs that one
    delay reaches through the same outputs are followed together, once per distinct delay.
    """
    y = np.zeros((len(OUTPUTS), u.shape[1]))
    delays = np.add.outer(np.asarray(system.output_delay_s), np.asarray(system.input_delay_s))
    for delay in np.unique(delays):
        rows_of = [tuple(np.flatnonzero(column == delay)) for column in delays.T]
        for rows in sorted(set(rows_of) - {()}):
            inputs = [i for i, reached in enumerate(rows_of) if reached == rows]
            response = _delayed_response(system, dt, u[inputs], inputs, float(delay), hold)
            y[list(rows)] += response[list(rows)]
    return y


def _delayed_response(
    system: StateSpace, dt: float, u: np.ndarray, inputs: list[int], delay: float, hold: str
) -> np.ndarray:
    """``(5, n)`` response to the ``inputs`` (samples ``u``, one row each) delayed by
    ``delay`` s.

    Notes
    -----
    With ``delay = (d + f) dt``, ``0 <= f < 1``, the delayed held input ``v(t) = u(t - delay)``
    changes its law at ``t_k + f dt`` inside each sample: the step is made of two exact
    transitions, over ``f dt`` and ``(1 - f) dt`` (:func:`discretise` of each), with ``v`` at
    their ends: for ``zoh`` ``u[k-d-1]`` then ``u[k-d]``; for ``foh`` linear from
    ``v(t_k) = u[k-d-1] + (1 - f)(u[k-d] - u[k-d-1])`` to ``u[k-d]`` to ``v(t_{k+1})``. The
    delayed input is zero (trim) until ``t_0 + delay``, a step there as at ``t_0``.
    """
    n = u.shape[1]
    whole, fraction = divmod(delay / dt, 1.0)
    if fraction > 1.0 - DELAY_TOLERANCE:
        whole, fraction = whole + 1.0, 0.0
    d = min(int(whole), n)
    shifted = _shift(u, d)  # v at the samples, u[k - d]
    following = np.concatenate([shifted[:, 1:], shifted[:, -1:]], axis=1)
    b = system.B[:, inputs]
    if fraction <= DELAY_TOLERANCE:
        phi, gamma0, gamma1 = discretise(system.A, b, dt, hold)
        forcing = gamma0 @ shifted + gamma1 @ (following - shifted)
        at_sample = shifted
    else:
        before = _shift(u, d + 1)  # u[k - d - 1]
        started = np.arange(n) > d  # v is zero until t_0 + delay
        if hold == "zoh":
            first_start = first_end = before
            second_start = second_end = shifted
        else:
            first_start = np.where(started, before + (1.0 - fraction) * (shifted - before), 0.0)
            first_end = np.where(started, shifted, 0.0)
            second_start, second_end = shifted, shifted + (1.0 - fraction) * (following - shifted)
        phi1, g01, g11 = discretise(system.A, b, fraction * dt, hold)
        phi2, g02, g12 = discretise(system.A, b, (1.0 - fraction) * dt, hold)
        phi = phi2 @ phi1
        forcing = (phi2 @ (g01 @ first_start + g11 @ (first_end - first_start))
                   + g02 @ second_start + g12 @ (second_end - second_start))  # fmt: skip
        at_sample = first_start
    states = _propagate(phi, forcing.T)  # (n, states)
    return system.C @ states.T + system.D[:, inputs] @ at_sample


def _shift(u: np.ndarray, d: int) -> np.ndarray:
    """``u`` (one row per input) delayed by ``d`` samples, zero before."""
    n = u.shape[1]
    return np.concatenate([np.zeros((u.shape[0], min(d, n))), u[:, : max(n - d, 0)]], axis=1)


def _propagate(phi: np.ndarray, forcing: np.ndarray) -> np.ndarray:
    """The states ``x[k]`` (``(n, states)``) of ``x[k+1] = phi x[k] + forcing[k]``,
    ``x[0] = 0``: mode by mode with ``scipy.signal.lfilter`` when ``phi``'s eigenvectors are
    well conditioned (below ``MODAL_CONDITION``), else step by step."""
    eigenvalues, vectors = np.linalg.eig(phi)
    if vectors.size and np.linalg.cond(vectors) < MODAL_CONDITION:
        modal = forcing @ np.linalg.inv(vectors).T
        for j, eigenvalue in enumerate(eigenvalues):
            modal[:, j] = signal.lfilter([0.0, 1.0], [1.0, -eigenvalue], modal[:, j])
        return (modal @ vectors.T).real
    states = np.empty_like(forcing)
    x = np.zeros(forcing.shape[1])
    for k in range(forcing.shape[0]):
        states[k] = x
        x = phi @ x + forcing[k]
    return states


def fft_responses(
    transfer: Callable[[np.ndarray], np.ndarray],
    dt: float,
    u: np.ndarray,
    hold: str,
    oversamplings: Sequence[int],
    growth: float,
) -> list[np.ndarray]:
    """``(5, n)`` responses of ``transfer(s)`` (shape ``(5, 2, m)``) to ``u`` by FFT, one per
    oversampling (fine steps per sample).

    Notes
    -----
    On a grid of step ``h = dt / oversampling`` carrying the held input exactly (ZOH: each
    sample repeated; FOH: linear interpolation), ``y(t) = exp(sigma t) IFFT[T(sigma + j w)
    H(sigma + j w) FFT(u(t) exp(-sigma t))]`` with the fine grid's hold ``H(s) = (1 -
    exp(-s h)) / (s h)`` (ZOH) or ``(exp(s h) - 2 + exp(-s h)) / (s h)^2 = (sinh(s h / 2) /
    (s h / 2))^2`` (FOH, the triangle; the second form loses no digits at small ``s h``),
    zero-padded to a period ``T_fft`` of at least twice the record. ``sigma`` lies above the
    fastest growth of the response by ``ln(1 / WRAP_TOLERANCE) / T_fft``, so that the damped
    impulse response has fallen below ``WRAP_TOLERANCE`` when it wraps around; ``sigma > 0``
    also keeps ``s`` off the branch point of the seed's ``Ei`` term at ``s = 0``. Every grid
    has the same period, so a coarser grid's frequencies are the first of the finest's:
    ``transfer`` is evaluated once.
    """
    n = u.shape[1]
    samples = scipy.fft.next_fast_len(2 * n, real=True)  # per period, at the input's rate
    period = samples * dt
    sigma = max(growth, 0.0) + np.log(1.0 / WRAP_TOLERANCE) / period
    s = sigma + 2j * np.pi * np.arange(max(oversamplings) * samples // 2 + 1) / period
    values = transfer(s)
    responses = []
    for oversampling in oversamplings:
        h = dt / oversampling
        fine_n = (n - 1) * oversampling + 1
        t = np.arange(fine_n) * h
        if hold == "zoh":
            fine = np.repeat(u, oversampling, axis=1)[:, :fine_n]
        else:
            fine = np.stack([np.interp(t, np.arange(n) * dt, row) for row in u])
        spectrum = scipy.fft.rfft(fine * np.exp(-sigma * t), oversampling * samples, axis=1)
        k = spectrum.shape[1]
        z = s[:k] * h
        held = -np.expm1(-z) / z if hold == "zoh" else (np.sinh(z / 2) / (z / 2)) ** 2
        response = np.einsum("oik,ik->ok", values[..., :k] * held, spectrum)
        y = scipy.fft.irfft(response, oversampling * samples, axis=1)[:, :fine_n]
        with np.errstate(over="ignore"):  # a divergent model's overflow: refused by the caller
            responses.append((y * np.exp(sigma * t))[:, ::oversampling])
    return responses


def _finite(y: np.ndarray, dt: float) -> np.ndarray:
    """``y``, unless some of it is not finite (a divergent model over a long record)."""
    if not np.all(np.isfinite(y)):
        first = int(np.argmin(np.all(np.isfinite(y), axis=0)))
        raise PhysicsError(
            f"the response overflows {first * dt:.6g} s after the first sample: the model "
            "diverges too fast for the length of the record; shorten it",
            field="model",
        )
    return y


def reference_state_space(model: LateralModel, dt: float) -> tuple[StateSpace, bool]:
    """The state space simulated exactly, and whether it is the model itself: the model's
    own when it has one, else its high-frequency state space (damped, with the rest's
    feedthrough)."""
    s_high = HIGH_FREQUENCY / dt
    try:
        return realise(model), True
    except NotRationalError:
        damped = _damped(high_frequency(model, s_high), fastest_growth(model))
        return _with_feedthrough(model, damped, s_high), False


def _with_feedthrough(model: LateralModel, system: StateSpace, s_high: float) -> StateSpace:
    """``system`` with the feedthrough the model has beyond it, ``Re[T(j s_high) -
    T_ref(j s_high)]``, added to ``D``: the rest then has no jump at a step of the input, whose
    sampled value the FFT would give as the mean of its two sides."""
    s = np.array([1j * s_high])
    delay = np.add.outer(np.asarray(system.output_delay_s), np.asarray(system.input_delay_s))
    rest = (model.response(s) - system.response(s))[..., 0] * np.exp(1j * s_high * delay)
    return replace(system, D=system.D + rest.real)


def _damped(system: StateSpace, growth: float) -> StateSpace:
    """``system`` with ``A`` shifted left so that it grows no faster than ``growth`` (1/s).

    The high-frequency state space of a stable model may have a divergent mode (the seed's
    unsteady Navion's has one at 0.034/s): its exact response and the FFT's rest would then
    cancel ever larger numbers. The shift changes the reference only at ``O(shift / s^2)``,
    which the rest carries.
    """
    shift = _growth_rate_of(system) - growth
    if shift <= 0:
        return system
    return replace(system, A=system.A - (shift + DAMPING_MARGIN) * np.eye(system.A.shape[0]))


def _growth_rate_of(system: StateSpace) -> float:
    """The largest real part of the eigenvalues of ``system.A``, 1/s (0 without states)."""
    return float(np.max(np.linalg.eigvals(system.A).real, initial=0.0))

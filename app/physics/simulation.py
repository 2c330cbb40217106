"""The time response of a model to sampled inputs, from trim (zero initial state).

Two methods (docs/simulation.md):

- ``"exact"``: for a model with an exact state space (:func:`app.physics.state_space.realise`)
  whose delays are whole numbers of samples, the discretisation of the input hold by the matrix
  exponential, exact for the held input up to round-off;
- ``"fft"``: for any other model, the response of that state space, or of the model's
  high-frequency state space (:func:`app.physics.state_space.high_frequency`), exactly as
  above, plus the rest ``T(s) - T_ref(s)`` by an exponentially damped FFT convolution.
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
from app.physics.modes import modes
from app.physics.state_space import StateSpace, high_frequency, realise

HOLDS = ("zoh", "foh")
"""Input holds: ``"zoh"`` holds each sample until the next; ``"foh"`` joins samples by
straight lines (the triangle hold of ``scipy.signal.cont2discrete(method="foh")``)."""

EXACT_ERROR = 1e-9
"""The exact method's tested error, a fraction of each output's RMS (tests/physics)."""

OVERSAMPLING = 4
"""Fine samples per input sample of the FFT convolution; the aliasing error of what is left
after the high-frequency state space falls about as ``OVERSAMPLING**-3``."""

WRAP_TOLERANCE = 1e-9
"""Size, relative to the response, of the damped impulse response when it wraps around the
FFT's period: ``exp(-(sigma - growth) T_fft)``."""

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
        responses at ``OVERSAMPLING`` and at half of it, a bound on the error of the first
        when that falls at least as fast as the fine step (it falls as its cube when no delay
        is rounded, as the first power otherwise)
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
    reference, exact = _reference(model, dt)
    if exact:
        return Simulation(exact_response(reference, dt, u, hold), "exact",
                          np.full(len(OUTPUTS), EXACT_ERROR))  # fmt: skip

    def rest(s: np.ndarray) -> np.ndarray:
        return model.response(s) - reference.response(s)

    growth = max(_growth_rate(model), _growth_rate_of(reference))
    exact_part = exact_response(reference, dt, u, hold)
    fine, coarse = (
        exact_part + y
        for y in fft_responses(rest, dt, u, hold, (OVERSAMPLING, OVERSAMPLING // 2), growth)
    )
    scale = np.sqrt(np.mean(fine**2, axis=1))
    difference = 2.0 * np.sqrt(np.mean((fine - coarse) ** 2, axis=1))
    error = np.divide(difference, scale, out=np.zeros_like(scale), where=scale > 0)
    return Simulation(fine, "fft", error)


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
    """``(5, n)`` response of ``system`` (delays whole numbers of ``dt``) to ``u`` ``(2, n)``.

    Each input's response is followed separately, so that each output-input pair is shifted by
    its own delay ``input_delay + output_delay``.
    """
    phi, gamma0, gamma1 = discretise(system.A, system.B, dt, hold)
    n = u.shape[1]
    rises = np.diff(u, axis=1, append=u[:, -1:])
    forcing = gamma0[None] * u.T[:, None, :] + gamma1[None] * rises.T[:, None, :]  # (n, x, in)
    states = _propagate(phi, forcing)
    pairs = np.einsum("ox,kxi->oik", system.C, states) + system.D[..., None] * u[None]
    y = np.zeros((len(OUTPUTS), n))
    for o, output_delay in enumerate(system.output_delay_s):
        for i, input_delay in enumerate(system.input_delay_s):
            d = round((output_delay + input_delay) / dt)
            y[o, d:] += pairs[o, i, : n - d]
    return y


def _propagate(phi: np.ndarray, forcing: np.ndarray) -> np.ndarray:
    """The states ``x[k]`` (``(n, states, inputs)``) of ``x[k+1] = phi x[k] + forcing[k]``,
    ``x[0] = 0``: mode by mode with ``scipy.signal.lfilter`` when ``phi``'s eigenvectors are
    well conditioned (below ``MODAL_CONDITION``), else step by step."""
    eigenvalues, vectors = np.linalg.eig(phi)
    if vectors.size and np.linalg.cond(vectors) < MODAL_CONDITION:
        modal = np.einsum("ij,kjm->kim", np.linalg.inv(vectors), forcing)
        for j, eigenvalue in enumerate(eigenvalues):
            modal[:, j] = signal.lfilter([0.0, 1.0], [1.0, -eigenvalue], modal[:, j], axis=0)
        return np.einsum("ij,kjm->kim", vectors, modal).real
    states = np.empty_like(forcing)
    x = np.zeros(forcing.shape[1:])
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
    exp(-s h)) / (s h)`` (ZOH) or ``(exp(s h) - 2 + exp(-s h)) / (s h)^2`` (FOH, the triangle),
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
        held = -np.expm1(-z) / z if hold == "zoh" else (2.0 * np.cosh(z) - 2.0) / z**2
        response = np.einsum("oik,ik->ok", values[..., :k] * held, spectrum)
        y = scipy.fft.irfft(response, oversampling * samples, axis=1)[:, :fine_n]
        responses.append((y * np.exp(sigma * t))[:, ::oversampling])
    return responses


def _reference(model: LateralModel, dt: float) -> tuple[StateSpace, bool]:
    """The state space simulated exactly, and whether it is the model itself: the model's
    own when it has one (delays rounded to whole samples), else its high-frequency state space
    (damped, with the rest's feedthrough)."""
    s_high = HIGH_FREQUENCY / dt
    try:
        system = realise(model)
    except NotRationalError:
        damped = _damped(high_frequency(model, s_high), _growth_rate(model))
        return _with_feedthrough(model, damped, s_high), False
    whole = _whole_delays(system, dt)
    return whole, whole is system


def _whole_delays(system: StateSpace, dt: float) -> StateSpace:
    """``system`` with each delay rounded to a whole number of samples; the same object when
    every delay already is one (within :data:`DELAY_TOLERANCE`)."""
    delays = (*system.input_delay_s, *system.output_delay_s)
    if all(abs(d / dt - round(d / dt)) <= DELAY_TOLERANCE for d in delays):
        return system
    rounded = [round(d / dt) * dt for d in delays]
    k = len(system.input_delay_s)
    return replace(system, input_delay_s=tuple(rounded[:k]), output_delay_s=tuple(rounded[k:]))


def _with_feedthrough(model: LateralModel, system: StateSpace, s_high: float) -> StateSpace:
    """``system`` with the feedthrough the model has beyond it, ``Re[T(j s_high) -
    T_ref(j s_high)]``, added to ``D``: the rest then has no jump at a step of the input, whose
    sampled value the FFT would give as the mean of its two sides."""
    s = np.array([1j * s_high])
    extra = (model.response(s) - system.response(s))[..., 0].real
    return replace(system, D=system.D + extra)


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


def _growth_rate(model: LateralModel) -> float:
    """The largest real part of the model's modes, 1/s (those that converged)."""
    return max((m.eigenvalue.real for m in modes(model) if m.converged), default=0.0)


def _growth_rate_of(system: StateSpace) -> float:
    """The largest real part of the eigenvalues of ``system.A``, 1/s (0 without states)."""
    return float(np.max(np.linalg.eigvals(system.A).real, initial=0.0))

"""The time response of a model to sampled inputs, from trim (zero initial state).

Two methods (docs/simulation.md):

- ``"exact"``: for a model with an exact state space (:func:`app.physics.state_space.realise`),
  the discretisation of the input hold by the matrix exponential (split at a delay's fraction
  of a sample), exact for the held input up to round-off;
- ``"fft"``: for any other model, the response of its high-frequency state space
  (:func:`app.physics.state_space.high_frequency`) as above, plus the rest
  ``T(s) - T_ref(s)`` by an exponentially damped FFT convolution, its spectrum evaluated
  where interpolating it does not fit and interpolated elsewhere.
"""

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from functools import partial

import numpy as np
import scipy.fft
from scipy import signal
from scipy.linalg import expm

from app.physics.channels import INPUTS, OUTPUTS
from app.physics.errors import NotRationalError, PhysicsError, SingularFrequencyError
from app.physics.interpolation import interpolate_adaptively
from app.physics.model import LateralModel
from app.physics.modes import fastest_growth
from app.physics.state_space import StateSpace, high_frequency, realise

HOLDS = ("zoh", "foh")
"""Input holds: ``"zoh"`` holds each sample until the next; ``"foh"`` joins samples by
straight lines (the triangle hold of ``scipy.signal.cont2discrete(method="foh")``)."""

EXACT_ERROR = 1e-9
"""The exact method's tested error, a fraction of each output's RMS (tests/physics)."""

OVERSAMPLING = 4
"""Fine samples per input sample of the FFT convolution (even): it keeps the frequencies below
``OVERSAMPLING * pi / dt``. The aliasing error of what is left after the high-frequency state
space falls about as ``OVERSAMPLING**-3`` (as its inverse for ``ay`` of the seed's singular
sidewash, whose indicial response is infinite at ``T0``)."""

INTERPOLATION_TOLERANCE = 1e-10
"""Largest error of the FFT's interpolated spectrum at held-out frequencies, relative to the
largest value near them, where it is interpolated rather than evaluated
(:func:`app.physics.interpolation.interpolate_adaptively`)."""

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
        method's tested :data:`EXACT_ERROR`; for the FFT, :data:`FLOOR` plus twice the sum of
        the RMS difference between the responses at ``OVERSAMPLING`` and at half of it (the
        error falls as the cube of the fine step, and twice the difference is then about 14
        times it, or at least as the step: ay of the seed's singular sidewash, about twice
        it) and the RMS response to the estimated error of the interpolated spectrum
        (:attr:`Convolution.interpolation_error`: some ``2**8`` times the error where the
        spectrum is resolved between the frequencies evaluated, about as large where a
        feature finer than their spacing is too small for :data:`INTERPOLATION_TOLERANCE`
        to have them refined)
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

    Examples
    --------
    The bank angle after a 1 s aileron pulse of 0.01 rad, quasi-steady and with the seed's
    unsteady tail (a non-rational model: by FFT):

    >>> import numpy as np
    >>> from app.physics import CATALOG, NAVION, LateralModel, simulate
    >>> t = np.arange(0.0, 10.0, 0.01)  # s
    >>> pulse = np.vstack([np.where(t < 1.0, 0.01, 0.0), 0.0 * t])  # delta_a, delta_r, rad
    >>> tail = (CATALOG["unsteady_sidewash"](), CATALOG["unsteady_tail_sideforce"]())
    >>> for model in (LateralModel(NAVION), LateralModel(NAVION, tail)):
    ...     run = simulate(model, 0.01, pulse)
    ...     print(run.method, f"phi(10 s) = {np.degrees(run.outputs[3, -1]):.2f} deg")
    exact phi(10 s) = 3.22 deg
    fft phi(10 s) = 3.22 deg
    """
    u = np.asarray(inputs, dtype=float)
    if u.ndim != 2 or u.shape[0] != len(INPUTS):
        raise PhysicsError(f"inputs must have shape (2, n), got {u.shape}", field="inputs")
    if hold not in HOLDS:
        raise PhysicsError(f"{hold=} must be one of {HOLDS}", field="hold")
    try:
        system = realise(model)
    except NotRationalError:
        try:
            return _simulate_by_fft(model, dt, u, hold)
        except SingularFrequencyError as err:  # not at a frequency the request gave
            raise PhysicsError(
                "the model's s I - A(s) is singular on the line of frequencies the FFT "
                f"evaluates it on ({err}); the model has a pole there: check the "
                "aircraft's values and the effects' parameters",
                field="model",
            ) from err
    y = _finite(exact_response(system, dt, u, hold), dt)
    return Simulation(y, "exact", np.full(len(OUTPUTS), EXACT_ERROR))


def _simulate_by_fft(model: LateralModel, dt: float, u: np.ndarray, hold: str) -> Simulation:
    """The ``"fft"`` method: the high-frequency state space exactly, the rest by FFT at
    ``OVERSAMPLING`` and at half of it, and the error bound from their difference."""
    model_growth = fastest_growth(model)
    reference = _high_frequency_reference(model, dt, model_growth)

    def rest(s: np.ndarray) -> np.ndarray:
        return np.asarray(model.response(s) - reference.response(s))

    convolution = fft_responses(
        rest, dt, u, hold, (OVERSAMPLING, OVERSAMPLING // 2),
        max(model_growth, _growth_rate_of(reference)),
        delays=(reference.output_delay_s, reference.input_delay_s),
    )  # fmt: skip
    exact_part = exact_response(reference, dt, u, hold)
    fine, coarse = (exact_part + y for y in convolution.responses)
    scale = _rms(_finite(fine, dt))
    difference = 2.0 * (_rms(fine - coarse) + _rms(convolution.interpolation_error))
    error = np.divide(difference, scale, out=np.zeros_like(scale), where=scale > 0)
    return Simulation(fine, "fft", error + FLOOR)


def _rms(y: np.ndarray) -> np.ndarray:
    """The RMS of each row of ``y``."""
    return np.asarray(np.sqrt(np.mean(y**2, axis=1)))


def discretise(A: np.ndarray, B: np.ndarray, dt: float, hold: str) -> tuple[np.ndarray, ...]:
    """``Phi, Gamma0, Gamma1`` of ``x[k+1] = Phi x[k] + Gamma0 u[k] + Gamma1 (u[k+1] - u[k])``.

    Notes
    -----
    The exponential of ``[[A, B, 0], [0, 0, I / dt], [0, 0, 0]] dt`` is the exact transition
    over one sample of the state and of an input ``u[k] + (u[k+1] - u[k]) tau / dt``: its
    first block row holds ``Phi = exp(A dt)``, ``Gamma0 = int_0^dt exp(A t) dt B`` and
    ``Gamma1``. A zero-order hold has ``Gamma1 = 0``. Valid for unstable ``A`` (a divergent
    spiral) as for stable ones.

    Raises
    ------
    PhysicsError
        At ``model`` when the transition is not finite in double precision: ``A`` (1/s) or
        ``B`` (per s and unit of input) of extreme magnitude (a derivative of 1e300, a mass of
        1e-300), whose exponential over ``dt`` (s) overflows.
    """
    n, m = B.shape
    block = np.zeros((n + 2 * m, n + 2 * m))
    block[:n, :n], block[:n, n : n + m] = A * dt, B * dt
    block[n : n + m, n + m :] = np.eye(m)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused just below
        exponential = expm(block)
    if not np.all(np.isfinite(exponential)):
        raise PhysicsError(
            f"the model's transition over {dt:.6g} s (a sample or part of one) overflows double "
            f"precision: its state space reaches {np.max(np.abs(A)):.3g} 1/s in A and "
            f"{np.max(np.abs(B), initial=0.0):.3g} in B (values of extreme magnitude); check the "
            "magnitudes of the aircraft's values and of the effects' parameters",
            field="model",
        )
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
    return np.asarray(system.C @ states.T + system.D[:, inputs] @ at_sample)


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
        return np.asarray((modal @ vectors.T).real)
    states = np.empty_like(forcing)
    x = np.zeros(forcing.shape[1])
    for k in range(forcing.shape[0]):
        states[k] = x
        x = phi @ x + forcing[k]
    return states


@dataclass(frozen=True)
class Convolution:
    """Responses by :func:`fft_responses`.

    Attributes
    ----------
    responses : ``(5, n)`` per oversampling
    interpolation_error : ``(5, n)``: the response to the estimated error of the finest
        oversampling's interpolated spectrum (the difference of
        :class:`~app.physics.interpolation.Samples`), which exceeds its actual error
    """

    responses: list[np.ndarray]
    interpolation_error: np.ndarray


def fft_responses(
    transfer: Callable[[np.ndarray], np.ndarray],
    dt: float,
    u: np.ndarray,
    hold: str,
    oversamplings: Sequence[int],
    growth: float,
    *,
    delays: tuple[Sequence[float], Sequence[float]] = ((0.0,) * len(OUTPUTS), (0.0,) * len(INPUTS)),
    tolerance: float = INTERPOLATION_TOLERANCE,
) -> Convolution:
    """``(5, n)`` responses of ``transfer(s)`` (shape ``(5, 2, m)``) to ``u`` by FFT, one per
    (even) oversampling: fine steps per sample.

    ``delays`` are the ``(output, input)`` delays, s, that ``transfer``'s pairs carry
    (``exp(-s (output_delay + input_delay))``), factored out before its spectrum is
    interpolated; ``tolerance`` is the interpolation's (0: every frequency evaluated).

    Notes
    -----
    The held input is ``v(t) = sum_k u_k g(t - t_k)``: ``g`` the unit pulse of one sample
    (ZOH) or the triangle of two (FOH, less its half before ``t_0``: the input is zero before
    the first sample). On the line ``s = sigma + j w`` its transform is ``V(s) = dt [U(exp(s
    dt)) H(s dt) - (FOH) u_0 L(s dt)]``, with ``U(z) = sum_k u_k z^-k`` and ``H(z) = (1 -
    exp(-z)) / z`` (ZOH) or ``(sinh(z / 2) / (z / 2))^2`` (FOH), ``L(z) = (exp(z) - 1 - z) /
    z^2`` (the triangle's leading half). Zero-padded to a period ``T_fft`` of ``samples >= 2
    n`` samples, ``y(t) = exp(sigma t) IFFT[T V]`` at ``w_k = 2 pi k / T_fft``; ``sigma``
    lies above the fastest growth of the response by ``ln(1 / WRAP_TOLERANCE) / T_fft``, so
    that the damped impulse response has fallen below ``WRAP_TOLERANCE`` when it wraps around;
    ``sigma > 0`` also keeps ``s`` off the branch point of the seed's ``Ei`` term at ``s = 0``.

    At the sample times the frequencies fold onto ``samples`` bins: ``U(exp(s dt))`` is the
    FFT of ``u exp(-sigma t)``, the same at bins ``samples`` apart, so each bin ``k`` of
    ``0 .. samples / 2`` takes the sum of ``T H`` (and ``T L``) over its aliases ``k + l
    samples`` and ``-k + l samples`` below ``oversampling * pi / dt``, one band of
    ``samples`` bins after another. This is, to round-off, the convolution on a grid of step
    ``dt / oversampling`` carrying the held input exactly, sampled at the input's times; a
    coarser oversampling's bands are the first of a finer's. Each band's sums, the pairs'
    delays factored out, are smooth in ``k`` but near the poles of ``T`` and the branch point:
    they are evaluated where their interpolation from fewer bins fails ``tolerance`` at bins
    held out, and interpolated elsewhere
    (:func:`app.physics.interpolation.interpolate_adaptively`); the response to the
    interpolation's estimated error is returned beside the responses. ``L`` is computed as
    ``(expm1(z) - z) / z^2``, which loses about ``2e-16 / |z|`` of itself to round-off
    (``|z| >= ln(1 / WRAP_TOLERANCE) / samples``: below ``1e-11`` for a million samples).
    """
    if any(m % 2 for m in oversamplings):
        raise ValueError(f"{oversamplings=} must be even")
    n = u.shape[1]
    samples = scipy.fft.next_fast_len(2 * n, real=True)  # per period, at the input's rate
    grid = _Grid(max(growth, 0.0) + np.log(1.0 / WRAP_TOLERANCE) / (samples * dt), samples, dt)
    t = np.arange(n) * dt
    s = grid.laplace(np.arange(samples // 2 + 1))
    kernels, forcing = _held_input(hold, u, np.exp(-grid.sigma * t), samples)
    output_delay, input_delay = (np.asarray(d, dtype=float) for d in delays)
    input_delay = np.tile(input_delay, len(kernels))  # per forcing
    forcing *= _phase(input_delay, s[:, None])
    pair_delay = np.add.outer(output_delay, input_delay)
    responses, errors, size_of_values = [], [], None
    for band in range(max(oversamplings) // 2):  # the first's size sets every band's tolerance
        aliases = partial(_aliases, transfer, kernels, grid, pair_delay, band)
        sampled = interpolate_adaptively(aliases, s.size, tolerance, size_of_values)
        size_of_values = sampled.size_of_values
        response, error = sampled.contract(forcing)
        responses.append(response)
        errors.append(error)
    spectra = np.stack([*(sum(responses[: m // 2]) for m in oversamplings), sum(errors)])
    spectra *= _phase(output_delay[:, None], s)
    y = scipy.fft.irfft(spectra, samples, axis=2)[..., :n]
    with np.errstate(over="ignore", invalid="ignore"):  # a divergent model: refused by the caller
        y *= np.exp(grid.sigma * t)
    return Convolution(list(y[:-1]), y[-1])


@dataclass(frozen=True)
class _Grid:
    """The FFT's frequencies: bin ``k`` at ``s = sigma + 2 pi j k / (samples dt)``."""

    sigma: float
    samples: int
    dt: float

    def laplace(self, k: np.ndarray) -> np.ndarray:
        """The Laplace variable of bins ``k``, rad/s."""
        return np.asarray(self.sigma + 2j * np.pi * k / (self.samples * self.dt))


def _phase(delay: np.ndarray, s: np.ndarray) -> np.ndarray | float:
    """``exp(-s delay)`` (broadcast); 1 when there is no delay."""
    return np.exp(-delay * s) if np.any(delay) else 1.0


def _held_input(
    hold: str, u: np.ndarray, damping: np.ndarray, samples: int
) -> tuple[tuple[Callable[[np.ndarray], np.ndarray], ...], np.ndarray]:
    """The hold's kernels ``H(z)`` (``z = s dt``) and what each multiplies, per input,
    ``(samples // 2 + 1, kernels * 2)``: the FFT of ``u damping`` (``damping = exp(-sigma
    t)``); for FOH with a first sample that is not zero also ``L(z)``, times ``-u_0``."""
    spectrum = np.ascontiguousarray(scipy.fft.rfft(u * damping, samples, axis=1).T)
    if hold == "zoh":
        return (_zero_order_hold,), spectrum
    if not np.any(u[:, 0]):
        return (_triangle,), spectrum
    first = np.broadcast_to(-u[:, 0], spectrum.shape)
    return (_triangle, _leading_ramp), np.hstack([spectrum, first])


def _zero_order_hold(z: np.ndarray) -> np.ndarray:
    """``(1 - exp(-z)) / z``: a sample held for ``dt``, per ``dt``."""
    return np.asarray(-np.expm1(-z) / z)


def _triangle(z: np.ndarray) -> np.ndarray:
    """``(sinh(z / 2) / (z / 2))^2 = (exp(z) - 2 + exp(-z)) / z^2``: the FOH's triangle from
    ``-dt`` to ``dt``, per ``dt`` (the first form loses no digits at small ``z``)."""
    return np.asarray((np.sinh(z / 2) / (z / 2)) ** 2)


def _leading_ramp(z: np.ndarray) -> np.ndarray:
    """``(exp(z) - 1 - z) / z^2``: the triangle's half before its sample, per ``dt``."""
    return np.asarray((np.expm1(z) - z) / z**2)


def _aliases(
    transfer: Callable[[np.ndarray], np.ndarray],
    kernels: tuple[Callable[[np.ndarray], np.ndarray], ...],
    grid: _Grid,
    pair_delay: np.ndarray,
    band: int,
    k: np.ndarray,
) -> np.ndarray:
    """``(len(k), 5, kernels * 2)``: ``T H`` at bin ``band samples + k`` plus its conjugate
    at ``(band + 1) samples - k`` (``T H`` at the alias ``k - (band + 1) samples``), for each
    kernel ``H``, times ``exp(s_k pair_delay)``: the pair's delay at bin ``k``, which
    :func:`fft_responses` restores after interpolating."""
    s = grid.laplace(np.concatenate([band * grid.samples + k, (band + 1) * grid.samples - k]))
    values = transfer(s)
    held = np.concatenate([values * kernel(s * grid.dt) for kernel in kernels], axis=1)
    pairs: np.ndarray = (held[..., : k.size] + np.conj(held[..., k.size :])).transpose(2, 0, 1)
    if np.any(pair_delay):
        pairs *= np.exp(np.multiply.outer(grid.laplace(k), pair_delay))
    return pairs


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
    try:
        return realise(model), True
    except NotRationalError:
        return _high_frequency_reference(model, dt, fastest_growth(model)), False


def _high_frequency_reference(model: LateralModel, dt: float, growth: float) -> StateSpace:
    """The high-frequency state space of a model without an exact one, at ``s_high =
    HIGH_FREQUENCY / dt``, damped to grow no faster than ``growth`` (the model's, 1/s), with
    the rest's feedthrough."""
    s_high = HIGH_FREQUENCY / dt
    damped = _damped(high_frequency(model, s_high), growth)
    return _with_feedthrough(model, damped, s_high)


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

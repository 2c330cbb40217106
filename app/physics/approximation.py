"""A rational state space of any model over a band: lag states fitted by least squares, and a
Padé approximant for each delay, with the approximation's worst error over the band.

The airframe's terms ``A(s)``, ``B(s)``, ``C(s)``, ``D(s)`` (:meth:`LateralModel.state_space
<app.physics.model.LateralModel.state_space>`) are fitted on the band as
``M(s) = M_0 + s M_1 + sum_k R_k / (s + a_k)``, with the lag rates ``a_k`` spread
logarithmically over the band (``M_1`` only for terms that grow with ``s``, as derivatives in
``beta'``). Each lag of a state's column is a state ``w_k' = -a_k w_k + x_j`` (a first-order
lag of ``x_j``, named ``"<x_j>_lag_<k>"``), and of an input's ``v_k' = -a_k v_k + u_j``.
"""

from dataclasses import dataclass

import numpy as np
from scipy.special import factorial

from app.physics.channels import INPUTS, STATES
from app.physics.effects import ChannelFilter
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel
from app.physics.modes import fastest_growth
from app.physics.state_space import StateSpace, in_series, split_filters

RATE_EXTENSION = 10.0
"""The lag rates span the band and a decade above it: a term whose lag is faster than the
band (the seed tail's, near 100 rad/s) acts in the band as a rate term."""

FIT_POINTS = 400
"""Log-spaced frequencies of the band on which the terms are fitted."""

CHECK_POINTS = 1000
"""Log-spaced frequencies of the band on which the approximation's error is measured."""

SIGNIFICANT_DB = -60.0
"""A point counts in the worst error when ``|T|`` there is within this of the pair's peak over
the band, dB (a relative error has no meaning at a zero of the response)."""

NEGLIGIBLE = 1e-12
"""A lag's residue column below this fraction of the term's size is dropped (no state)."""

SPURIOUS_MARGIN = 1e-3
"""Rate, 1/s, by which a pole of the fit may exceed the model's fastest growth."""

MAX_PADE_ORDER = 10
PADE_PHASE_DEG = 0.1
"""The Padé order of a delay is the lowest whose phase error over the band is below this, deg."""


@dataclass(frozen=True)
class Approximation:
    """A state space fitted to a model over a band.

    Attributes
    ----------
    system : the state space (no delays: each is a Padé approximant in series)
    band_rad_s : the band of the fit and of the error, rad/s
    worst_magnitude_db, worst_phase_deg : largest ``|20 log10 |T_fit / T||`` and
        ``|arg(T_fit / T)|`` over the band's points within ``SIGNIFICANT_DB`` of each pair's peak
    lag_states : states added by the fitted lags
    pade_order : per delayed channel, the order of its Padé approximant
    spurious_poles : eigenvalues of the fit growing faster than any root of the model
        (``Re`` above :func:`~app.physics.modes.fastest_growth` by more than
        ``SPURIOUS_MARGIN``), 1/s: a fit of the terms may place poles outside the band that
        the model does not have; empty when none
    """

    system: StateSpace
    band_rad_s: tuple[float, float]
    worst_magnitude_db: float
    worst_phase_deg: float
    lag_states: int
    pade_order: dict[str, int]
    spurious_poles: tuple[complex, ...]


MAX_BAND_DECADES = 6
"""Widest band of an approximation, decades: the lateral modes and the fin's lag lie within
0.01-100 rad/s (4 decades); a wider band only adds lag states (and overflows past 1e308)."""


def approximate(
    model: LateralModel, band_rad_s: tuple[float, float], *, lags_per_decade: float = 2.0
) -> Approximation:
    """A rational state space of ``model`` fitted over ``band_rad_s`` (see the module).

    Parameters
    ----------
    model : any lateral model
    band_rad_s : lowest and highest frequency of the fit, rad/s (``0 < low < high``)
    lags_per_decade : lag rates per decade, over the band and a decade above it

    Notes
    -----
    Measured on the seed's unsteady Navion over 0.1 to 30 rad/s with 2 lags per decade: 11
    lag states, worst error 0.11 dB and 0.37 deg; its tail side force alone, 0.03 dB and
    0.14 deg (tests/physics/test_approximation.py).
    """
    low, high = band_rad_s
    if not 0 < low < high:
        raise PhysicsError(f"band {band_rad_s} rad/s must have 0 < low < high", field="band_rad_s")
    if not high / low <= 10.0**MAX_BAND_DECADES:
        raise PhysicsError(
            f"band {band_rad_s} rad/s spans more than {MAX_BAND_DECADES} decades: the lateral "
            "modes and the fin's lag lie within 0.01-100 rad/s, and each decade adds lag states",
            field="band_rad_s",
        )
    top = high * RATE_EXTENSION
    if not np.isfinite(top):
        raise PhysicsError(
            f"band {band_rad_s} rad/s: the lag rates reach {RATE_EXTENSION:g} times its upper "
            "frequency, which overflows double precision; the lateral modes and the fin's lag "
            "lie within 0.01-100 rad/s",
            field="band_rad_s",
        )
    airframe, filters = split_filters(model)
    count = max(2, int(np.ceil(lags_per_decade * np.log10(top / low))) + 1)
    rates = np.geomspace(low, top, count)
    matrices, states = _fitted_airframe(airframe, np.geomspace(low, high, FIT_POINTS), rates)
    rational, orders = _without_delays(filters, high)
    system = in_series(matrices, rational, states=states)
    omega = np.geomspace(low, high, CHECK_POINTS)
    magnitude_db, phase_deg = _worst_error(system.response(1j * omega), model.response(1j * omega))
    growth = fastest_growth(model)
    poles = np.linalg.eigvals(system.A)
    spurious = tuple(complex(p) for p in poles if p.real > growth + SPURIOUS_MARGIN and p.imag >= 0)
    return Approximation(system, (low, high), magnitude_db, phase_deg,
                         len(states) - len(STATES), orders, spurious)  # fmt: skip


def pade(delay_s: float, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator (highest power first) of the ``[order/order]`` Padé
    approximant of ``exp(-s delay_s)``: ``N(s) = sum_k c_k (-s tau)^k``, ``D(s) = sum_k c_k
    (s tau)^k``, ``c_k = (2n - k)! n! / ((2n)! k! (n - k)!)``."""
    k = np.arange(order + 1)
    c = (
        factorial(2 * order - k)
        * factorial(order)
        / (factorial(2 * order) * factorial(k) * factorial(order - k))
    )
    return (c * (-delay_s) ** k)[::-1], (c * delay_s**k)[::-1]


def _without_delays(
    filters: dict[str, list[ChannelFilter]], high: float
) -> tuple[dict[str, list[ChannelFilter]], dict[str, int]]:
    """The filters with each channel's total delay replaced by its Padé approximant, of the
    lowest order whose phase error up to ``high`` is below ``PADE_PHASE_DEG``."""
    rational: dict[str, list[ChannelFilter]] = {}
    orders: dict[str, int] = {}
    omega = np.geomspace(high * 1e-3, high, 200)
    for channel, terms in filters.items():
        rational[channel] = [ChannelFilter(channel, f.numerator, f.denominator) for f in terms]
        delay = sum(f.delay_s for f in terms)
        if delay == 0:
            continue
        for order in range(1, MAX_PADE_ORDER + 1):
            num, den = pade(delay, order)
            ratio = np.polyval(num, 1j * omega) / np.polyval(den, 1j * omega)
            error = np.abs(np.angle(ratio * np.exp(1j * omega * delay), deg=True))
            if np.max(error) <= PADE_PHASE_DEG:
                break
        orders[channel] = order
        rational[channel].append(ChannelFilter(channel, tuple(num), tuple(den)))
    return rational, orders


def _fitted_airframe(
    airframe: LateralModel, omega: np.ndarray, rates: np.ndarray
) -> tuple[tuple[np.ndarray, ...], tuple[str, ...]]:
    """``A, B, C, D`` with the fitted lag states, and the state names."""
    s = 1j * omega
    terms = [np.moveaxis(m, 0, -1) for m in airframe.state_space(s)]  # (rows, cols, n)
    far = [np.asarray(m) for m in airframe.state_space(1j * omega[-1] * np.array([1e4, 1e6]))]
    growing = [bool(np.linalg.norm(m[1]) > 10 * np.linalg.norm(m[0])) for m in far]
    (A0, A1, RA), (B0, B1, RB), (C0, C1, RC), (D0, D1, RD) = (
        _fit(term, s, rates, grows) for term, grows in zip(terms, growing, strict=True)
    )
    if np.any(B1) or np.any(D1):
        raise PhysicsError("a control term growing with frequency has no proper state space",
                           field="model")  # fmt: skip
    # Lag states of the states' columns (w) and of the inputs' (v) that any residue uses.
    w = [(k, j) for k in range(rates.size) for j in range(len(STATES))
         if _used(RA[k][:, j], A0) or _used(RC[k][:, j], C0)]  # fmt: skip
    v = [(k, j) for k in range(rates.size) for j in range(len(INPUTS))
         if _used(RB[k][:, j], B0) or _used(RD[k][:, j], D0)]  # fmt: skip
    n, nw, nv = len(STATES), len(w), len(v)
    # E x' = A0 x + sum R w + B0 u + sum P v, with E = I - A1 (beta' terms).
    right = np.zeros((n, n + nw + nv))
    right[:, :n] = A0
    for i, (k, j) in enumerate(w):
        right[:, n + i] = RA[k][:, j]
    for i, (k, j) in enumerate(v):
        right[:, n + nw + i] = RB[k][:, j]
    solve = np.linalg.inv(np.eye(n) - A1)
    A = np.zeros((n + nw + nv, n + nw + nv))
    A[:n] = solve @ right
    B = np.zeros((n + nw + nv, len(INPUTS)))
    B[:n] = solve @ B0
    for i, (k, j) in enumerate(w):
        A[n + i, n + i], A[n + i, j] = -rates[k], 1.0
    for i, (k, j) in enumerate(v):
        A[n + nw + i, n + nw + i], B[n + nw + i, j] = -rates[k], 1.0
    # y = C0 x + C1 x' + sum S w + D0 u + sum Q v.
    C = np.zeros((C0.shape[0], n + nw + nv))
    C[:, :n] = C0
    for i, (k, j) in enumerate(w):
        C[:, n + i] = RC[k][:, j]
    for i, (k, j) in enumerate(v):
        C[:, n + nw + i] = RD[k][:, j]
    D = D0 + C1 @ B[:n]
    C = C + C1 @ A[:n]
    names = (*STATES, *(f"{STATES[j]}_lag_{k + 1}" for k, j in w),
             *(f"{INPUTS[j]}_lag_{k + 1}" for k, j in v))  # fmt: skip
    return (A, B, C, D), names


def _fit(
    term: np.ndarray, s: np.ndarray, rates: np.ndarray, grows: bool
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """``M_0``, ``M_1`` and the residues ``R_k`` of ``term(s)`` (shape ``(rows, cols, n)``) by
    linear least squares on its real and imaginary parts, columns of the basis scaled to unit
    norm. Entries constant over the band (within ``NEGLIGIBLE``) are kept exactly, with no
    residue: only the others are fitted."""
    shape = term.shape[:2]
    data = term.reshape(-1, s.size)
    scale = max(float(np.max(np.abs(data), initial=0.0)), 1.0)
    varies = np.max(np.abs(data - data[:, :1]), axis=1) > NEGLIGIBLE * scale
    coefficients = np.zeros((2 + rates.size, data.shape[0]))
    coefficients[0] = data[:, 0].real
    if varies.any():
        lags = [1.0 / (s + a) for a in rates]
        zero = [0 * s for _ in rates]
        linear = s if grows else 0 * s
        # An entry exactly linear in s (beta' derivatives) needs no lag: try that first.
        for basis in ([np.ones_like(s), *zero, linear], [np.ones_like(s), *lags, linear]):
            solution, worst = _least_squares(np.stack(basis, axis=1), data[varies])
            if worst <= NEGLIGIBLE * scale:
                break
        coefficients[:, varies] = solution
    M0 = coefficients[0].reshape(shape)
    residues = [coefficients[1 + k].reshape(shape) for k in range(rates.size)]
    return M0, coefficients[-1].reshape(shape), residues


def _least_squares(matrix: np.ndarray, data: np.ndarray) -> tuple[np.ndarray, float]:
    """Real coefficients of ``matrix`` (``(n, basis)``, complex) fitting each row of ``data``
    (``(entries, n)``) on its real and imaginary parts, and the largest misfit. The basis's
    columns are scaled to unit norm (a zero column gets a zero coefficient)."""
    stacked = np.concatenate([matrix.real, matrix.imag])
    norms = np.linalg.norm(stacked, axis=0)
    norms = np.where(norms > 0, norms, 1.0)
    target = np.concatenate([data.real.T, data.imag.T])
    solution = np.linalg.lstsq(stacked / norms, target, rcond=None)[0] / norms[:, None]
    worst = float(np.max(np.abs(matrix @ solution - data.T), initial=0.0))
    return solution, worst


def _used(column: np.ndarray, reference: np.ndarray) -> bool:
    scale = max(float(np.max(np.abs(reference), initial=0.0)), 1.0)
    return bool(np.max(np.abs(column), initial=0.0) > NEGLIGIBLE * scale)


def _worst_error(fitted: np.ndarray, exact: np.ndarray) -> tuple[float, float]:
    """The largest magnitude error, dB, and phase error, deg, of ``fitted`` against ``exact``
    (both ``(5, 2, n)``) where ``|exact|`` is within ``SIGNIFICANT_DB`` of its pair's peak."""
    peak = np.max(np.abs(exact), axis=-1, keepdims=True)
    counted = (np.abs(exact) > 10 ** (SIGNIFICANT_DB / 20) * peak) & (peak > 0)
    if not counted.any():
        return 0.0, 0.0
    ratio = fitted[counted] / exact[counted]
    return (float(np.max(np.abs(20 * np.log10(np.abs(ratio))))),
            float(np.max(np.abs(np.angle(ratio, deg=True)))))  # fmt: skip

"""Design the next manoeuvre: orthogonal multisines whose power is placed where the model's
Fisher information most reduces the Cramer-Rao bounds of the parameters to be resolved.

The record is one period ``T = N / f_s`` of a periodic input, measured with white noise of
standard deviation ``sigma_c`` on each output ``c``. At a DFT bin ``k`` the outputs are
``Y_ck = sum_i T_ci(j omega_k) U_ik + V_ck``, with ``Re V`` and ``Im V`` independent, each of
variance ``N sigma_c^2 / 2``. The Fisher information of the parameters ``theta`` is then

    M = (2 / N) sum_k sum_c Re(g_ck^H g_ck) / sigma_c^2,   g_ck = sum_i dT_ci/dtheta U_ik,

(equal, by Parseval, to the time-domain ``sum_t dy/dtheta^T dy/dtheta / sigma^2`` of the
periodic steady state) and the Cramer-Rao bound is ``M^-1``. With orthogonal multisines each
bin belongs to one input, so ``M = sum_k w_k M_k`` is linear in the share ``w_k`` of an input's
power at its harmonic ``k``. The shares minimise the sum of squared relative bounds
``sum_p (M^-1)_pp / theta_p^2`` (A-optimality on relative errors; ``theta_p = 0`` counts as 1),
with a floor of :data:`FLAT_SHARE` of the flat spectrum, by the multiplicative algorithm
``w_k <- w_k d_k^(1/2) / sum_j w_j d_j^(1/2)``, ``d_k = tr(W M^-1 M_k M^-1)`` (Silvey,
Titterington and Torsney 1978; monotonic for this criterion, Yu 2010).

References
----------
E. A. Morelli, "Multiple input design for real-time parameter estimation in the frequency
domain", 13th IFAC Symposium on System Identification, Rotterdam, 2003.
V. Klein and E. A. Morelli, *Aircraft System Identification*, AIAA, 2006, ch. 9.
S. D. Silvey, D. M. Titterington, B. Torsney, "An algorithm for optimal designs on a finite
design space", Comm. Statistics A 7 (1978) 1379-1389.
Y. Yu, "Monotonic convergence of a general algorithm for computing optimal designs", Annals
of Statistics 38 (2010) 1593-1606.
"""

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from app.identification.fit import sandwich
from app.identification.jacobian import log_response_derivatives
from app.identification.orthogonal_multisine import (
    interleaved_harmonics,
    low_peak_phases,
    relative_peak_factor,
    schroeder_phases,
    synthesise,
)
from app.identification.signals import chirp, sample_count
from app.physics.channels import INPUTS, OUTPUTS, PAIRS
from app.physics.errors import ParameterError, PhysicsError
from app.physics.model import LateralModel
from app.physics.modes import modes
from app.physics.simulation import simulate

FLAT_SHARE = 0.3
"""Share of each input's power spread evenly over all its harmonics, whatever the optimum: an
optimal design for the assumed model concentrates its power on a few harmonics, which leaves
the frequency response unmeasured between them and the design fragile if the model is wrong."""

POWER_ITERATIONS = 2000
"""Most iterations of the multiplicative algorithm ..."""

POWER_TOLERANCE = 1e-9
"""... which stops when the criterion falls by less than this fraction in one iteration."""

MAX_LEAD_IN_PERIODS = 1e9
"""Cap of the lead-in count, only so that a root at 0 (an infinite time constant) gives a
number: any lead-in near it exceeds MAX_SYNTHESIS_SAMPLES and is refused."""

LEAD_IN_TIME_CONSTANTS = 3.0
"""Lead-in flown before the record, in time constants of the model's slowest stable mode: its
transient from trim is then down to ``exp(-3) = 5 %`` in the record, which the bounds take as
the periodic steady state. One period is not enough for a slow spiral: the t6texan2's (25 s)
left 30 % of its transient in the second of two 30 s periods, and its fit of the noise-free
JSBSim flight was off by up to 13.7 predicted bounds (5.5 with three lead-in periods)."""

LIMITED = ("beta", "p", "r", "phi")
"""Outputs whose peak may be limited: sideslip and bank (rad), roll and yaw rate (rad/s)."""


@dataclass(frozen=True)
class Excitation:
    """One candidate manoeuvre and what it is predicted to give.

    Attributes
    ----------
    inputs : ``(2, N)``: ``delta_a``, ``delta_r``, rad, one period (a surface not flown is 0)
    scale : factor applied to the requested amplitudes to keep within the response limits
        (1 when none would be exceeded)
    limited_by : the output whose limit set ``scale``; None when ``scale`` is 1
    peaks : output -> largest ``|x|`` over the lead-in and the record flown from trim
        (:func:`lead_in`), in the output's unit (rad, rad/s), after scaling
    std : parameter -> predicted standard deviation ``sqrt((M^-1)_pp)``, parameter's unit;
        None when the record does not determine it
    """

    inputs: np.ndarray
    scale: float
    limited_by: str | None
    peaks: dict[str, float]
    std: dict[str, float | None]


@dataclass(frozen=True)
class LeadIn:
    """What the record's periodic steady state waits for.

    Attributes
    ----------
    periods : periods flown from trim before the recorded one, at least 1
    mode : name of the model's slowest stable mode (:func:`~app.physics.modes.modes`); None
        when it has none
    time_constant_s : that mode's ``-1 / Re(lambda)``, s; 0 when it has none
    """

    periods: int
    mode: str | None
    time_constant_s: float


@dataclass(frozen=True)
class InputDesign:
    """The designed orthogonal multisines beside a linear chirp of the same length and peak.

    Attributes
    ----------
    sample_rate : Hz; sample ``i`` is at ``t = i / sample_rate``
    lead_in : the periods flown from trim before the one recorded (:func:`lead_in`)
    harmonics : input -> its DFT bins ``k`` (frequency ``2 pi k sample_rate / N`` rad/s)
    power : input -> share of its power at each harmonic (sums to 1)
    relative_peak_factor : input -> that of the design's signal
    schroeder_peak_factor : input -> that of the same spectrum with Schroeder's phases
    design, chirp : the two manoeuvres (:class:`Excitation`)
    """

    sample_rate: float
    lead_in: LeadIn
    harmonics: dict[str, np.ndarray]
    power: dict[str, np.ndarray]
    relative_peak_factor: dict[str, float]
    schroeder_peak_factor: dict[str, float]
    design: Excitation
    chirp: Excitation

    def omega(self, surface: str) -> np.ndarray:
        """The harmonics of ``surface`` in rad/s."""
        n = self.design.inputs.shape[1]
        return np.asarray(2.0 * np.pi * self.sample_rate * self.harmonics[surface] / n)


def design_inputs(
    model: LateralModel,
    names: Sequence[str],
    inputs: Sequence[str],
    *,
    duration: float,
    sample_rate: float,
    amplitude: Mapping[str, float],
    band: tuple[float, float],
    limits: Mapping[str, float],
    noise_std: Mapping[str, float],
) -> InputDesign:
    """Orthogonal optimised multisines for ``inputs`` resolving the parameters ``names``.

    Parameters
    ----------
    model : the model the design is for (its values are the assumed truth)
    names : parameters to resolve (as in :meth:`LateralModel.parameter_values`)
    inputs : surfaces flown, among :data:`~app.physics.channels.INPUTS`
    duration : record length, one period, s
    sample_rate : Hz
    amplitude : surface -> peak deflection, rad
    band : ``(low, high)`` of the candidate harmonics, rad/s
    limits : output of :data:`LIMITED` -> largest ``|x|`` allowed, rad or rad/s
    noise_std : measured output -> its white noise's standard deviation, output's unit

    Raises
    ------
    SignalError
        At ``duration_s`` or ``band_rad_s`` when the record holds too few harmonics.
    ParameterError
        At ``free`` when a parameter is not determined by the inputs and outputs at all.
    """
    n = sample_count(duration, sample_rate)
    theta = np.array([model.parameter_values()[name] for name in names])
    bins = dict(zip(inputs, interleaved_harmonics(band, n, sample_rate, len(inputs)), strict=True))
    channels = [c for c in OUTPUTS if c in noise_std]
    per_bin = {
        i: _per_harmonic(model, names, theta, i, bins[i], n, sample_rate, noise_std, channels)
        * amplitude[i] ** 2
        for i in inputs
    }
    power = optimal_power(per_bin, _weights(theta), names)
    amplitudes = {i: np.sqrt(power[i]) for i in inputs}
    u = np.zeros((len(INPUTS), n))
    schroeder = {}
    for i in inputs:
        a = amplitudes[i]
        signal = synthesise(n, bins[i], a, low_peak_phases(n, bins[i], a))
        u[INPUTS.index(i)] = signal * (amplitude[i] / np.max(np.abs(signal)))
        schroeder[i] = relative_peak_factor(synthesise(n, bins[i], a, schroeder_phases(a**2)))
    swept = np.zeros((len(INPUTS), n))
    for rank, i in enumerate(inputs):  # the first input sweeps up, the second down
        sweep = chirp(amplitude[i], band, duration, sample_rate, sweep="linear")
        swept[INPUTS.index(i)] = sweep if rank % 2 == 0 else sweep[::-1]
    settling = lead_in(model, duration)
    excite = (model, names, theta, sample_rate, limits, noise_std, channels, settling.periods)
    return InputDesign(
        sample_rate=sample_rate,
        lead_in=settling,
        harmonics=bins,
        power=power,
        relative_peak_factor={i: relative_peak_factor(u[INPUTS.index(i)]) for i in inputs},
        schroeder_peak_factor=schroeder,
        design=_excitation(u, *excite),
        chirp=_excitation(swept, *excite),
    )


def lead_in(model: LateralModel, duration: float) -> LeadIn:
    """The lead-in before a record of ``duration`` s: :data:`LEAD_IN_TIME_CONSTANTS` time
    constants of the model's slowest stable mode, in whole periods, at least one. An unstable
    mode has no steady state to wait for and is left out."""
    stable = [m for m in modes(model) if np.isfinite(m.eigenvalue) and m.eigenvalue.real < 0.0]
    if not stable:
        return LeadIn(1, None, 0.0)
    slowest = max(stable, key=lambda m: -1.0 / m.eigenvalue.real)
    tau = -1.0 / slowest.eigenvalue.real
    periods = min(LEAD_IN_TIME_CONSTANTS * tau / duration, MAX_LEAD_IN_PERIODS)  # tau may be inf
    return LeadIn(max(1, math.ceil(periods)), slowest.name, tau)


def _per_harmonic(
    model: LateralModel,
    names: Sequence[str],
    theta: np.ndarray,
    surface: str,
    bins: np.ndarray,
    n: int,
    sample_rate: float,
    noise_std: Mapping[str, float],
    channels: Sequence[str],
) -> np.ndarray:
    """``M_k`` per unit squared peak of ``surface``'s cosine at each of its ``bins``: shape
    ``(K, P, P)``, ``(N / 2) sum_c Re(dT_c^H dT_c) / sigma_c^2`` (``|U_k| = N a_k / 2``)."""
    omega = 2.0 * np.pi * sample_rate * bins / n
    dT = _response_derivatives(model, names, theta, surface, omega, channels)  # (P, C, K)
    inverse_variance = np.array([noise_std[c] ** -2.0 for c in channels])
    return np.asarray(0.5 * n * np.einsum("pck,qck,c->kpq", dT.conj(), dT, inverse_variance).real)


def _response_derivatives(
    model: LateralModel,
    names: Sequence[str],
    theta: np.ndarray,
    surface: str,
    omega: np.ndarray,
    channels: Sequence[str],
) -> np.ndarray:
    """``dT_c / dtheta_p`` of ``surface``'s responses at ``omega``: shape ``(P, C, n)``, from the
    log-response derivatives (``dT = T d ln T``)."""
    pairs = np.array([PAIRS.index(f"{c}/{surface}") for c in channels])
    log_T, derivatives = log_response_derivatives(model, omega, names, theta, pairs)
    dT: np.ndarray = np.exp(log_T) * derivatives
    if not np.all(np.isfinite(dT)):
        raise PhysicsError(
            f"the model's responses to {surface} are not finite and nonzero at every designed "
            "frequency (no control power, or a pole on a harmonic)",
            field="model",
        )
    return dT


def information(
    model: LateralModel,
    names: Sequence[str],
    theta: np.ndarray,
    u: np.ndarray,
    sample_rate: float,
    noise_std: Mapping[str, float],
    channels: Sequence[str],
) -> np.ndarray:
    """The Fisher information ``M`` (module docstring) of one period ``u`` (``(2, N)``, rad) of
    a periodic input, measured on ``channels``: ``(P, P)``, per unit of the parameters squared.

    Every bin below Nyquist where some input has power enters (all of a chirp's).
    """
    n = u.shape[1]
    U = np.fft.rfft(u, axis=1)[:, 1 : (n + 1) // 2]
    excited = np.flatnonzero(np.any(np.abs(U) > 1e-12 * np.abs(U).max(), axis=0))
    omega = 2.0 * np.pi * sample_rate * (excited + 1) / n
    g = np.sum(
        [
            _response_derivatives(model, names, theta, surface, omega, channels) * U[i, excited]
            for i, surface in enumerate(INPUTS)
            if np.any(u[i])
        ],
        axis=0,
    )
    inverse_variance = np.array([noise_std[c] ** -2.0 for c in channels])
    return np.asarray((2.0 / n) * np.einsum("pck,qck,c->pq", np.conj(g), g, inverse_variance).real)


def predicted_std(names: Sequence[str], information: np.ndarray) -> dict[str, float | None]:
    """``sqrt((M^-1)_pp)`` per parameter; None where ``M`` does not determine it."""
    covariance = sandwich(information, information)  # M^-1 M M^-1 = M^-1, NaN if undetermined
    return {
        name: float(np.sqrt(v)) if np.isfinite(v) else None
        for name, v in zip(names, np.diag(covariance), strict=True)
    }


def _weights(theta: np.ndarray) -> np.ndarray:
    """``1 / theta_p^2`` of the relative criterion; 1 for a parameter at 0."""
    scale = np.where(theta == 0, 1.0, np.abs(theta))
    return scale**-2.0


def optimal_power(
    per_bin: Mapping[str, np.ndarray], weights: np.ndarray, names: Sequence[str]
) -> dict[str, np.ndarray]:
    """Each input's share of power per harmonic minimising ``sum_p W_p (M^-1)_pp`` (module
    docstring), with at least :data:`FLAT_SHARE` spread flat.

    Parameters
    ----------
    per_bin : input -> ``(K_i, P, P)`` information of each harmonic at the input's whole power
    weights : ``W_p``, per unit of each parameter squared
    names : the parameters, for the error naming those not determined

    Raises
    ------
    ParameterError
        At ``free``, when even the flat spectrum leaves a parameter undetermined.
    """
    flat = {i: np.full(m.shape[0], 1.0 / m.shape[0]) for i, m in per_bin.items()}
    undetermined = [
        name for name, std in predicted_std(names, _total(per_bin, flat)).items() if std is None
    ]
    if undetermined:
        raise ParameterError(
            f"{undetermined} are not determined by the inputs {list(per_bin)} and the measured "
            "outputs (their information is zero or aliased): fly the input they need, measure "
            "more outputs, or leave them out of free",
            field="free",
        )
    share = dict(flat)
    last = np.inf
    for _ in range(POWER_ITERATIONS):
        power = {i: FLAT_SHARE * flat[i] + (1.0 - FLAT_SHARE) * share[i] for i in per_bin}
        inverse = np.linalg.inv(_total(per_bin, power))
        criterion = float(np.sum(weights * np.diag(inverse)))
        if last - criterion <= POWER_TOLERANCE * criterion:
            break
        last = criterion
        gradient = inverse @ np.diag(weights) @ inverse
        for i, m in per_bin.items():
            d = np.sqrt(np.maximum(np.einsum("pq,kqp->k", gradient, m), 0.0))
            share[i] = share[i] * d / np.sum(share[i] * d)
    return {i: FLAT_SHARE * flat[i] + (1.0 - FLAT_SHARE) * share[i] for i in per_bin}


def _total(per_bin: Mapping[str, np.ndarray], power: Mapping[str, np.ndarray]) -> np.ndarray:
    """``sum_i sum_k w_ik M_ik``."""
    return np.asarray(
        np.sum([np.einsum("k,kpq->pq", power[i], m) for i, m in per_bin.items()], axis=0)
    )


def _excitation(
    u: np.ndarray,
    model: LateralModel,
    names: Sequence[str],
    theta: np.ndarray,
    sample_rate: float,
    limits: Mapping[str, float],
    noise_std: Mapping[str, float],
    channels: Sequence[str],
    periods: int,
) -> Excitation:
    """``u`` scaled into the response limits, its excursions (``periods`` of lead-in and the
    record, flown from trim) and its predicted bounds.

    The model is linear in the inputs: every excursion scales with them, so one simulation at
    the requested amplitudes gives the largest scale that keeps every limit.
    """
    flown = simulate(model, 1.0 / sample_rate, np.tile(u, periods + 1)).outputs
    peaks = {c: float(np.max(np.abs(flown[OUTPUTS.index(c)]))) for c in LIMITED}
    ratios = {c: limits[c] / peaks[c] for c in limits if peaks[c] > limits[c]}
    limited_by = min(ratios, key=ratios.__getitem__) if ratios else None
    scale = ratios[limited_by] if limited_by else 1.0
    u = u * scale
    M = information(model, names, theta, u, sample_rate, noise_std, channels)
    return Excitation(
        inputs=u,
        scale=scale,
        limited_by=limited_by,
        peaks={c: v * scale for c, v in peaks.items()},
        std=predicted_std(names, M),
    )

"""Synthetic measurements from a truth model: frequency responses with H1-like scatter, and time
histories computed exactly as periodic steady states.

Both are reproducible: every random number comes from ``numpy.random.default_rng(seed)``, drawn
in a fixed order (channels in ``beta, p, r, phi`` order), so one seed gives one data set.
"""

from collections.abc import Mapping, Sequence
from typing import Literal

import numpy as np

from app.identification.measurement import (
    ChannelMeasurement,
    FrequencyMeasurement,
    TimeRecord,
    h1_relative_error,
)
from app.identification.signals import SignalError
from app.physics.channels import INPUTS, OUTPUTS, PAIRS, STATES, pair_name
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel

MIN_MODEL_COHERENCE = 1e-3
"""Floor of the output-noise coherence model (keeps ``exp(eps (a + j b))`` finite)."""


def _check_channels(channels: Sequence[str], *, pairs: bool) -> tuple[str, ...]:
    """Requested channels in :data:`PAIRS` order; raise on unknown, duplicated or none.

    ``pairs``: channel names of a frequency response (``"beta"``, ``"ay/delta_r"``); else
    output names of a time history (``OUTPUTS``)."""

    def known(c: str) -> bool:
        if not pairs:
            return c in OUTPUTS
        try:
            return pair_name(c) in PAIRS
        except ValueError:
            return False

    canonical = [pair_name(c) if known(c) else c for c in channels]
    if not all(map(known, channels)) or not channels or len(set(canonical)) != len(canonical):
        allowed = "<output>/<input> pairs or bare outputs of" if pairs else "names among"
        raise SignalError(
            f"channels must be distinct {allowed} {OUTPUTS}, got {list(channels)}",
            field="channels",
        )
    return tuple(sorted(channels, key=lambda c: PAIRS.index(pair_name(c))))


def noisy_frequency_response(
    model: LateralModel,
    omega: np.ndarray,
    coherence: float | np.ndarray | Mapping[str, float | np.ndarray],
    averages: float,
    seed: int,
    *,
    channels: Sequence[str] = STATES,
    coherence_model: Literal["given", "output_noise"] = "given",
) -> FrequencyMeasurement:
    """A frequency-response measurement of ``model`` with the random error of an H1 estimate.

    Parameters
    ----------
    model : the truth
    omega : frequencies, rad/s, positive and strictly increasing
    coherence : magnitude-squared coherence in (0, 1]: one number, one value per frequency,
        or a mapping channel -> either
    averages : number of independent averages ``n_d`` (>= 1)
    seed : seed of ``numpy.random.default_rng``
    channels : which pairs to return (``"beta"``: the aileron's; ``"ay/delta_r"``); default
        the aileron responses of the states
    coherence_model : ``"given"``: ``coherence`` is used as it is; ``"output_noise"``: it is
        each channel's peak coherence, falling where ``|T|`` is small
        (:func:`output_noise_coherence`)

    Returns
    -------
    FrequencyMeasurement with the coherence used and ``averages``

    Raises
    ------
    SignalError
        at ``channels``, ``averages`` or ``coherence``
    PhysicsError
        at ``model``, when a requested channel of the truth is zero or not finite somewhere
    SingularFrequencyError
        when a frequency lands on a pole of the truth

    Notes
    -----
    ``T_meas = T exp(eps (a + j b))`` with ``a, b ~ N(0, 1)`` independent and
    ``eps = sqrt(1 - gamma^2) / (|gamma| sqrt(2 n_d))`` (``h1_relative_error``): ``ln|T|`` and
    the phase (rad) each scatter with standard deviation ``eps``, i.e. ``8.686 eps`` dB and
    ``57.3 eps`` deg. For each channel in state order, ``a`` then ``b`` are drawn.
    """
    names = _check_channels(channels, pairs=True)
    if not (np.isfinite(averages) and averages >= 1):
        raise SignalError(f"averages must be >= 1, got {averages}", field="averages")
    omega = np.asarray(omega, dtype=float)
    truth = model.frequency_response(omega).reshape(len(PAIRS), -1)
    rng = np.random.default_rng(seed)
    measured = {}
    for name in names:
        exact = truth[PAIRS.index(pair_name(name))]
        if not np.all(np.isfinite(exact) & (exact != 0)):
            raise PhysicsError(
                f"the {name} response of the truth is not finite and nonzero (a channel without "
                "control power, or values that overflow double precision)",
                field="model",
            )
        gamma2 = _coherence_of(coherence, name, omega.size)
        if coherence_model == "output_noise":
            gamma2 = output_noise_coherence(exact, gamma2)
        eps = h1_relative_error(gamma2, averages)
        a, b = rng.standard_normal(omega.size), rng.standard_normal(omega.size)
        response = exact * np.exp(eps * (a + 1j * b))
        measured[name] = ChannelMeasurement(response=response, coherence=gamma2)
    return FrequencyMeasurement(omega=omega, channels=measured, averages=float(averages))


def _coherence_of(
    coherence: float | np.ndarray | Mapping[str, float | np.ndarray], channel: str, n: int
) -> np.ndarray:
    """The coherence of ``channel`` on ``n`` points; raise unless every value is in (0, 1]."""
    field = "coherence"
    if isinstance(coherence, Mapping):
        if channel not in coherence:
            raise SignalError(f"coherence gives no value for channel {channel!r}", field=field)
        coherence, field = coherence[channel], f"coherence.{channel}"
    values = np.asarray(coherence, dtype=float)
    if values.ndim > 1 or values.size not in (1, n):
        raise SignalError(
            f"{field} must be one number or {n} values (one per frequency), got shape "
            f"{values.shape}",
            field=field,
        )
    if not np.all((values > 0) & (values <= 1)):
        raise SignalError(
            f"{field} must be in (0, 1], got {values.min()}..{values.max()}", field=field
        )
    return np.broadcast_to(values, (n,)).copy()


def output_noise_coherence(response: np.ndarray, peak: float | np.ndarray) -> np.ndarray:
    """Coherence of a channel measured with white output noise under a flat input spectrum.

    Parameters
    ----------
    response : the channel's true ``x / delta_a`` at each frequency
    peak : coherence in (0, 1] where ``|response|`` is largest: one number (or equal values)

    Returns
    -------
    gamma^2 at each frequency, in [MIN_MODEL_COHERENCE, peak]

    Notes
    -----
    With noise ``n`` on the output only, ``gamma^2 = 1 / (1 + G_nn / (|T|^2 G_xx))`` (Bendat
    and Piersol, *Random Data*, sec. 9.2.3). With ``G_nn / G_xx`` constant this is
    ``|T|^2 / (|T|^2 + k^2)``, ``k^2 = max|T|^2 (1 - peak) / peak``: the coherence drops where
    the response is small relative to its peak (anti-resonances, roll-off). It is floored at
    ``MIN_MODEL_COHERENCE``, far below the 0.6 under which comparisons drop a point, so that
    the random error stays finite.
    """
    peak = np.asarray(peak, dtype=float)
    if np.ptp(peak) > 0:
        raise SignalError(
            "with coherence_model 'output_noise', the coherence is one peak value per channel",
            field="coherence",
        )
    magnitude2 = np.abs(response) ** 2
    floor = np.max(magnitude2) * (1.0 - peak.flat[0]) / peak.flat[0]
    return np.asarray(np.maximum(magnitude2 / (magnitude2 + floor), MIN_MODEL_COHERENCE))


def periodic_response(
    model: LateralModel, delta_a: np.ndarray, sample_rate: float, *, surface: str = "delta_a"
) -> np.ndarray:
    """The periodic steady-state response of ``model`` to one period of a periodic input.

    Parameters
    ----------
    model : any lateral model, rational or not (e.g. the seed's unsteady model, eq. 14)
    delta_a : one period of the input, rad, ``N`` uniform samples, zero mean
    sample_rate : Hz
    surface : the input that moves, ``"delta_a"`` or ``"delta_r"`` (the other is held)

    Returns
    -------
    x : shape ``(5, N)``, ``OUTPUTS``: ``beta`` (rad), ``p`` (rad/s), ``r`` (rad/s), ``phi``
        (rad), ``ay`` (ft/s^2, m/s^2 in SI)

    Notes
    -----
    On the DFT grid ``omega_k = 2 pi k sample_rate / N``, ``X_k = T(j omega_k) U_k``, then the
    inverse FFT: exact for an input that is the band-limited (trigonometric) interpolant of its
    samples, with no transient and no time-stepping error, for any ``T`` (no state-space form
    is needed). ``T(j 0)`` is infinite for ``phi`` (``1/s``) and the input has zero mean, so
    ``X_0 = 0``: each output is its zero-mean periodic part. The Nyquist bin (even ``N``) is
    made real, as a real signal's must be.
    """
    delta_a = np.asarray(delta_a, dtype=float)
    n = delta_a.size
    U = np.fft.rfft(delta_a)
    if abs(U[0]) > 1e-9 * np.sqrt(n) * np.max(np.abs(delta_a)):
        raise SignalError("delta_a must have zero mean (no DC component)", field="delta_a")
    omega = 2.0 * np.pi * sample_rate * np.arange(1, U.size) / n
    X = np.zeros((len(OUTPUTS), U.size), dtype=complex)
    X[:, 1:] = model.frequency_response(omega)[:, INPUTS.index(surface)] * U[1:]
    if n % 2 == 0:
        X[:, -1] = X[:, -1].real
    return np.fft.irfft(X, n=n, axis=-1)


def noisy_time_histories(
    model: LateralModel,
    delta_a: np.ndarray,
    sample_rate: float,
    noise_std: Mapping[str, float],
    seed: int,
    *,
    records: int = 1,
    channels: Sequence[str] = STATES,
    surface: str = "delta_a",
) -> list[TimeRecord]:
    """Manoeuvres of ``model`` flying a periodic input, with white sensor noise.

    Parameters
    ----------
    model : the truth
    delta_a : one period of the aileron input, rad (e.g. from :mod:`signals`), zero mean
    sample_rate : Hz
    noise_std : channel -> standard deviation of its additive Gaussian sensor noise, in the
        channel's unit (rad, rad/s, rad/s, rad); a channel absent is noise-free
    seed : seed of ``numpy.random.default_rng``
    records : number of manoeuvres; each repeats the input with new noise
    channels : which of ``beta, p, r, phi, ay`` to record (default the states)
    surface : the input flown, ``"delta_a"`` (default) or ``"delta_r"``; the record holds it
        and not the other (held at trim)

    Returns
    -------
    list of :class:`TimeRecord`, each one period of the periodic steady state
    (:func:`periodic_response`), as if the input had been flown periodically before the record
    began; record by record, then channel by channel in state order, ``N`` normals are drawn.
    """
    names = _check_channels(channels, pairs=False)
    for name, std in noise_std.items():
        if name not in OUTPUTS or not (np.isfinite(std) and std >= 0):
            raise SignalError(
                f"noise.{name} must be a channel of {OUTPUTS} with a finite std >= 0, got {std}",
                field=f"noise.{name}",
            )
    if records < 1:
        raise SignalError(f"records must be >= 1, got {records}", field="records")
    if surface not in INPUTS:
        raise SignalError(f"surface must be one of {INPUTS}, got {surface!r}", field="surface")
    x = periodic_response(model, delta_a, sample_rate, surface=surface)
    t = np.arange(delta_a.size) / sample_rate
    rng = np.random.default_rng(seed)
    signal = np.array(delta_a, dtype=float)
    return [
        TimeRecord(
            t=t,
            delta_a=signal if surface == "delta_a" else None,
            delta_r=signal if surface == "delta_r" else None,
            outputs={
                c: x[OUTPUTS.index(c)] + noise_std.get(c, 0.0) * rng.standard_normal(t.size)
                for c in names
            },
        )
        for _ in range(records)
    ]

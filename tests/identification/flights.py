"""Flight records of the whole-airframe light twin (``tests/reference.py``) simulated through an
independent reference, python-control, for the statistical checks of the estimator.

The aircraft is ``written_out_state_space(WHOLE_AIRFRAME)`` (states beta, p, r, phi; inputs
delta_a, delta_r; outputs beta, p, r, phi, ay), sampled at :data:`RATE_HZ` with the input held
over each sample (``control.c2d(..., "zoh")``) and flown by ``control.forced_response``. The
exact reference of data simulated so is the frequency response of the same discrete system,
``control.frequency_response`` (:func:`truth`). Its spiral mode diverges slowly (+0.0083 1/s,
a time constant of 120 s), so a one-shot record is never quite stationary and a periodic one
starts from its periodic state, not from a transient left to die out.

Input types, each a function of a random generator returning ``delta_a`` (rad) at 50 Hz:

- :func:`chirp`: one logarithmic sweep from 0.2 to 12 rad/s over 120 s, cosine-tapered over
  its first and last 6 s, with 5 s of trim before and after (130 s); the generator draws the
  amplitude (0.02 rad times U(0.7, 1.3)) and the sweep's start phase (U(0, 2 pi));
- :func:`multisine`: a Schroeder-phased multisine of the harmonics of 1/40 s in 0.4-10 rad/s
  (k = 3..63), repeated for 4 whole periods (160 s) of the periodic steady state (the periodic
  initial state is solved for); the generator draws the amplitude and where in its period the
  record starts (a circular shift);
- :func:`three_two_one_one`: 3-2-1-1 sequences (pulses of 3, 2, 1, 1 base widths, alternating
  sign) of base widths 1.0, 0.5 and 0.25 s in turn, separated by pauses, over 150 s; the
  generator draws each sequence's sign and amplitude (0.02 rad times U(0.7, 1.3)) and each
  pause (U(5, 9) s; the first start U(2, 4) s);
- :func:`doublets`: doublets (one width up, one down) of widths 2.0, 1.0, 0.5 and 0.25 s in
  turn, separated by pauses, over 150 s, drawn as for the 3-2-1-1 (pauses U(3, 7) s).

Output noise (:func:`flight`): Gaussian white noise of ``noise`` times each clean output's
standard deviation over the record (``NOISY`` = 5 %), independent between outputs and samples;
``CLEAN`` records have none.
"""

from collections.abc import Callable, Sequence

import control
import numpy as np

from app.identification.measurement import TimeRecord
from app.physics.channels import INPUTS, OUTPUTS, pair_name, split_pair
from tests.reference import WHOLE_AIRFRAME, written_out_state_space

RATE_HZ = 50.0
DT = 1.0 / RATE_HZ
AMPLITUDE = 0.02
"""Nominal peak deflection, rad (the system is linear: the amplitude only sets the scale)."""

NOISY = 0.05
CLEAN = 0.0

CHIRP_BAND = (0.2, 12.0)
CHIRP_SWEEP_S = 120.0
CHIRP_QUIET_S = 5.0
CHIRP_TAPER_S = 6.0

MULTISINE_PERIOD_S = 40.0
MULTISINE_BAND = (0.4, 10.0)
MULTISINE_PERIODS = 4

PULSE_RECORD_S = 150.0
THREE_TWO_ONE_ONE_BASES_S = (1.0, 0.5, 0.25)
DOUBLET_WIDTHS_S = (2.0, 1.0, 0.5, 0.25)


def airframe() -> control.StateSpace:
    """The whole-airframe light twin, continuous: inputs delta_a, delta_r; outputs beta, p, r,
    phi, ay."""
    return control.ss(*written_out_state_space(WHOLE_AIRFRAME))


def sampled_airframe() -> control.StateSpace:
    """Its exact discretisation for inputs held over each sample (zero-order hold)."""
    return control.c2d(airframe(), DT, "zoh")


SAMPLED = sampled_airframe()


def truth(omega: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """The sampled system's response at ``omega`` (rad/s) for the channels ``names`` (bare
    outputs are the aileron's), ``(len(names), n)`` complex."""
    response = control.frequency_response(SAMPLED, np.asarray(omega)).complex  # (5, 2, n)
    rows = []
    for name in names:
        output, input_name = split_pair(pair_name(name))
        rows.append(response[OUTPUTS.index(output), INPUTS.index(input_name)])
    return np.array(rows)


def _amplitude(rng: np.random.Generator) -> float:
    return AMPLITUDE * rng.uniform(0.7, 1.3)


def _samples(seconds: float) -> int:
    return int(round(seconds * RATE_HZ))


# -- input types ---------------------------------------------------------------------------------
def chirp(rng: np.random.Generator) -> np.ndarray:
    """One logarithmic sweep, 0.2 to 12 rad/s in 120 s, tapered, 5 s of trim either side."""
    n = _samples(CHIRP_SWEEP_S)
    t = np.arange(n) * DT
    w0, w1 = CHIRP_BAND
    rate = np.log(w1 / w0) / CHIRP_SWEEP_S
    phase = w0 * (np.exp(rate * t) - 1.0) / rate + rng.uniform(0.0, 2.0 * np.pi)
    taper = np.ones(n)
    m = _samples(CHIRP_TAPER_S)
    taper[:m] = 0.5 * (1.0 - np.cos(np.pi * np.arange(m) / m))
    taper[n - m :] = taper[:m][::-1]
    quiet = np.zeros(_samples(CHIRP_QUIET_S))
    return np.concatenate([quiet, _amplitude(rng) * taper * np.sin(phase), quiet])


def schroeder_period(rng: np.random.Generator) -> np.ndarray:
    """One period of the Schroeder multisine, shifted circularly by a random number of samples,
    peak ``AMPLITUDE`` times U(0.7, 1.3)."""
    n = _samples(MULTISINE_PERIOD_S)
    k = np.arange(n // 2 + 1)
    omega = 2.0 * np.pi * k / MULTISINE_PERIOD_S
    harmonics = k[(omega >= MULTISINE_BAND[0]) & (omega <= MULTISINE_BAND[1])]
    j = np.arange(1, harmonics.size + 1)
    t = np.arange(n) * DT
    phases = -np.pi * j * (j - 1) / harmonics.size
    u = np.sum(np.cos(np.outer(2.0 * np.pi * harmonics / MULTISINE_PERIOD_S, t) +
                      phases[:, None]), axis=0)  # fmt: skip
    u = np.roll(u, rng.integers(n))
    return _amplitude(rng) * u / np.max(np.abs(u))


def multisine(rng: np.random.Generator) -> np.ndarray:
    """:data:`MULTISINE_PERIODS` whole periods of :func:`schroeder_period`; :func:`flight`
    flies it from its periodic steady state."""
    return np.tile(schroeder_period(rng), MULTISINE_PERIODS)


def _pulse_train(
    rng: np.random.Generator,
    shapes: Sequence[Sequence[tuple[float, float]]],
    pause_s: tuple[float, float],
) -> np.ndarray:
    """Sequences of pulses ``(width s, sign)``, taking ``shapes`` in turn, each of a random
    sign and amplitude, separated by pauses of U(pause_s) s, until :data:`PULSE_RECORD_S`."""
    u = np.zeros(_samples(PULSE_RECORD_S))
    at = _samples(rng.uniform(2.0, 4.0))
    index = 0
    while True:
        shape = shapes[index % len(shapes)]
        length = sum(_samples(width) for width, _ in shape)
        if at + length > u.size - _samples(pause_s[0]):
            return u
        level = _amplitude(rng) * rng.choice([-1.0, 1.0])
        for width, sign in shape:
            u[at : at + _samples(width)] = sign * level
            at += _samples(width)
        at += _samples(rng.uniform(*pause_s))
        index += 1


def three_two_one_one(rng: np.random.Generator) -> np.ndarray:
    """3-2-1-1 sequences of base widths 1.0, 0.5 and 0.25 s in turn, pauses of 5-9 s."""
    shapes = [[(3 * b, 1.0), (2 * b, -1.0), (b, 1.0), (b, -1.0)] for b in THREE_TWO_ONE_ONE_BASES_S]
    return _pulse_train(rng, shapes, (5.0, 9.0))


def doublets(rng: np.random.Generator) -> np.ndarray:
    """Doublets of widths 2.0, 1.0, 0.5 and 0.25 s in turn, pauses of 3-7 s."""
    shapes = [[(w, 1.0), (w, -1.0)] for w in DOUBLET_WIDTHS_S]
    return _pulse_train(rng, shapes, (3.0, 7.0))


INPUT_TYPES: dict[str, Callable[[np.random.Generator], np.ndarray]] = {
    "chirp": chirp,
    "multisine": multisine,
    "3-2-1-1": three_two_one_one,
    "doublets": doublets,
}
PERIODIC = {"multisine": _samples(MULTISINE_PERIOD_S)}
"""Input types flown from their periodic steady state, and their periods in samples."""


# -- simulation ----------------------------------------------------------------------------------
def simulate(delta_a: np.ndarray, delta_r: np.ndarray, period: int | None = None) -> np.ndarray:
    """Outputs ``(5, N)`` of :data:`SAMPLED` flying the inputs from trim, or with ``period``
    (samples) from the periodic state ``x0 = (I - A^P)^-1 x_P`` of inputs that repeat every
    ``period`` samples (``x_P``: the state after one period from rest)."""
    u = np.vstack([delta_a, delta_r])
    t = np.arange(u.shape[1]) * DT
    x0 = np.zeros(SAMPLED.nstates)
    if period is not None:
        one = np.hstack([u[:, :period], np.zeros((2, 1))])
        after = control.forced_response(SAMPLED, t[: period + 1], one).states[:, -1]
        x0 = np.linalg.solve(np.eye(SAMPLED.nstates) - np.linalg.matrix_power(SAMPLED.A, period),
                             after)  # fmt: skip
    return control.forced_response(SAMPLED, t, u, X0=x0).outputs


def flight(
    kind: str, seed: int, noise: float, *, surface: str = "delta_a", outputs=OUTPUTS
) -> TimeRecord:
    """One record of input type ``kind`` on ``surface`` (the other held at trim), seed
    ``seed`` (its input draws; the noise draws from ``seed`` too, after them), with output
    noise of ``noise`` times each clean output's standard deviation."""
    rng = np.random.default_rng([seed, list(INPUT_TYPES).index(kind)])
    u = INPUT_TYPES[kind](rng)
    held = np.zeros(u.size)
    delta_a, delta_r = (u, held) if surface == "delta_a" else (held, u)
    y = simulate(delta_a, delta_r, PERIODIC.get(kind))
    t = np.arange(u.size) * DT
    measured = {}
    for i, name in enumerate(OUTPUTS):
        if name in outputs:
            measured[name] = y[i] + noise * np.std(y[i]) * rng.standard_normal(u.size)
    return TimeRecord(t, delta_a if surface == "delta_a" else None, measured,
                      delta_r if surface == "delta_r" else None)  # fmt: skip

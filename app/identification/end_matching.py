"""A whole record made exact for one transform with no window: a manoeuvre whose state settles
at its ends (at rest, or in a slow drift) has its ends joined by the line through them removed,
so that its periodic extension has no jump (:func:`end_matched`)."""

from collections.abc import Sequence

import numpy as np

from app.identification.measurement import TimeRecord
from app.physics.channels import STATES

REST_FRACTION = 0.02
"""The ends of a record that :func:`settled_outputs` looks at, as a fraction of its samples."""


REST_LEVEL = 0.1
"""An output has settled at a record's ends when its RMS about a straight line over each end
(:data:`REST_FRACTION` of the samples) is at most this fraction of its RMS over the record
about its starting level: whatever still oscillates there (a Dutch roll still ringing, noise)
then carries a tenth of the response's share of the record's transform at most."""


def settled(records: Sequence[TimeRecord]) -> bool:
    """True when the aircraft's state has settled at both ends of every record (see
    :data:`REST_LEVEL`): its measured state outputs (``beta, p, r, phi``; every output when it
    has none of them) keep close to a straight line there, at rest as after a manoeuvre flown
    from trim back to trim, or drifting slowly, as in a spiral. Such records' whole transforms,
    end-matched (:func:`end_matched`), need no window. A lateral acceleration, ``C x + D u``,
    follows the state but for its feedthrough of an input still moving at the end, which its
    end-matching averages out: it is not asked to settle."""
    for record in records:
        edge = max(2, int(REST_FRACTION * record.t.size))
        states = [name for name in record.outputs if name in STATES] or list(record.outputs)
        if not all(_settled(record.outputs[name], edge) for name in states):
            return False
    return True


def _settled(values: np.ndarray, edge: int) -> bool:
    """``values`` keep within :data:`REST_LEVEL` of their spread of a straight line over their
    first and last ``edge`` samples."""
    spread = np.sqrt(np.mean((values - np.mean(values[:edge])) ** 2))
    ends = np.concatenate([_about_line(values[:edge]), _about_line(values[-edge:])])
    return bool(np.sqrt(np.mean(ends**2)) <= REST_LEVEL * spread)


def _about_line(values: np.ndarray) -> np.ndarray:
    """``values`` less their least-squares straight line over their own samples."""
    n = np.arange(values.size) - (values.size - 1) / 2.0
    return np.asarray(values - np.mean(values) - n * (n @ values) / (n @ n))


def end_matched(record: np.ndarray, edge: int) -> np.ndarray:
    """A record's signals (``(signals, N)``, inputs and outputs alike) for its whole transform:
    each less the ramp ``z_0 + (z_N - z_0) n / N`` between its levels at the start and one
    sample past the end, each from the least-squares straight line over its first or last
    ``edge`` samples.

    Why the ramp: for ``x' = A x + B u``, ``y = C x + D u`` started at trim, the finite
    transform over ``[0, T]`` at its lines (``e^{-j w T} = 1``) is
    ``Y = H U - C (j w I - A)^-1 x(T)``: the state left at the end adds a transient. A ramp
    from 0 to ``z(T)`` transforms to ``-z(T) / (j w)``. Two ends of a manoeuvre, and their sum:

    - the state drifting in a slow mode (``|lambda| << w``, a spiral), the input back at trim:
      the transient is ``-y(T) / (j w - lambda)``, the output's ramp less
      ``lambda / (j w - lambda)`` of it (under 1 % at 0.4 rad/s for ``lambda = -0.003`` 1/s);
    - an input held at ``u(T)`` and the state at its equilibrium, ``x(T) = -A^-1 B u(T)``: the
      transient is ``(H(jw) - H(0)) u(T) / (j w)``, and with ``y(T) = H(0) u(T)`` the two
      ramps leave ``Y = H U`` exactly.

    The ramps also remove each signal's trim level, which keeps a record zero-padded to a
    longer one free of a step."""
    out = np.array(record, dtype=np.float64)
    n = out.shape[1]
    start = _line_at(out[:, :edge], -(edge - 1) / 2.0)  # at sample 0
    end = _line_at(out[:, -edge:], (edge + 1) / 2.0)  # at sample n, one past the last
    out -= start[:, None] + (end - start)[:, None] * (np.arange(n) / n)
    return out.astype(record.dtype)


def _line_at(values: np.ndarray, offset: float) -> np.ndarray:
    """Per row of ``values``, its least-squares straight line at ``offset`` samples from the
    middle of its samples."""
    k = np.arange(values.shape[1]) - (values.shape[1] - 1) / 2.0
    return np.asarray(np.mean(values, axis=1) + offset * (values @ k) / (k @ k))

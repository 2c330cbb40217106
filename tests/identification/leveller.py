"""Rudder sweeps flown with a wings-leveller on the aileron, made with the service's own
simulator (:func:`app.physics.simulation.exact_response`) on the loop closed in state space:
``delta_a = -K y``, so ``x' = (A - B_a K C) x + (B_r - B_a K D_r) delta_r``. The frequency
domain's ``close_loop`` is not used to make them."""

import numpy as np

from app.identification.measurement import TimeRecord
from app.identification.signals import chirp
from app.physics.channels import OUTPUTS
from app.physics.closed_loop import Feedback
from app.physics.model import LateralModel
from app.physics.simulation import exact_response
from app.physics.state_space import StateSpace, realise

RATE = 50.0  # Hz
LEVELLER = Feedback(k_p=0.2, k_phi=0.5)
"""``delta_a = -0.5 phi - 0.2 p`` (rad per rad, rad per rad/s), a wings-leveller of the kind
tests/identification/test_output_error.py flies."""
SWEEP = (0.3, 10.0)  # rad/s: the rudder chirp's band
SWEEP_S = 60.0  # s: the chirp's length; 2 s of trim before, 8 s after for the loop to settle
AMPLITUDE = 0.05  # rad of rudder


def closed_system(model: LateralModel, feedback: Feedback) -> StateSpace:
    """The loop closed on ``realise(model)``: outputs ``beta, p, r, phi, ay``; inputs an
    aileron disturbance ``d`` (rad, added to the feedback's command: ``delta_a = -K y + d``)
    and ``delta_r``."""
    s = realise(model)
    k = feedback.row[None, :]  # (1, 5)
    assert not np.any(k @ s.D[:, [0]]), "the feedback has no direct path from the aileron"
    b_a, d_a = s.B[:, [0]], s.D[:, [0]]
    A = s.A - b_a @ k @ s.C
    B = np.hstack([b_a, s.B[:, [1]] - b_a @ k @ s.D[:, [1]]])
    C = s.C - d_a @ k @ s.C
    D = np.hstack([d_a, s.D[:, [1]] - d_a @ k @ s.D[:, [1]]])
    return StateSpace(A, B, C, D, s.states)


def leveller_record(
    model: LateralModel,
    feedback: Feedback = LEVELLER,
    *,
    noise: dict[str, float] | None = None,
    surface_noise: float = 0.0,
    trim: tuple[float, float] = (0.0, 0.0),
    seed: int = 0,
) -> TimeRecord:
    """A rudder chirp over :data:`SWEEP` flown with ``feedback``, from trim to rest.

    ``noise`` per output (its unit) is white noise of the sensors, which the leveller reads
    too: ``delta_a = -K (y + n)``, flown through the loop as the disturbance ``-K n``;
    ``surface_noise`` (rad) is white noise of the surface measurements only; ``trim`` (rad)
    the surfaces' trim deflections."""
    quiet = np.zeros(int(2 * RATE))
    rudder = np.concatenate([quiet, chirp(AMPLITUDE, SWEEP, SWEEP_S, RATE), *[quiet] * 4])
    t = np.arange(rudder.size) / RATE
    rng = np.random.default_rng(seed)
    sensed = np.stack([(noise or {}).get(o, 0.0) * rng.standard_normal(t.size) for o in OUTPUTS])
    disturbance = -feedback.row @ sensed
    y = exact_response(closed_system(model, feedback), 1.0 / RATE,
                       np.stack([disturbance, rudder]), "foh")  # fmt: skip
    measured = y + sensed
    aileron = -feedback.row @ measured
    return TimeRecord(
        t,
        aileron + trim[0] + surface_noise * rng.standard_normal(t.size),
        {o: measured[k] for k, o in enumerate(OUTPUTS)},
        delta_r=rudder + trim[1] + surface_noise * rng.standard_normal(t.size),
    )

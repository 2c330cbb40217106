"""The lateral model with its aileron loop closed by a state feedback (a wings-leveller).

A rudder sweep flown with a wings-leveller moves the aileron by

    delta_a = -(k_beta beta + k_p p + k_r r + k_phi phi)

(deviations from trim), so the record holds the closed loop's responses to the rudder, and
``delta_a`` is one of them. With ``H_a`` and ``H_r`` the open-loop responses of the outputs to
the aileron and the rudder (columns of :meth:`LateralModel.response
<app.physics.model.LateralModel.response>`) and ``K`` the row of gains on the states,
``y = H_a delta_a + H_r delta_r`` and ``delta_a = -K y`` give

    delta_a / delta_r = -K H_r / (1 + K H_a),    y / delta_r = H_r + H_a (delta_a / delta_r).

The algebra acts on the frequency-response matrices, so it holds for any model the service
solves, the non-rational unsteady terms included (no state space is needed); the single loop
makes ``1 + K H_a`` a scalar (the return difference). The feedback acts on the model's
outputs, sensor filters included, as a flight controller acts on what its sensors measure.
"""

from dataclasses import dataclass

import numpy as np

from app.physics.channels import INPUTS, OUTPUTS, STATES
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel

FEEDBACK_INPUT = "delta_a"
"""The surface the feedback moves."""

REFERENCE_INPUT = "delta_r"
"""The surface the pilot (or the test input) moves while the loop is closed."""

CLOSED_LOOP_OUTPUTS = (*OUTPUTS, FEEDBACK_INPUT)
"""The closed loop's responses to the rudder: every output, then the aileron itself."""

RETURN_DIFFERENCE_FLOOR = 1e-12
"""``|1 + K H_a|`` below which the closed loop counts as singular at a frequency: a closed-loop
pole on the imaginary axis (double precision leaves ``1 + K H_a`` at about 1e-16 of its terms
there)."""


@dataclass(frozen=True)
class Feedback:
    """Gains of ``delta_a = -(k_beta beta + k_p p + k_r r + k_phi phi)``, deviations from trim.

    Attributes
    ----------
    k_beta : rad of aileron per rad of sideslip
    k_p : rad of aileron per rad/s of roll rate, s
    k_r : rad of aileron per rad/s of yaw rate, s
    k_phi : rad of aileron per rad of bank
    """

    k_beta: float = 0.0
    k_p: float = 0.0
    k_r: float = 0.0
    k_phi: float = 0.0

    def __post_init__(self) -> None:
        for name, value in self.gains.items():
            if not np.isfinite(value):
                raise PhysicsError(f"{name}={value} must be finite", field=f"feedback.{name}")

    @property
    def gains(self) -> dict[str, float]:
        """``{"k_beta": ..., ...}`` in state order."""
        return {f"k_{state}": float(getattr(self, f"k_{state}")) for state in STATES}

    @property
    def row(self) -> np.ndarray:
        """``K`` over the outputs ``beta, p, r, phi, ay`` (``ay`` is not fed back)."""
        return np.array([*self.gains.values(), 0.0])


def close_loop(response: np.ndarray, feedback: Feedback) -> np.ndarray:
    """The closed loop's responses to the rudder from the open loop's.

    Parameters
    ----------
    response : complex ``y / u`` of the open loop, shape ``(5, 2, n)`` (outputs ``beta, p, r,
        phi, ay`` in rad, rad/s, rad/s, rad, ft/s^2 or m/s^2, per rad of ``delta_a, delta_r``)
    feedback : the gains closing the aileron loop

    Returns
    -------
    ndarray, complex, shape ``(6, n)``
        ``y / delta_r`` of :data:`CLOSED_LOOP_OUTPUTS`: the five outputs per rad of rudder,
        then ``delta_a / delta_r`` (rad/rad)

    Raises
    ------
    PhysicsError
        (``field="feedback"``) where ``|1 + K H_a|`` is below :data:`RETURN_DIFFERENCE_FLOOR`
        relative to its terms: a closed-loop pole on the imaginary axis
    """
    h_a = response[:, INPUTS.index(FEEDBACK_INPUT)]
    h_r = response[:, INPUTS.index(REFERENCE_INPUT)]
    k = feedback.row
    loop = np.tensordot(k, h_a, axes=1)
    difference = 1.0 + loop
    scale = 1.0 + np.abs(loop)
    bad = ~(np.abs(difference) > RETURN_DIFFERENCE_FLOOR * scale)
    if np.any(bad):
        raise PhysicsError(
            "the closed loop has a pole on the imaginary axis at a requested frequency "
            f"(1 + K H_a = {complex(difference[bad][0]):.3g}): the loop is neutrally stable "
            "there with these gains",
            field="feedback",
        )
    aileron = -np.tensordot(k, h_r, axes=1) / difference
    return np.concatenate([h_r + h_a * aileron, aileron[None]], axis=0)


def closed_loop_response(model: LateralModel, omega: np.ndarray, feedback: Feedback) -> np.ndarray:
    """:func:`close_loop` of ``model``'s response at ``s = j omega`` (omega in rad/s, > 0):
    shape ``(6, n)``."""
    return close_loop(model.frequency_response(omega), feedback)

"""First-order lag of the aileron actuator between the command and the surface."""

from collections.abc import Mapping

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import ChannelFilter, Effect, Parameter
from app.physics.terms import LateralTerms


class ActuatorLag(Effect):
    """A first-order aileron actuator: the surface follows the measured command with a lag.

    The measured input is the commanded deflection; the aerodynamics see the surface
    deflection. The effect multiplies the input by the actuator's transfer function, so it
    moves no mode of the aircraft (``changes_dynamics`` is False). The rudder input is
    untouched.

    Parameters
    ----------
    tau : float
        Time constant, s. Default 0.05 s (a servo of 20 rad/s bandwidth); bounds 0 to 1 s.

    Notes
    -----
    ``delta_a / delta_a,command = 1 / (tau s + 1)``.

    References
    ----------
    .. [1] V. Klein and E. A. Morelli, *Aircraft System Identification: Theory and
       Practice*, AIAA, 2006 (actuator and sensor dynamics in the model structure).
    """

    name = "actuator_lag"
    description = "First-order aileron actuator lag between command and surface (tau)."
    parameters = (Parameter("tau", "s", 0.05, 0.0, 1.0, "Actuator time constant", (True, False)),)
    changes_dynamics = False

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        terms.input_filter[0] = terms.input_filter[0] / (values["tau"] * terms.s + 1.0)

    def channel_filters(self) -> tuple[ChannelFilter, ...]:
        return (ChannelFilter("input:delta_a", (1.0,), (self.values["tau"], 1.0)),)

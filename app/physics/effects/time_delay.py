"""Pure time delay between the control commands (aileron and rudder) and every response."""

from collections.abc import Mapping

import numpy as np

from app.physics.aircraft import Aircraft, Value
from app.physics.channels import INPUTS
from app.physics.effects.base import ChannelFilter, Effect, Parameter
from app.physics.terms import LateralTerms


class TimeDelay(Effect):
    """A transport delay between the measured control commands and all responses.

    Data-acquisition skew, digital filtering and control-system computation delay every
    response against the recorded input by the same time; in the frequency domain this is a
    phase lag growing linearly with frequency, with no change of magnitude. It is not
    rational in ``s`` and moves no mode (``changes_dynamics`` is False).

    Parameters
    ----------
    tau : float
        Delay, s. Default 0.03 s; bounds 0 to 0.5 s.

    Notes
    -----
    ``u = exp(-s tau) u_measured`` for both inputs: every channel's phase falls by
    ``omega tau`` rad.

    References
    ----------
    .. [1] M. B. Tischler and R. K. Remple, *Aircraft and Rotorcraft System
       Identification*, 2nd ed., AIAA, 2012 (equivalent time delay in transfer-function
       models).
    """

    name = "time_delay"
    description = "Pure time delay between the control commands and all responses (tau)."
    parameters = (Parameter("tau", "s", 0.03, 0.0, 0.5, "Time delay", (True, False)),)
    rational = False
    changes_dynamics = False

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        delay = np.exp(-values["tau"] * terms.s)
        terms.input_filter = [f * delay for f in terms.input_filter]

    def channel_filters(self) -> tuple[ChannelFilter, ...]:
        tau = self.values["tau"]
        return tuple(ChannelFilter(f"input:{i}", (1.0,), (1.0,), tau) for i in INPUTS)

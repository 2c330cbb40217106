"""First-order lag of the sideslip sensor: an effect on the measured beta only."""

from collections.abc import Mapping

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import ChannelFilter, Effect, Parameter
from app.physics.terms import LateralTerms


class SideslipVaneLag(Effect):
    """A first-order lag of the sideslip vane and its signal conditioning.

    The vane's inertia and damping and the anti-aliasing filter delay the measured sideslip;
    ``p``, ``r`` and ``phi`` are measured by other sensors and are untouched. A sensor
    effect: it moves no mode (``changes_dynamics`` is False).

    Parameters
    ----------
    tau : float
        Time constant, s. Default 0.02 s; bounds 0 to 0.5 s.

    Notes
    -----
    ``beta_measured / beta = 1 / (tau s + 1)``.

    References
    ----------
    .. [1] V. Klein and E. A. Morelli, *Aircraft System Identification: Theory and
       Practice*, AIAA, 2006 (air-flow angle sensors and their dynamics).
    """

    name = "sideslip_vane_lag"
    description = "First-order lag of the sideslip sensor, on the measured beta only (tau)."
    parameters = (
        Parameter("tau", "s", 0.02, 0.0, 0.5, "Sideslip sensor time constant", (True, False)),
    )
    changes_dynamics = False

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        terms.output_filter[0] = terms.output_filter[0] / (values["tau"] * terms.s + 1.0)

    def channel_filters(self) -> tuple[ChannelFilter, ...]:
        return (ChannelFilter("output:beta", (1.0,), (self.values["tau"], 1.0)),)

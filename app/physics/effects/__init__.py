"""The catalog of physical effects a model may add to the quasi-steady aircraft.

Adding an effect: write one module with a subclass of :class:`Effect` and list it here.
"""

from app.physics.aircraft import Aircraft
from app.physics.effects.actuator_lag import ActuatorLag
from app.physics.effects.aileron_sideforce import AileronSideforce
from app.physics.effects.base import ChannelFilter, Effect, Parameter
from app.physics.effects.custom_transfer import CustomTransfer
from app.physics.effects.inertia_coupling import InertiaCoupling
from app.physics.effects.sideslip_rate_derivatives import SideslipRateDerivatives
from app.physics.effects.sideslip_vane_lag import SideslipVaneLag
from app.physics.effects.tabulated_indicial import TabulatedIndicial
from app.physics.effects.time_delay import TimeDelay
from app.physics.effects.unsteady_sidewash import UnsteadySidewash
from app.physics.effects.unsteady_tail_sideforce import UnsteadyTailSideforce
from app.physics.effects.wing_body_sideforce import WingBodySideforce

CATALOG: dict[str, type[Effect]] = {
    effect.name: effect
    for effect in (
        UnsteadySidewash,
        UnsteadyTailSideforce,
        WingBodySideforce,
        InertiaCoupling,
        ActuatorLag,
        TimeDelay,
        SideslipVaneLag,
        AileronSideforce,
        SideslipRateDerivatives,
        CustomTransfer,
        TabulatedIndicial,
    )
}
"""Every known effect, by name."""

SEED_UNSTEADY = ("unsteady_sidewash", "unsteady_tail_sideforce")
"""The two effects of the seed's unsteady model, with the seed's parameter values as defaults."""


def inapplicable(aircraft: Aircraft) -> dict[str, str]:
    """The catalog effects (without required settings) that cannot act on ``aircraft``, each
    with the reason (:meth:`Effect.why_inapplicable`)."""
    reasons = {
        name: effect().why_inapplicable(aircraft)
        for name, effect in CATALOG.items()
        if not effect.required_settings
    }
    return {name: reason for name, reason in reasons.items() if reason}


__all__ = ["CATALOG", "SEED_UNSTEADY", "ChannelFilter", "Effect", "Parameter", "inapplicable"]

"""The catalog of physical effects a model may add to the quasi-steady aircraft.

Adding an effect: write one module with a subclass of :class:`Effect` and list it here.
"""

from app.physics.effects.base import Effect, Parameter
from app.physics.effects.unsteady_sidewash import UnsteadySidewash
from app.physics.effects.unsteady_tail_sideforce import UnsteadyTailSideforce

CATALOG: dict[str, type[Effect]] = {
    effect.name: effect
    for effect in (
        UnsteadySidewash,
        UnsteadyTailSideforce,
    )
}
"""Every known effect, by name."""

SEED_UNSTEADY = ("unsteady_sidewash", "unsteady_tail_sideforce")
"""The two effects of the seed's unsteady model, with the seed's parameter values as defaults."""

__all__ = ["CATALOG", "SEED_UNSTEADY", "Effect", "Parameter"]

"""The catalog of physical effects."""

from fastapi import APIRouter

from app.api.strict_json import StrictJSONRoute
from app.schemas.effects import (
    Applicability,
    ApplicabilityRequest,
    EffectOut,
    applicability,
    catalog,
)

router = APIRouter(route_class=StrictJSONRoute, prefix="/v1/effects", tags=["catalog"])


@router.get("", summary="Every effect a model may add")
def list_effects() -> list[EffectOut]:
    """Every physical effect, with its parameters (unit, default, bounds) and documentation."""
    return catalog()


@router.post("/applicability", summary="Which effects can act on an aircraft")
def effects_applicability(request: ApplicabilityRequest) -> list[Applicability]:
    """Each effect of the catalog without required settings, whether a model of this aircraft
    may add it, and if not what the aircraft lacks (a whole airframe's fin fields, a sidewash
    gradient): a form can offer only the effects that apply, and ask for the missing fields."""
    return applicability(request.aircraft.to_aircraft())

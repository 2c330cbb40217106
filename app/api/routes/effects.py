"""The catalog of physical effects."""

from fastapi import APIRouter

from app.api.strict_json import StrictJSONRoute
from app.schemas.effects import EffectOut, catalog

router = APIRouter(route_class=StrictJSONRoute, prefix="/v1/effects", tags=["catalog"])


@router.get("", summary="Every effect a model may add")
def list_effects() -> list[EffectOut]:
    """Every physical effect, with its parameters (unit, default, bounds) and documentation."""
    return catalog()

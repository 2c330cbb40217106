"""The catalog of physical effects."""

from fastapi import APIRouter

from app.schemas.effects import EffectOut, catalog

router = APIRouter(prefix="/v1/effects", tags=["catalog"])


@router.get("", summary="Every effect a model may add")
def list_effects() -> list[EffectOut]:
    """Every physical effect, with its parameters (unit, default, bounds) and documentation."""
    return catalog()

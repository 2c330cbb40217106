"""Named aircraft."""

from typing import Annotated, Literal

from fastapi import APIRouter, HTTPException, Query, status

from app.api.strict_json import StrictJSONRoute
from app.schemas.aircraft import Preset
from app.schemas.presets import PRESETS

router = APIRouter(route_class=StrictJSONRoute, prefix="/v1/presets", tags=["catalog"])

Units = Annotated[
    Literal["imperial", "si"], Query(description="Unit system of the returned values.")
]


@router.get("", summary="Every preset")
def list_presets(units: Units = "imperial") -> list[Preset]:
    """Every named aircraft with all its values."""
    return [Preset.named(name, units) for name in PRESETS]


@router.get(
    "/{name}",
    summary="One preset",
    responses={status.HTTP_404_NOT_FOUND: {"description": "No preset of that name."}},
)
def get_preset(name: str, units: Units = "imperial") -> Preset:
    """One named aircraft with all its values."""
    if name not in PRESETS:
        raise HTTPException(
            status.HTTP_404_NOT_FOUND, f"unknown preset {name!r}; expected one of {sorted(PRESETS)}"
        )
    return Preset.named(name, units)

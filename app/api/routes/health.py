"""Liveness of the service."""

from fastapi import APIRouter

from app.api.strict_json import StrictJSONRoute
from app.schemas.health import Health

router = APIRouter(route_class=StrictJSONRoute, tags=["service"])


@router.get("/health", summary="Service liveness")
def health() -> Health:
    """Report that the service is up; cheap enough for container health checks."""
    return Health()

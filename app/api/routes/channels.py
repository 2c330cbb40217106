"""The model's inputs and outputs."""

from fastapi import APIRouter

from app.api.strict_json import StrictJSONRoute
from app.schemas.channels import Channels

router = APIRouter(route_class=StrictJSONRoute, prefix="/v1/channels", tags=["catalog"])


@router.get("", summary="Inputs and outputs")
def list_channels() -> Channels:
    """The model's output and input channels with their units, in the order of every answer."""
    return Channels.of_model()

"""Aircraft imported from other tools' data sets."""

from typing import Any

from fastapi import APIRouter, HTTPException, status

from app.api import limits
from app.api.errors import unprocessable
from app.api.strict_json import StrictJSONRoute
from app.importers import JSBSimModelError, JSBSimNotInstalledError, JSBSimTrimError
from app.schemas.imports import ImportedAircraft, JSBSimImportRequest
from app.services.imports import import_jsbsim

router = APIRouter(route_class=StrictJSONRoute, prefix="/v1/aircraft", tags=["catalog"])


@router.post(
    "/jsbsim",
    response_model=ImportedAircraft,
    summary="Import a JSBSim aircraft",
    responses={
        status.HTTP_501_NOT_IMPLEMENTED: {
            "description": "The optional extra 'jsbsim' is not installed on this server."
        }
    },
)
def import_from_jsbsim(request: JSBSimImportRequest) -> Any:
    """Trim a JSBSim aircraft in straight level flight and return it in the whole-airframe
    form: derivatives about the CG in body axes from central differences of JSBSim's
    aerodynamic forces and moments, mass properties with Ixz = -JSBSim's tensor element,
    alpha0 and theta0 (docs/model.md)."""
    try:
        with limits.heavy("fit"):  # a trim holds a slot of the heavy work, as a fit does
            return import_jsbsim(request)
    except JSBSimNotInstalledError as err:
        raise HTTPException(status.HTTP_501_NOT_IMPLEMENTED, str(err)) from err
    except JSBSimModelError as err:
        return unprocessable(
            [{"loc": ["body", "aircraft"], "msg": str(err), "type": "value_error"}]
        )
    except JSBSimTrimError as err:
        return unprocessable(
            [{"loc": ["body", "airspeed_fps"], "msg": str(err), "type": "value_error"}]
        )

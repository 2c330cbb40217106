"""Aircraft imported from other tools' data sets."""

from typing import Any

from fastapi import APIRouter, HTTPException, status

from app.api import limits
from app.api.errors import unprocessable
from app.api.strict_json import StrictJSONRoute
from app.importers import JSBSimImportError, JSBSimNotInstalledError
from app.schemas.imports import ImportedAircraft, JSBSimCatalog, JSBSimImportRequest
from app.services.imports import import_jsbsim, jsbsim_catalog

router = APIRouter(route_class=StrictJSONRoute, prefix="/v1/aircraft", tags=["catalog"])

NOT_INSTALLED: dict[int | str, dict[str, Any]] = {
    status.HTTP_501_NOT_IMPLEMENTED: {
        "description": "The optional extra 'jsbsim' is not installed on this server."
    }
}


@router.get(
    "/jsbsim",
    response_model=JSBSimCatalog,
    summary="List the JSBSim aircraft the import takes",
    responses=NOT_INSTALLED,
)
def list_jsbsim_aircraft() -> Any:
    """The names of the aircraft that ship with the server's jsbsim package, for
    POST /v1/aircraft/jsbsim (read from the package's files: nothing is trimmed)."""
    try:
        return jsbsim_catalog()
    except JSBSimNotInstalledError as err:
        raise HTTPException(status.HTTP_501_NOT_IMPLEMENTED, str(err)) from err


@router.post(
    "/jsbsim",
    response_model=ImportedAircraft,
    summary="Import a JSBSim aircraft",
    responses=NOT_INSTALLED,
)
def import_from_jsbsim(request: JSBSimImportRequest) -> Any:
    """Trim a JSBSim aircraft in straight level flight, flaps and gear as asked, and return
    it in the whole-airframe form: derivatives about the CG in body axes from central
    differences of JSBSim's aerodynamic forces and moments, mass properties with Ixz =
    -JSBSim's tensor element, alpha0 and theta0 (docs/model.md), with the weight and balance
    (fuel and payload as asked, the rest as the file loads it). A point JSBSim cannot trim is
    a 422 at airspeed_fps that says so, with the configuration; a fuel or payload that does
    not fit the aircraft a 422 at its field."""
    try:
        with limits.heavy("fit"):  # a trim holds a slot of the heavy work, as a fit does
            return import_jsbsim(request)
    except JSBSimNotInstalledError as err:
        raise HTTPException(status.HTTP_501_NOT_IMPLEMENTED, str(err)) from err
    except JSBSimImportError as err:
        loc = ["body", *err.field.split(".", 1)]
        return unprocessable([{"loc": loc, "msg": str(err), "type": "value_error"}])

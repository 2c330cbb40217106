"""Import an aircraft from JSBSim (the optional extra ``jsbsim``)."""

from typing import Any

from app.importers.isolated import import_jsbsim_isolated
from app.importers.jsbsim import aircraft_fields
from app.schemas.aircraft import AircraftSpec
from app.schemas.imports import JSBSimImportRequest


def import_jsbsim(request: JSBSimImportRequest) -> dict[str, Any]:
    """The :class:`~app.schemas.imports.ImportedAircraft` of ``request``, as plain data.

    The import runs in a process of its own (:mod:`app.importers.isolated`). Raises the
    importer's ``JSBSimNotInstalledError``, ``JSBSimModelError`` and ``JSBSimTrimError``.
    """
    fields = import_jsbsim_isolated(
        request.aircraft, airspeed_fps=request.airspeed_fps, altitude_ft=request.altitude_ft
    )
    aircraft = AircraftSpec(preset=None, tail="none", **aircraft_fields(fields))
    return {
        "description": fields["description"],
        "aircraft": aircraft.model_dump(),
        "fin": fields["fin"],
    }

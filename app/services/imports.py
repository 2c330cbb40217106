"""Import an aircraft from JSBSim (the optional extra ``jsbsim``)."""

from importlib import metadata
from typing import Any

from app.importers import Configuration, JSBSimModelError, aircraft_fields
from app.importers.isolated import import_jsbsim_isolated, jsbsim_root
from app.schemas.aircraft import AircraftSpec
from app.schemas.imports import JSBSimImportRequest


def import_jsbsim(request: JSBSimImportRequest) -> dict[str, Any]:
    """The :class:`~app.schemas.imports.ImportedAircraft` of ``request``, as plain data.

    The import runs in a process of its own (:mod:`app.importers.isolated`). Raises the
    importer's errors (``JSBSimImportError`` and its kin, each with its request ``field``).
    A name is looked up among the package's aircraft only (:func:`jsbsim_catalog`), never as
    a folder of the server's working directory.
    """
    shipped = jsbsim_catalog()["aircraft"]
    if request.aircraft not in shipped:
        raise JSBSimModelError(
            f"{request.aircraft!r} is not one of the {len(shipped)} aircraft of the server's "
            "jsbsim package (GET /v1/aircraft/jsbsim lists them; names are case-sensitive)"
        )
    configuration = Configuration(
        flaps_norm=request.flaps_norm, gear_down=request.gear_down,
        fuel_fraction=request.fuel_fraction, payload_lbs=request.payload_lbs,
    )  # fmt: skip
    fields = import_jsbsim_isolated(
        request.aircraft, airspeed_fps=request.airspeed_fps, altitude_ft=request.altitude_ft,
        latitude_deg=request.latitude_deg, configuration=configuration,
    )  # fmt: skip
    aircraft = AircraftSpec(preset=None, tail="none", **aircraft_fields(fields))
    return {
        "description": fields["description"],
        "aircraft": aircraft.model_dump(),
        "loading": fields["loading"],
        "fin": fields["fin"],
    }


def jsbsim_catalog() -> dict[str, Any]:
    """The :class:`~app.schemas.imports.JSBSimCatalog` of the installed jsbsim package, read
    from its files without loading JSBSim into this process. Raises the importer's
    ``JSBSimNotInstalledError`` without the extra."""
    root = jsbsim_root()
    names = [d.name for d in (root / "aircraft").iterdir() if (d / f"{d.name}.xml").is_file()]
    return {"version": metadata.version("jsbsim"), "aircraft": sorted(names, key=str.lower)}

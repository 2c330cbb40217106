"""Importers: aircraft descriptions from other tools, turned into the service's aircraft fields.

Each importer returns a plain ``dict`` of the whole-airframe aircraft fields (SI-free: slug, ft,
s, rad, as the physics core), so that it depends on neither pydantic nor FastAPI.

    JSBSimImportError (Exception)
    ├── JSBSimNotInstalledError (ImportError)  the optional extra ``jsbsim`` is missing (a 501)
    ├── JSBSimModelError (ValueError)          no such aircraft, or it lacks a needed property
    ├── JSBSimTrimError (RuntimeError)         JSBSim cannot trim it at the requested condition
    └── JSBSimLoadingError (ValueError)        fuel or payload that does not fit the aircraft

Each error's ``field`` names the request field a 422 locates it at.
"""

from app.importers.configuration import Configuration
from app.importers.errors import (
    JSBSimImportError,
    JSBSimLoadingError,
    JSBSimModelError,
    JSBSimNotInstalledError,
    JSBSimTrimError,
)
from app.importers.jsbsim import aircraft_fields, import_jsbsim_aircraft

__all__ = [
    "aircraft_fields",
    "Configuration",
    "JSBSimImportError",
    "JSBSimLoadingError",
    "JSBSimModelError",
    "JSBSimNotInstalledError",
    "JSBSimTrimError",
    "import_jsbsim_aircraft",
]

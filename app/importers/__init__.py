"""Importers: aircraft descriptions from other tools, turned into the service's aircraft fields.

Each importer returns a plain ``dict`` of the whole-airframe aircraft fields (SI-free: slug, ft,
s, rad, as the physics core), so that it depends on neither pydantic nor FastAPI.

    JSBSimImportError (Exception)
    ├── JSBSimNotInstalledError (ImportError)  the optional extra ``jsbsim`` is missing (a 501)
    ├── JSBSimModelError (ValueError)          no such aircraft, or it lacks a needed property
    └── JSBSimTrimError (RuntimeError)         JSBSim cannot trim it at the requested condition
"""

from app.importers.jsbsim import (
    JSBSimImportError,
    JSBSimModelError,
    JSBSimNotInstalledError,
    JSBSimTrimError,
    aircraft_fields,
    import_jsbsim_aircraft,
)

__all__ = [
    "aircraft_fields",
    "JSBSimImportError",
    "JSBSimModelError",
    "JSBSimNotInstalledError",
    "JSBSimTrimError",
    "import_jsbsim_aircraft",
]

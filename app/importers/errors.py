"""The importers' errors; each names the request field a 422 locates it at (``field``)."""


class JSBSimImportError(Exception):
    """Base class of the JSBSim importer's errors."""

    field = "aircraft"
    """The request field the error is about (dotted: ``"payload_lbs.pilot"``)."""

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message)
        if field is not None:
            self.field = field


class JSBSimNotInstalledError(JSBSimImportError, ImportError):
    """The optional extra ``jsbsim`` is not installed (the API answers 501)."""


class JSBSimModelError(JSBSimImportError, ValueError):
    """The aircraft cannot be loaded, or it lacks a property the importer needs."""


class JSBSimTrimError(JSBSimImportError, RuntimeError):
    """JSBSim cannot trim the aircraft in straight level flight at the requested condition."""

    field = "airspeed_fps"


class JSBSimLoadingError(JSBSimImportError, ValueError):
    """The fuel or payload asked for does not fit the aircraft (no tanks, no such station)."""

    field = "payload_lbs"

"""``python -m app.importers.worker '<JSON>'``: one import (the request's ``aircraft``,
``airspeed_fps``, ``altitude_ft``, ``latitude_deg`` and ``configuration``, as
:mod:`app.importers.isolated` writes it),
answered as one marked line of JSON on stdout (:mod:`app.importers.isolated`)."""

import json
import sys
from typing import Any

from app.importers.configuration import Configuration
from app.importers.errors import JSBSimImportError
from app.importers.isolated import RESULT_MARKER
from app.importers.jsbsim import import_jsbsim_aircraft


def main() -> None:
    """Import the aircraft of ``argv[1]`` and print the fields, or the error, as JSON."""
    request = json.loads(sys.argv[1])
    try:
        fields = import_jsbsim_aircraft(
            request["aircraft"],
            airspeed_fps=request["airspeed_fps"],
            altitude_ft=request["altitude_ft"],
            latitude_deg=request.get("latitude_deg"),
            configuration=Configuration(**request["configuration"]),
        )
        answer: dict[str, Any] = {"fields": fields}
    except (JSBSimImportError, ValueError) as err:
        answer = {"error": type(err).__name__, "message": str(err)}
        if isinstance(err, JSBSimImportError):
            answer["field"] = err.field
    print(RESULT_MARKER + json.dumps(answer), flush=True)


if __name__ == "__main__":
    main()

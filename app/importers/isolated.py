"""Run an import in a process of its own.

JSBSim is a C++ library: it prints to the process's stdout, keeps global state, and a fault in
it (a malformed aircraft file, a crash at interpreter shutdown when an ``FGFDMExec`` was made on
a worker thread) would take the whole service with it. The service therefore imports each
aircraft in a fresh interpreter (``python -m app.importers.worker``), reads back one marked
line of JSON, and kills the process when it runs past its time limit.
"""

import dataclasses
import importlib.util
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

from app.importers.configuration import Configuration
from app.importers.errors import (
    JSBSimImportError,
    JSBSimLoadingError,
    JSBSimModelError,
    JSBSimNotInstalledError,
    JSBSimTrimError,
)
from app.importers.jsbsim import CLEAN, NOT_INSTALLED

RESULT_MARKER = "@@app.importers.result@@ "
"""Prefix of the worker's one line of JSON on stdout (JSBSim prints its banner there too)."""

TIME_LIMIT_S = 30.0
"""Wall-clock limit of one import, s: a trim and its derivatives take about 0.1 s and a fresh
interpreter with JSBSim about 1 s, so this only stops a JSBSim that hangs."""

ERRORS: dict[str, type[JSBSimImportError]] = {
    error.__name__: error
    for error in (JSBSimModelError, JSBSimTrimError, JSBSimNotInstalledError, JSBSimLoadingError)
}


def jsbsim_root() -> Path:
    """The installed jsbsim package's folder (its ``aircraft/``, ``engine/``, ``systems/``),
    found without loading JSBSim; ``JSBSimNotInstalledError`` without the extra."""
    spec = importlib.util.find_spec("jsbsim")
    if spec is None or spec.origin is None:
        raise JSBSimNotInstalledError(NOT_INSTALLED)
    return Path(spec.origin).parent


def import_jsbsim_isolated(
    aircraft: str,
    *,
    airspeed_fps: float,
    altitude_ft: float,
    latitude_deg: float | None = None,
    configuration: Configuration = CLEAN,
    time_limit_s: float = TIME_LIMIT_S,
) -> dict[str, Any]:
    """:func:`~app.importers.jsbsim.import_jsbsim_aircraft` of a shipped aircraft ``aircraft``
    at ``airspeed_fps`` (ft/s), ``altitude_ft`` (ft), ``latitude_deg`` (deg; None: where the
    gravity is the model's) and ``configuration`` (flaps, gear, fuel, payload), run in a child
    process.

    Raises the importer's errors as the child raised them; ``JSBSimTrimError`` when the child
    runs past ``time_limit_s`` (s), ``JSBSimModelError`` when it dies without an answer.
    """
    # the extra's absence is found here, without loading JSBSim into this process: its C++
    # library, once loaded on a worker thread, faults when the interpreter shuts down
    if importlib.util.find_spec("jsbsim") is None:
        raise JSBSimNotInstalledError(NOT_INSTALLED)
    request = json.dumps({
        "aircraft": aircraft, "airspeed_fps": airspeed_fps, "altitude_ft": altitude_ft,
        "latitude_deg": latitude_deg, "configuration": dataclasses.asdict(configuration),
    })  # fmt: skip
    try:
        done = subprocess.run(
            [sys.executable, "-m", "app.importers.worker", request],
            capture_output=True, text=True, timeout=time_limit_s, check=False,
        )  # fmt: skip
    except subprocess.TimeoutExpired as err:
        raise JSBSimTrimError(
            f"JSBSim did not finish importing {aircraft!r} within {time_limit_s:g} s"
        ) from err
    lines = [line for line in done.stdout.splitlines() if line.startswith(RESULT_MARKER)]
    if not lines:
        raise JSBSimModelError(
            f"JSBSim stopped without an answer importing {aircraft!r} (exit code {done.returncode})"
        )
    answer = json.loads(lines[-1].removeprefix(RESULT_MARKER))
    if "error" in answer:
        error = ERRORS.get(answer["error"], JSBSimModelError)
        raise error(answer["message"], field=answer.get("field"))
    return dict(answer["fields"])

"""Run an import in a process of its own.

JSBSim is a C++ library: it prints to the process's stdout, keeps global state, and a fault in
it (a malformed aircraft file, a crash at interpreter shutdown when an ``FGFDMExec`` was made on
a worker thread) would take the whole service with it. The service therefore imports each
aircraft in a fresh interpreter (``python -m app.importers.worker``), reads back one marked
line of JSON, and kills the process when it runs past its time limit.
"""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

from app.importers.jsbsim import (
    NOT_INSTALLED,
    JSBSimImportError,
    JSBSimModelError,
    JSBSimNotInstalledError,
    JSBSimTrimError,
)

RESULT_MARKER = "@@app.importers.result@@ "
"""Prefix of the worker's one line of JSON on stdout (JSBSim prints its banner there too)."""

TIME_LIMIT_S = 30.0
"""Wall-clock limit of one import, s: a trim and its derivatives take about 0.1 s and a fresh
interpreter with JSBSim about 1 s, so this only stops a JSBSim that hangs."""

ERRORS: dict[str, type[JSBSimImportError]] = {
    error.__name__: error for error in (JSBSimModelError, JSBSimTrimError, JSBSimNotInstalledError)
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
    flaps_norm: float = 0.0,
    gear_down: bool = False,
    time_limit_s: float = TIME_LIMIT_S,
) -> dict[str, Any]:
    """:func:`~app.importers.jsbsim.import_jsbsim_aircraft` of a shipped aircraft ``aircraft``
    at ``airspeed_fps`` (ft/s), ``altitude_ft`` (ft), ``latitude_deg`` (deg; None: where the
    gravity is the model's), flaps (``flaps_norm``, 0-1) and gear, run in a child process.

    Raises the importer's errors as the child raised them; ``JSBSimTrimError`` when the child
    runs past ``time_limit_s`` (s), ``JSBSimModelError`` when it dies without an answer.
    """
    # the extra's absence is found here, without loading JSBSim into this process: its C++
    # library, once loaded on a worker thread, faults when the interpreter shuts down
    if importlib.util.find_spec("jsbsim") is None:
        raise JSBSimNotInstalledError(NOT_INSTALLED)
    request = json.dumps({
        "aircraft": aircraft, "airspeed_fps": airspeed_fps, "altitude_ft": altitude_ft,
        "latitude_deg": latitude_deg, "flaps_norm": flaps_norm, "gear_down": gear_down,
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
        raise ERRORS.get(answer["error"], JSBSimModelError)(answer["message"])
    return dict(answer["fields"])

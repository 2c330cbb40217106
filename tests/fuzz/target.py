"""The app that the fuzz modules drive, in process, and its OpenAPI schema for schemathesis.

Its settings come from the environment, read when the app is created: this module sets them
before it imports the app, so the fuzz modules import the app from here.

- ``FUZZ_EXAMPLES``: generated cases per operation (default 25).
- ``FUZZ_API_KEY``: the service requires that key (``API_KEYS``), and every case sends it.
- ``FUZZ_STORE``: the study store. ``sqlite`` (the default): a scratch SQLite file. ``down``:
  PostgreSQL stopped, ``DATABASE_URL`` at a closed loopback port. ``hung``: PostgreSQL hung,
  ``DATABASE_URL`` at a :class:`harness.proxy.StallingProxy` that accepts and never answers. In an
  outage the schema holds only the ``/v1/studies`` operations, and the store's timeouts are
  small (``STORE_CONNECT_TIMEOUT_S=2``, ``STORE_POOL_TIMEOUT_S=1``).
"""

import atexit
import os
import socket
import tempfile
from pathlib import Path

import schemathesis

from harness.proxy import StallingProxy

EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "25"))
KEY = os.environ.get("FUZZ_API_KEY")
STORE = os.environ.get("FUZZ_STORE", "sqlite")
OUTAGE = STORE != "sqlite"
SPEC = Path(__file__).resolve().parents[2] / "openapi" / "openapi.json"


def closed_port() -> int:
    """A loopback port that nothing listens on (bound once, then closed)."""
    with socket.create_server(("127.0.0.1", 0)) as listener:
        return int(listener.getsockname()[1])


def store_url() -> str:
    """``DATABASE_URL`` for :data:`STORE`."""
    if STORE == "sqlite":
        scratch = tempfile.TemporaryDirectory(prefix="fuzz-")
        atexit.register(scratch.cleanup)
        return f"sqlite:///{scratch.name}/studies.db"
    if STORE == "down":
        port = closed_port()
    elif STORE == "hung":
        proxy = StallingProxy(None)
        atexit.register(proxy.close)
        port = proxy.port
    else:
        raise ValueError(f"FUZZ_STORE={STORE!r}: give sqlite, down or hung")
    return f"postgresql+psycopg://studies:studies@127.0.0.1:{port}/studies"


os.environ["DATABASE_URL"] = store_url()
if OUTAGE:
    os.environ["STORE_CONNECT_TIMEOUT_S"] = "2"
    os.environ["STORE_POOL_TIMEOUT_S"] = "1"
if KEY:
    os.environ["API_KEYS"] = KEY

from app.main import app  # noqa: E402

HEADERS = {"X-API-Key": KEY} if KEY else {}
"""Headers that every case sends."""

schema = schemathesis.openapi.from_path(SPEC)
schema.app = app
if OUTAGE:
    schema = schema.include(path_regex="^/v1/studies")

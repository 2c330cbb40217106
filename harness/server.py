"""The service as a real process: ``uvicorn app.main:app`` on a free loopback port, for the
benchmarks, the load test and the tests that need one (browser, restart)."""

import os
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
STARTUP_TIMEOUT_S = 60.0
HTTP_OPTIONS = (
    "--http", "app.api.connections:BoundedH11Protocol",
    "--h11-max-incomplete-event-size", "65536", "--timeout-keep-alive", "5",
)  # fmt: skip
"""As ``make serve`` runs uvicorn: h11, whose request head stops at 64 KiB and must be complete
within 5 s (Makefile)."""


@dataclass(frozen=True)
class Server:
    """A running service: its base URL, its process and the file its output goes to."""

    url: str
    process: subprocess.Popen
    log: Path


@contextmanager
def loopback_server(
    *,
    workers: int = 1,
    environment: dict[str, str] | None = None,
    log: Path | None = None,
    log_level: str = "info",
) -> Iterator[Server]:
    """Start the service, wait until ``GET /health`` answers, yield it; stop it on exit.

    Parameters
    ----------
    workers : uvicorn worker processes
    environment : extra environment variables; ``DATABASE_URL`` defaults to a SQLite file in a
        temporary folder, so that nothing is written into the checkout
    log : file the server's output is appended to (default: in the temporary folder); a pipe
        nobody reads would fill and block the server
    log_level : uvicorn's log level (``"warning"`` also silences the app's access lines)
    """
    with tempfile.TemporaryDirectory() as scratch:
        log = log or Path(scratch) / "server.log"
        env = {**os.environ, "DATABASE_URL": f"sqlite:///{scratch}/studies.db",
               **(environment or {})}  # fmt: skip
        port = _free_port()
        command = [sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1",
                   "--port", str(port), "--workers", str(workers), "--no-access-log",
                   "--log-level", log_level, *HTTP_OPTIONS]  # fmt: skip
        with log.open("ab") as out:
            process = subprocess.Popen(command, cwd=ROOT, env=env, stdout=out, stderr=out)
        server = Server(f"http://127.0.0.1:{port}", process, log)
        try:
            _wait_healthy(server)
            yield server
        finally:
            _stop(process)


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _wait_healthy(server: Server) -> None:
    deadline = time.monotonic() + STARTUP_TIMEOUT_S
    while time.monotonic() < deadline:
        if server.process.poll() is not None:
            raise RuntimeError(
                f"uvicorn exited with {server.process.returncode}:\n{server.log.read_text()}"
            )
        try:
            if httpx.get(f"{server.url}/health", timeout=1.0).status_code == 200:
                return
        except httpx.TransportError:
            pass
        time.sleep(0.1)
    raise RuntimeError(f"no healthy server at {server.url} after {STARTUP_TIMEOUT_S:g} s")


def _stop(process: subprocess.Popen) -> None:
    """SIGTERM (graceful), then SIGKILL after 10 s; nothing to do if it already exited."""
    if process.poll() is None:
        process.terminate()
    try:
        process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()

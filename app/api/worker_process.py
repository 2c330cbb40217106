"""What a worker process (:mod:`app.api.workers`) does: build the service's application, say it
is ready, then answer each request it is sent, whole, with the service's own routes and error
handlers, until the server's end of its pipe closes. It says when it has taken each request,
before any work on it: a request that a worker never took (it died first) can go to another.

It runs at a lower CPU priority (:data:`WORKER_NICENESS`), so that on a busy machine the
server's own process, which answers the probes and the small requests, comes first.
"""

import asyncio
import contextlib
import os
import pickle
import signal
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from typing import Any

from app.api.observability import reported_identifications
from app.api.threads import one_blas_thread

SCOPE_KEYS = ("type", "asgi", "http_version", "method", "scheme", "path", "raw_path",
              "query_string", "root_path", "headers", "client", "server")  # fmt: skip
"""The parts of a request's ASGI scope that travel to a worker (all plain data)."""

WORKER_NICENESS = 10
"""How much lower a worker's CPU priority is than the server's (``nice``): competing for a core,
a process 10 steps nicer gets about a tenth of its time under Linux's scheduler (weights 1024
and 110), so a flood of large bodies, or the workers' start, leaves the probes their CPU."""

READY = b"ready"
"""What a worker sends first, once it has built the application (2-6 s on two busy cores)."""
TAKEN = b"taken"
"""What a worker sends as soon as it has read a job, before its reply."""


@dataclass(frozen=True)
class Job:
    """A request for a worker: its ASGI scope (:data:`SCOPE_KEYS`) and its whole body."""

    scope: dict[str, Any]
    body: bytes


@dataclass(frozen=True)
class Reply:
    """A worker's answer: the rendered response, the identifications it timed (kind, s), or
    the traceback of an exception that the service's error handlers did not handle."""

    status: int = 500
    headers: list[tuple[bytes, bytes]] = field(default_factory=list)
    body: bytes = b""
    identifications: list[tuple[str, float]] = field(default_factory=list)
    error: str | None = None


_in_worker = False


def in_worker() -> bool:
    """Whether this process is a worker (which answers everything itself)."""
    return _in_worker


def serve(connection: Connection, app_factory: Callable[[], Any]) -> None:
    """A worker's life: build the service's application, send :data:`READY`, then answer each
    pickled :class:`Job` with :data:`TAKEN` and a pickled :class:`Reply` until this process's
    end of the pipe closes. Ctrl-C is the server's to handle: the worker ignores SIGINT. BLAS
    runs on one thread here, as in the server (:func:`one_blas_thread`)."""
    global _in_worker
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(OSError):  # a platform without nice: equal priority
        os.nice(WORKER_NICENESS)
    _in_worker = True
    one_blas_thread()
    app = app_factory()
    with asyncio.Runner() as runner:
        connection.send_bytes(READY)
        while True:
            try:
                message = connection.recv_bytes()
            except EOFError:
                return
            connection.send_bytes(TAKEN)
            job: Job = pickle.loads(message)
            reply = runner.run(_respond(app, job))
            connection.send_bytes(pickle.dumps(reply, pickle.HIGHEST_PROTOCOL))


async def _respond(app: Any, job: Job) -> Reply:
    """Run ``app`` on ``job``; its response, whole."""
    start: dict[str, Any] = {}
    chunks: list[bytes] = []
    body_sent = False

    async def receive() -> dict[str, Any]:
        nonlocal body_sent
        if body_sent:  # the body was read: nothing more comes (no disconnect either)
            await asyncio.Future()
        body_sent = True
        return {"type": "http.request", "body": job.body, "more_body": False}

    async def send(message: dict[str, Any]) -> None:
        if message["type"] == "http.response.start":
            start.update(message)
        elif message["type"] == "http.response.body":
            chunks.append(message.get("body", b""))

    with reported_identifications() as identifications:
        try:
            await app(dict(job.scope), receive, send)
        except Exception:
            return Reply(error=traceback.format_exc(), identifications=identifications)
    return Reply(
        status=start["status"],
        headers=[(bytes(k), bytes(v)) for k, v in start.get("headers", ())],
        body=b"".join(chunks),
        identifications=identifications,
    )

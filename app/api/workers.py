"""Worker processes that answer the requests with large bodies, whole, in place of this one.

Decoding megabytes of JSON, validating it, estimating the frequency responses of its time
histories and computing the answer take a large fraction of a second of CPU, much of it in C
or Rust code that holds the interpreter lock throughout (``json``, pydantic-core). On a thread
of this process such work would still delay the event loop, ``/livez`` included, by as long as
each such call lasts. A worker process holds no lock of this one's: meanwhile this process
answers the probes and the small requests in milliseconds.

This process reads and bounds the request (its outer middleware: size, read timeout, headers,
request id, access log, metrics), takes one of the ``MAX_CONCURRENT_HEAVY`` slots that fits
take too (:func:`app.api.limits.heavy_slots`: a request waits for it up to
``HEAVY_QUEUE_WAIT_S``, then gets a 503 with a measured ``Retry-After``), and hands the
request's head and body to an idle worker. The worker runs the service's own routes and error
handlers on it (the application that the factory given to :func:`use` builds:
:func:`app.main.create_worker_app`) and sends the rendered response back. A
worker that has not answered within ``WORKER_TIME_LIMIT_S`` is killed and replaced, and its
request is a 503: the limit bounds the work no other limit does (parsing and estimation), and
stays above the fits' and diagnoses' own limits, at which they stop by themselves.

Workers are started by ``spawn`` (a fresh interpreter, which inherits this process's
environment, hence its settings), one per slot, when the server starts (:func:`start`: their
2-6 s of importing the service are not the first large request's), and replaced when the
settings object changes. They run at a lower CPU priority (:data:`WORKER_NICENESS`), so that
on a busy machine the server's own process, which answers the probes and the small requests,
comes first.
"""

import asyncio
import atexit
import contextlib
import logging
import math
import multiprocessing
import os
import pickle
import queue
import signal
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any

from fastapi import HTTPException, status

from app.api.collector import freeze_start_up_objects
from app.api.observability import record_identifications, reported_identifications
from app.api.threads import one_blas_thread
from app.config import Settings, get_settings

STARTUP_TIMEOUT_S = 30.0
"""Longest a new worker may take to import the service and say it is ready, s (some 2-6 s
on two busy cores)."""

SCOPE_KEYS = ("type", "asgi", "http_version", "method", "scheme", "path", "raw_path",
              "query_string", "root_path", "headers", "client", "server")  # fmt: skip
"""The parts of a request's ASGI scope that travel to a worker (all plain data)."""

WORKER_NICENESS = 10
"""How much lower a worker's CPU priority is than the server's (``nice``): competing for a core,
a process 10 steps nicer gets about a tenth of its time under Linux's scheduler (weights 1024
and 110), so a flood of large bodies, or the workers' start, leaves the probes their CPU."""

_READY = b"ready"
logger = logging.getLogger(__name__)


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


class _NoAnswerError(Exception):
    """A worker gave no answer; the message says why (for the 503 and the log)."""


class WorkerError(RuntimeError):
    """An exception the worker's app did not handle, with the worker's traceback: raised here
    so that this process logs it and answers its JSON 500."""


class _Worker:
    """One worker process and this process's end of its pipe. Its lock is held while it
    answers a job and while it is checked or replaced, so that a check never meets a job."""

    def __init__(self, context: Any, app_factory: Callable[[], Any]) -> None:
        self._context, self._factory = context, app_factory
        self.lock = threading.Lock()
        self.start_s = STARTUP_TIMEOUT_S  # until one start is measured
        self._spawn()

    def _spawn(self) -> None:
        self.connection, child = self._context.Pipe()
        self.process = self._context.Process(target=serve, args=(child, self._factory), daemon=True)
        self.process.start()
        child.close()
        self.ready = False
        self._spawned = time.monotonic()

    def answer(self, job: bytes, time_limit_s: float) -> Reply:
        """The worker's reply to ``job``; raises :class:`_NoAnswerError` when it gave none within
        ``time_limit_s`` (counted once it is ready) or ended."""
        try:
            if not self.started(STARTUP_TIMEOUT_S):
                raise _NoAnswerError(f"did not start within {STARTUP_TIMEOUT_S:g} s")
            self.connection.send_bytes(job)
            if not self.connection.poll(time_limit_s):
                raise _NoAnswerError(f"ran past WORKER_TIME_LIMIT_S={time_limit_s:g} s and "
                                     "was killed")  # fmt: skip
            reply: Reply = pickle.loads(self.connection.recv_bytes())
        except (EOFError, OSError) as err:
            self.process.join(1.0)
            raise _NoAnswerError(f"died ({self.how_it_ended()}) before it answered") from err
        return reply

    def started(self, wait_s: float) -> bool:
        """Whether the worker said it is ready, waiting up to ``wait_s`` for it (s)."""
        if not self.ready and self.connection.poll(wait_s):
            self.ready = self.connection.recv_bytes() == _READY
            self.start_s = time.monotonic() - self._spawned
        return self.ready

    def ended(self) -> bool:
        """Whether the process has ended (without reaping it: safe beside ``join``)."""
        return bool(wait([self.process.sentinel], 0))

    def how_it_ended(self) -> str:
        self.process.join(1.0)  # it has ended: this reaps it, for its exit code
        code = self.process.exitcode
        if code is not None and code < 0:
            return f"killed by {signal.Signals(-code).name}"
        return f"exit code {code}"

    def replace(self) -> None:
        """Stop the process and start another in its place."""
        self.stop()
        self._spawn()

    def stop(self) -> None:
        self.process.kill()
        self.process.join()
        self.connection.close()


class WorkerPool:
    """``size`` workers, each answering one request at a time; blocking calls, for a thread.

    A worker found ended while idle is replaced: by the pool's watcher thread, which sleeps
    until a worker's process ends (or a second passes), by :meth:`readiness`, or, at the
    latest, when a request is handed to it, which then waits for the replacement's start
    rather than fail.
    """

    def __init__(self, size: int, settings: Settings, app_factory: Callable[[], Any]) -> None:
        self.settings = settings
        context = multiprocessing.get_context("spawn")
        self._workers = [_Worker(context, app_factory) for _ in range(size)]
        self._idle: queue.SimpleQueue[_Worker] = queue.SimpleQueue()
        for worker in self._workers:
            self._idle.put(worker)
        self._replaced: str | None = None
        self._stopped = threading.Event()
        threading.Thread(target=self._watch, name="workers-watch", daemon=True).start()

    def answer(self, job: Job, time_limit_s: float) -> Reply:
        """A worker's reply to ``job``; a 503 when none answered within ``time_limit_s``.

        The caller holds one of as many slots as there are workers, so one is idle.
        """
        worker = self._idle.get()
        try:
            with worker.lock:
                if worker.ended():
                    self._replace(worker, "ended", f"before it took {_request(job)}")
                try:
                    return worker.answer(pickle.dumps(job, pickle.HIGHEST_PROTOCOL),
                                         time_limit_s)  # fmt: skip
                except _NoAnswerError as why:
                    self._replace(worker, str(why), f"on {_request(job)}")
                    raise HTTPException(
                        status.HTTP_503_SERVICE_UNAVAILABLE,
                        detail=f"the worker handling the request {why}; it is replaced",
                        headers={"Retry-After": str(max(1, math.ceil(worker.start_s)))},
                    ) from None
        finally:
            self._idle.put(worker)

    def readiness(self) -> str | None:
        """None when every worker is ready or busy; else what is not, for ``/readyz``."""
        ready = 0
        for worker in self._workers:
            if not worker.lock.acquire(blocking=False):
                ready += 1  # busy with a job: it was ready
                continue
            try:
                if worker.ended():
                    self._replace(worker, "ended", "while idle")
                ready += worker.started(0)
            finally:
                worker.lock.release()
        if ready == len(self._workers):
            return None
        why = f" (replacing one that {self._replaced})" if self._replaced else ""
        return f"starting: {ready} of {len(self._workers)} worker processes ready{why}"

    def wait_ready(self) -> None:
        """Wait until every worker has started (up to ``STARTUP_TIMEOUT_S`` each)."""
        for worker in self._workers:
            with worker.lock:
                worker.started(STARTUP_TIMEOUT_S)

    def _replace(self, worker: _Worker, why: str, when: str) -> None:
        """Replace ``worker`` (its lock held), saying why in the log and in readiness."""
        if why == "ended":
            why = f"ended ({worker.how_it_ended()})"
        logger.warning("a worker %s %s: replaced", why, when)
        self._replaced = f"{why} {when}"
        worker.replace()

    def _watch(self) -> None:
        """Replace the idle workers whose process ended, as soon as it ended."""
        while not self._stopped.is_set():
            running = [worker.process.sentinel for worker in self._workers if not worker.ended()]
            wait(running, timeout=1.0)  # an ended busy worker is its request's to replace
            for worker in self._workers:
                if worker.ended() and worker.lock.acquire(blocking=False):
                    try:
                        if not self._stopped.is_set() and worker.ended():
                            self._replace(worker, "ended", "while idle")
                    finally:
                        worker.lock.release()

    def stop(self) -> None:
        """Stop every idle worker (the busy ones end with this process)."""
        self._stopped.set()
        for worker in self._workers:
            if worker.lock.acquire(blocking=False):
                worker.stop()


def _request(job: Job) -> str:
    return f"{job.scope['method']} {job.scope['path']}"


_pool: WorkerPool | None = None
_pool_lock = threading.Lock()
_app_factory: Callable[[], Any] | None = None


def use(app_factory: Callable[[], Any]) -> None:
    """Have the workers answer with the application ``app_factory()`` builds (a module-level
    function, which ``spawn`` passes to each worker by name): called by the application's own
    factory (:func:`app.main.create_app`), so that this module imports nothing above it."""
    global _app_factory
    _app_factory = app_factory


def pool() -> WorkerPool:
    """This process's workers, started on first use (``MAX_CONCURRENT_HEAVY`` of them)."""
    global _pool
    settings = get_settings()
    with _pool_lock:
        if _pool is None or _pool.settings is not settings:
            if _app_factory is None:
                raise RuntimeError("no application for the workers: call workers.use() first")
            if _pool is not None:
                _pool.stop()
            _pool = WorkerPool(settings.max_concurrent_heavy, settings, _app_factory)
        return _pool


def start() -> None:
    """Start this process's workers in the background (at the server's start)."""
    threading.Thread(target=pool, name="workers-start", daemon=True).start()


def readiness() -> str | None:
    """None when the workers are ready; else what is not (``/readyz``'s workers check)."""
    return pool().readiness()


@atexit.register  # before multiprocessing's own handler ends the workers: no replacement
def stop_pool() -> None:
    """Stop the workers (at shutdown, and at the interpreter's exit)."""
    global _pool
    with _pool_lock:
        if _pool is not None:
            _pool.stop()
            _pool = None


def answer(job: Job, time_limit_s: float) -> Reply:
    """``job`` answered by a worker; records the identifications it timed in this process's
    metrics. Raises :class:`WorkerError` for an exception the worker's app did not handle."""
    reply = pool().answer(job, time_limit_s)
    record_identifications(reply.identifications)
    if reply.error is not None:
        raise WorkerError(reply.error)
    return reply


# -- in the worker ----------------------------------------------------------------------------
_in_worker = False


def in_worker() -> bool:
    """Whether this process is a worker (which answers everything itself)."""
    return _in_worker


def serve(connection: Connection, app_factory: Callable[[], Any]) -> None:
    """A worker's life: build the service's application, then answer jobs until this
    process's end of the pipe closes. Ctrl-C is the server's to handle: the worker ignores
    SIGINT. BLAS runs on one thread here, as in the server (:func:`one_blas_thread`)."""
    global _in_worker
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(OSError):  # a platform without nice: equal priority
        os.nice(WORKER_NICENESS)
    _in_worker = True
    one_blas_thread()
    app = app_factory()
    freeze_start_up_objects()
    with asyncio.Runner() as runner:
        connection.send_bytes(_READY)
        while True:
            try:
                job: Job = pickle.loads(connection.recv_bytes())
            except EOFError:
                return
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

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
request's head and body to an idle worker that is ready. The worker runs the service's own
routes and error handlers on it (:mod:`app.api.worker_process`, on the application that the
factory given to :func:`use` builds: :func:`app.main.create_worker_app`) and sends the
rendered response back.

Workers are started by ``spawn`` (a fresh interpreter, which inherits this process's
environment, hence its settings), one per slot, when the server starts (:func:`start`), and
replaced when the settings object changes. Each takes 2-6 s to import the service and say it is
ready; until all have, ``/readyz`` is a 503 (:func:`problem`), so that no large body meets a
worker that is still starting. A supervisor thread watches the idle workers: one that ends is
replaced at once, and one that has not said it is ready within :data:`STARTUP_TIMEOUT_S` is
killed and replaced. A worker that ends before it took a request it was handed (it died in the
instant before, unseen by the supervisor yet) is replaced, and the request handed to another: a
worker's death before a request arrived never fails the request. A worker that dies while
answering, or has not answered within ``WORKER_TIME_LIMIT_S`` (it is then killed: the limit
bounds the work no other limit does, parsing and estimation, and stays above the fits' and
diagnoses' own limits, at which they stop by themselves), is replaced, and its request is a 503
that says which, with a ``Retry-After`` of a worker's measured start.
"""

import atexit
import contextlib
import logging
import math
import multiprocessing
import pickle
import signal
import statistics
import threading
import time
from collections import deque
from collections.abc import Callable
from multiprocessing.connection import wait
from typing import Any

from fastapi import HTTPException, status

from app.api.observability import record_identifications
from app.api.worker_process import READY, Job, Reply, serve
from app.config import Settings, get_settings

STARTUP_TIMEOUT_S = 30.0
"""Longest a new worker may take to import the service and say it is ready, s (some 2-6 s on
two busy cores); past it, it is killed and replaced."""

MEASURED_STARTS = 8
"""How many of the latest workers' start durations a 503's ``Retry-After`` is estimated from."""

SIGNALS = {number.value: number.name for number in signal.Signals}
"""Signal number -> name (9 -> ``SIGKILL``), to say how a worker was killed."""
logger = logging.getLogger(__name__)


class _GoneError(Exception):
    """A worker ended before it took a job: the job may go to another."""


class _NoAnswerError(Exception):
    """A worker gave no answer to a job it took; the message says why (for the 503, the log)."""


class WorkerError(RuntimeError):
    """An exception the worker's app did not handle, with the worker's traceback: raised here
    so that this process logs it and answers its JSON 500."""


class _Worker:
    """One worker process, this process's end of its pipe, when it was started
    (``time.monotonic()``, s), and whether it said it is ready."""

    def __init__(self, context: Any, app_factory: Callable[[], Any]) -> None:
        self.connection, child = context.Pipe()
        self.process = context.Process(target=serve, args=(child, app_factory), daemon=True)
        self.started_at = time.monotonic()
        self.process.start()
        child.close()
        self.ready = False

    def answer(self, job: bytes, time_limit_s: float) -> Reply:
        """The worker's reply to ``job``. Raises :class:`_GoneError` when the worker ended
        before it took the job (said :data:`~app.api.worker_process.TAKEN`),
        :class:`_NoAnswerError` when it ended before it answered, or did not answer within
        ``time_limit_s``."""
        deadline = time.monotonic() + time_limit_s
        try:
            self.connection.send_bytes(job)
            self._next(deadline, time_limit_s)  # TAKEN
        except (EOFError, OSError) as err:
            raise _GoneError(self.ending()) from err
        try:
            reply: Reply = pickle.loads(self._next(deadline, time_limit_s))
        except (EOFError, OSError) as err:
            raise _NoAnswerError(f"died ({self.ending()}) before it answered") from err
        return reply

    def _next(self, deadline: float, time_limit_s: float) -> bytes:
        """The worker's next message, once it arrives before ``deadline`` (``time.monotonic()``,
        s); raises :class:`_NoAnswerError` when it does not."""
        if not self.connection.poll(max(0.0, deadline - time.monotonic())):
            raise _NoAnswerError(
                f"ran past WORKER_TIME_LIMIT_S={time_limit_s:g} s and was killed (a smaller "
                "request, with fewer samples or fewer free parameters, takes less time)"
            )
        message: bytes = self.connection.recv_bytes()
        return message

    def ending(self) -> str:
        """How the ended process ended (``killed by SIGKILL``, ``exit code 1``), once its exit
        is known (waited for up to 1 s)."""
        self.process.join(1.0)
        code = self.process.exitcode
        if code is None:
            return "ended"
        if code < 0:
            return f"killed by {SIGNALS.get(-code, f'signal {-code}')}"
        return f"exit code {code}"

    def stop(self) -> None:
        """Kill the process and close the pipe."""
        self.process.kill()
        self.process.join()
        self.connection.close()


class WorkerPool:
    """``size`` workers, each answering one request at a time (blocking calls, for a thread),
    and the supervisor thread that takes their "ready" and replaces the idle ones that end or
    do not start in time."""

    def __init__(self, size: int, settings: Settings, app_factory: Callable[[], Any]) -> None:
        self.size = size
        self.settings = settings
        self._context = multiprocessing.get_context("spawn")
        self._factory = app_factory
        self._changed = threading.Condition()  # guards the fields below; notified on a change
        self._idle = [_Worker(self._context, app_factory) for _ in range(size)]
        self._busy = 0
        self._starts_s: deque[float] = deque(maxlen=MEASURED_STARTS)
        self._replaced: str | None = None  # why the latest worker was, until one next is ready
        self._stopped = False
        self._wake_receiver, self._wake_sender = multiprocessing.Pipe(duplex=False)
        self._supervisor = threading.Thread(
            target=self._supervise, name="workers-supervisor", daemon=True
        )
        self._supervisor.start()

    def problem(self) -> str | None:
        """None when every worker is ready (idle or answering); else how many are, and why the
        latest one was replaced, if one was since a worker was last ready."""
        with self._changed:
            ready, replaced = self._ready(), self._replaced
        if ready == self.size:
            return None
        why = "" if replaced is None else f" (the last one replaced {replaced})"
        return f"starting: {ready} of {self.size} worker processes ready{why}"

    def wait_ready(self, timeout_s: float = STARTUP_TIMEOUT_S) -> bool:
        """Wait until every worker is ready, up to ``timeout_s``, s; whether they are."""
        with self._changed:
            return self._changed.wait_for(lambda: self._ready() == self.size, timeout_s)

    def answer(self, job: Job, time_limit_s: float) -> Reply:
        """A worker's reply to ``job``, once one is ready (up to :data:`STARTUP_TIMEOUT_S`); a
        503 when none is, or when the worker died or ran past ``time_limit_s`` meanwhile (it is
        then replaced). A worker that ended before it took the job is replaced, and the job
        handed to another: each of the workers at most, then one replacement.

        The caller holds one of as many slots as there are workers, so one is idle or starting.
        """
        payload = pickle.dumps(job, pickle.HIGHEST_PROTOCOL)
        request = f"{job.scope['method']} {job.scope['path']}"
        handovers = self.size + 1
        for _ in range(handovers):
            worker = self._checkout()
            try:
                reply = worker.answer(payload, time_limit_s)
            except _GoneError as why:
                self._retire(worker, f"ended ({why}) before it took {request}")
                continue
            except _NoAnswerError as why:
                self._retire(worker, f"{why} on {request}")
                raise self._unavailable(
                    f"the worker process answering this request {why}; a new one is starting"
                ) from None
            self._release(worker)
            return reply
        raise self._unavailable(
            f"the {handovers} worker processes handed this request all ended before they took "
            "it; new ones are starting"
        )

    def stop(self) -> None:
        """Stop the supervisor and the idle workers; a busy one is stopped once answered."""
        with self._changed:
            self._stopped = True
            idle, self._idle = self._idle, []
            self._wake()
            self._changed.notify_all()
        self._supervisor.join()
        self._wake_receiver.close()
        self._wake_sender.close()
        for worker in idle:
            worker.stop()

    # -- the requests' side -------------------------------------------------------------------
    def _checkout(self) -> _Worker:
        """An idle worker that is ready and alive, waiting up to :data:`STARTUP_TIMEOUT_S` for
        one; a 503 when none is (or the pool stopped)."""
        deadline = time.monotonic() + STARTUP_TIMEOUT_S
        with self._changed:
            while not self._stopped:
                for worker in self._idle:
                    if worker.ready and worker.process.is_alive():
                        self._idle.remove(worker)
                        self._busy += 1
                        return worker
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    break
                self._changed.wait(remaining)
        raise self._unavailable(
            "no worker process was ready to answer this request (they are starting, or the "
            "server is stopping)"
        )

    def _release(self, worker: _Worker) -> None:
        """Return ``worker``, which answered, to the idle ones (stop it if the pool stopped)."""
        with self._changed:
            self._busy -= 1
            if not self._stopped:
                self._idle.append(worker)
                self._wake()
                self._changed.notify_all()
                return
        worker.stop()

    def _retire(self, worker: _Worker, why: str) -> None:
        """Replace ``worker``, which was handed a request."""
        with self._changed:
            self._busy -= 1
        self._replace(worker, why)

    def _unavailable(self, detail: str) -> HTTPException:
        """A 503 whose ``Retry-After`` is a worker's start: the median of the latest measured
        starts (:data:`STARTUP_TIMEOUT_S` until one was), whole seconds."""
        with self._changed:
            start_s = statistics.median(self._starts_s) if self._starts_s else STARTUP_TIMEOUT_S
        return HTTPException(
            status.HTTP_503_SERVICE_UNAVAILABLE,
            detail=f"{detail}: retry after the Retry-After delay",
            headers={"Retry-After": str(max(1, math.ceil(start_s)))},
        )

    # -- the supervisor's side ----------------------------------------------------------------
    def _supervise(self) -> None:
        """Until the pool stops: take the starting workers' "ready", and replace the idle
        workers that end, or do not start within :data:`STARTUP_TIMEOUT_S`. Waits for any of
        these events, or for a change of the idle workers (:meth:`_wake`)."""
        while True:
            with self._changed:
                if self._stopped:
                    return
                idle = list(self._idle)
            starting = [worker for worker in idle if not worker.ready]
            due = min((worker.started_at + STARTUP_TIMEOUT_S for worker in starting), default=None)
            events = [self._wake_receiver, *(worker.process.sentinel for worker in idle)]
            wait(
                events + [worker.connection for worker in starting],
                None if due is None else max(0.0, due - time.monotonic()),
            )
            while self._wake_receiver.poll():
                self._wake_receiver.recv_bytes()
            for worker in idle:
                self._check(worker)

    def _check(self, worker: _Worker) -> None:
        """Take ``worker``'s "ready" if it sent it; replace it if it ended, or has not started
        within :data:`STARTUP_TIMEOUT_S` (unless a request took it meanwhile)."""
        with self._changed:
            if worker not in self._idle:
                return
            if not worker.ready and worker.connection.poll():
                with contextlib.suppress(EOFError, OSError):  # it ended: replaced below
                    worker.ready = worker.connection.recv_bytes() == READY
                if worker.ready:
                    self._starts_s.append(time.monotonic() - worker.started_at)
                    self._replaced = None
                    self._changed.notify_all()
                    logger.info("a worker process started in %.1f s", self._starts_s[-1])
            alive = worker.process.is_alive()
            if alive and (worker.ready or time.monotonic() < worker.started_at + STARTUP_TIMEOUT_S):
                return
            self._idle.remove(worker)
        if alive:
            why = f"did not start within STARTUP_TIMEOUT_S={STARTUP_TIMEOUT_S:g} s"
        else:
            why = f"ended ({worker.ending()}) while {'idle' if worker.ready else 'starting'}"
        self._replace(worker, why)

    def _replace(self, worker: _Worker, why: str) -> None:
        """Stop ``worker``, no longer idle nor busy, and start another in its place."""
        logger.warning("a worker process %s: replaced", why)
        worker.stop()
        replacement = _Worker(self._context, self._factory)
        with self._changed:
            self._replaced = why
            if not self._stopped:
                self._idle.append(replacement)
                self._wake()
                return
        replacement.stop()

    def _ready(self) -> int:
        """How many workers are ready: the busy ones and the idle ones that said so."""
        return self._busy + sum(worker.ready for worker in self._idle)

    def _wake(self) -> None:
        """Have the supervisor look at the idle workers again (called holding the lock, and
        only until :meth:`stop`, which closes the pipe once the supervisor has ended)."""
        self._wake_sender.send_bytes(b"")


_pool: WorkerPool | None = None
_pool_lock = threading.Lock()
_app_factory: Callable[[], Any] | None = None
_started = False
"""Whether the server started the workers (its lifespan, :func:`start`): ``/readyz`` then
waits for them."""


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
    """Start this process's workers (at the server's start): they get ready in the background,
    and :func:`problem` says when."""
    global _started
    pool()
    _started = True


def problem() -> str | None:
    """Why this process's workers cannot all take a large body at once, for ``/readyz``; None
    when they can, or when no server started them (an application whose lifespan did not run,
    in tests, starts them on first use and does not wait for them)."""
    current = _pool
    return current.problem() if _started and current is not None else None


def stop_pool() -> None:
    """Stop the workers (at the server's shutdown, and at this process's exit, before
    ``multiprocessing`` terminates them, which the supervisor would take for deaths)."""
    global _pool, _started
    with _pool_lock:
        if _pool is not None:
            _pool.stop()
            _pool = None
        _started = False


atexit.register(stop_pool)  # after multiprocessing.util's own exit handler: run before it


def answer(job: Job, time_limit_s: float) -> Reply:
    """``job`` answered by a worker; records the identifications it timed in this process's
    metrics. Raises :class:`WorkerError` for an exception the worker's app did not handle."""
    reply = pool().answer(job, time_limit_s)
    record_identifications(reply.identifications)
    if reply.error is not None:
        raise WorkerError(reply.error)
    return reply

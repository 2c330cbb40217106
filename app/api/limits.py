"""Limits on the work of one request: a bounded number of concurrent heavy computations (fits,
diagnoses), each run with its time limit (the compute budgets checked before computing are the
services': :mod:`app.services.budgets`).

Every number is a field of :class:`app.config.Settings` (README, "Limits and configuration").
Route usage::

    budgets.check_fit_budget(request)
    with limits.heavy("fit", request.time_limit_s) as time_limit_s:
        result = fit(model, measurement, free, priors, time_limit_s=time_limit_s)

``heavy`` blocks while it waits for a slot, so call it from a plain ``def`` route (FastAPI
runs those in its thread pool), never from an ``async def`` one.
"""

import math
import statistics
import threading
import time
from collections import deque
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache
from typing import Literal

from fastapi import HTTPException, status

from app.api.observability import timed_identification
from app.config import get_settings

HeavyKind = Literal["fit", "diagnosis", "simulation"]


MEASURED_DURATIONS = 32
"""How many of the latest heavy computations' durations ``Retry-After`` is estimated from."""


class HeavySlots:
    """At most ``slots`` heavy computations at once in this process.

    A request waits up to ``wait_s`` for a free slot, then gets a 503 whose ``Retry-After``
    (whole seconds) is when a slot should free for it (:meth:`retry_after_s`), from the
    measured durations of the latest computations. At most ``max_waiting`` requests wait at
    once; more get the 503 at once: each waiter holds a thread of the pool that every
    synchronous route shares, so an unbounded queue of fits would starve the light requests
    (and take longer than ``wait_s`` to refuse).
    """

    def __init__(self, slots: int, wait_s: float, max_waiting: int) -> None:
        self.slots = slots
        self.wait_s = wait_s
        self.max_waiting = max_waiting
        self._semaphore = threading.BoundedSemaphore(slots)
        self._lock = threading.Lock()
        self._waiting = 0
        # running computation -> (start, deadline), time.monotonic()
        self._running: dict[object, tuple[float, float]] = {}
        self._durations: deque[float] = deque(maxlen=MEASURED_DURATIONS)

    @contextmanager
    def slot(self, time_limit_s: float) -> Iterator[None]:
        """Hold one slot for a computation limited to ``time_limit_s``; 503 if none frees."""
        if not self._acquire():
            raise HTTPException(
                status.HTTP_503_SERVICE_UNAVAILABLE,
                detail="the server is running as many fits, diagnoses and large requests as "
                "it may "
                "(MAX_CONCURRENT_HEAVY, MAX_HEAVY_WAITING); retry after the Retry-After delay",
                headers={"Retry-After": str(self.retry_after_s())},
            )
        token = object()
        start = time.monotonic()
        with self._lock:
            self._running[token] = (start, start + time_limit_s)
        try:
            yield
        finally:
            with self._lock:
                del self._running[token]
                self._durations.append(time.monotonic() - start)
            self._semaphore.release()

    def _acquire(self) -> bool:
        """Take a slot, waiting up to ``wait_s`` unless ``max_waiting`` requests already wait."""
        if self._semaphore.acquire(blocking=False):
            return True
        with self._lock:
            if self._waiting >= self.max_waiting:
                return False
            self._waiting += 1
        try:
            return self._semaphore.acquire(timeout=self.wait_s)
        finally:
            with self._lock:
                self._waiting -= 1

    def retry_after_s(self) -> int:
        """Whole seconds until a slot should be free for one more request (at least 1).

        A computation is expected to take the median of the latest measured durations (its
        time limit until any was measured) and never past its time limit; one that has
        already run past that median is expected to run as long again as it has run (the
        median remaining life of a duration with a heavy tail), never past its time limit: a
        slot held 30 s by an outlier is not announced free in 1 s. The earliest running one
        ends then, and each ``slots`` requests already waiting take one more typical duration.
        """
        now = time.monotonic()
        with self._lock:
            typical = statistics.median(self._durations) if self._durations else None
            ends = [
                deadline
                if typical is None
                else min(max(start + typical, now + (now - start)), deadline)
                for start, deadline in self._running.values()
            ]
            waiting = self._waiting
        earliest = max(min(ends, default=now), now)
        queued_rounds = waiting // self.slots
        wait = earliest - now + queued_rounds * (typical or 0.0)
        return max(1, math.ceil(wait))


@lru_cache
def heavy_slots() -> HeavySlots:
    """This process's slots: ``MAX_CONCURRENT_HEAVY``, ``HEAVY_QUEUE_WAIT_S``,
    ``MAX_HEAVY_WAITING``."""
    settings = get_settings()
    return HeavySlots(
        settings.max_concurrent_heavy, settings.heavy_queue_wait_s, settings.max_heavy_waiting
    )


@contextmanager
def heavy(kind: HeavyKind, requested_s: float | None = None) -> Iterator[float]:
    """Hold one of this process's slots for a fit, a diagnosis or a simulation (simulate,
    verify, a fitted state-space export); yield its time limit, s.

    The limit is ``FIT_TIME_LIMIT_S`` (fits and simulations) or ``DIAGNOSIS_TIME_LIMIT_S``, or
    ``requested_s`` when
    the request asks for less. :func:`app.identification.fit.fit` and
    :func:`app.identification.diagnose.diagnose` stop at it and return their best result so
    far with a status. Raises a 503 with ``Retry-After`` when no slot frees in time.
    """
    settings = get_settings()
    limit = settings.diagnosis_time_limit_s if kind == "diagnosis" else settings.fit_time_limit_s
    if requested_s is not None:
        limit = min(limit, requested_s)
    with heavy_slots().slot(limit), timed_identification(kind):
        yield limit

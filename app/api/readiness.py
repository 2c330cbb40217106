"""The readiness probe's check of the study store, which a hung store cannot slow down.

One check runs at a time per store (``DATABASE_URL``), on a small thread pool of its own (not
the request threads, which busy fits may hold). A probe starts a check when none is running
and waits for the one in flight at most :data:`CHECK_TIMEOUT_S` from its start. Once a check
failed or overran that timeout, probes answer that failure at once, each starting the next
check when the last one ended, until a check passes: a down or hung store costs a probe
nothing, and its recovery is seen by the probe after the check that passes. While the store
passes, each probe waits for a fresh check, so that a failure is seen at once.
"""

import asyncio
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field

CHECK_TIMEOUT_S = 2.0
"""Longest a probe waits for the store's check, s (from the check's start)."""

_EXECUTOR = ThreadPoolExecutor(max_workers=4, thread_name_prefix="readiness")


@dataclass
class StoreReadiness:
    """The single-flight check of one store; :meth:`problem` is what a probe asks."""

    check: Callable[[], None]
    _lock: threading.Lock = field(default_factory=threading.Lock)
    _pending: Future[None] | None = None
    _started: float = 0.0
    _failure: str | None = None

    async def problem(self) -> str | None:
        """None when the store answers its check; else why not, for the probe's body."""
        now = time.monotonic()
        with self._lock:
            pending = self._pending
            fresh = pending is None or pending.done()
            if fresh:
                pending = self._pending = _EXECUTOR.submit(self.check)
                self._started = now
            started, failure = self._started, self._failure
        assert pending is not None
        if fresh:  # not under the lock: a check already done runs the callback right here
            pending.add_done_callback(self._ended)
        if failure is not None:
            return failure
        remaining = started + CHECK_TIMEOUT_S - now
        try:
            if remaining <= 0:
                raise TimeoutError
            await asyncio.wait_for(asyncio.shield(asyncio.wrap_future(pending)), remaining)
        except Exception as err:  # whatever the driver raises, the store cannot serve requests
            return self._failed(err)
        return None

    def _ended(self, check: Future[None]) -> None:
        """A check ended: its failure is the answer until one passes."""
        error = check.exception()
        if error is None:
            with self._lock:
                self._failure = None
        else:
            self._failed(error)

    def _failed(self, error: BaseException) -> str:
        reason = f"unreachable ({type(error).__name__})"
        with self._lock:
            self._failure = reason
        return reason


_checks: dict[str, StoreReadiness] = {}
_checks_lock = threading.Lock()


def readiness_of(url: str, check: Callable[[], None]) -> StoreReadiness:
    """The readiness of the store at ``url``, checked by ``check`` (one per URL)."""
    with _checks_lock:
        return _checks.setdefault(url, StoreReadiness(check))

"""The liveness probe's check that the process still makes progress on its request threads.

The synchronous routes (fits, studies, exports ...) and dependencies run on a pool of
``REQUEST_THREADS`` threads (anyio's default thread limiter). When every thread has been held
by the same requests for ``LIVENESS_STALL_S`` while other requests wait for one, no request
has been answered by a thread in that time: something holds them that none of the service's
limits bounds (a deadlock, a call that never returns). The process is wedged and ``/livez``
says so, so that the orchestrator restarts it. A busy process is not wedged: each of its
limits releases a thread well within the default stall (fits 10 s, diagnoses 30 s, large
bodies 60 s, a wait for a slot 5 s, the store's waits some 15 s), and new holders reset it.

The check is made when a probe asks, from what the last probes saw: a stall is seen at the
first probe at least ``LIVENESS_STALL_S`` after it began.
"""

import threading
import time
from dataclasses import dataclass, field

import anyio.to_thread


@dataclass
class ThreadProgress:
    """Whether the request threads progress; :meth:`problem` is what a probe asks."""

    stall_s: float
    _holders: frozenset[object] = frozenset()
    _since: float = 0.0
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def problem(self) -> str | None:
        """None while the request threads progress; else why not, for the probe's body."""
        statistics = anyio.to_thread.current_default_thread_limiter().statistics()
        return self.judge(
            frozenset(statistics.borrowers),
            statistics.total_tokens,
            statistics.tasks_waiting,
            time.monotonic(),
        )

    def judge(
        self, holders: frozenset[object], threads: float, waiting: int, now: float
    ) -> str | None:
        """The verdict when ``holders`` hold the threads (``threads`` of them) and ``waiting``
        requests wait for one, at ``now`` (s, monotonic)."""
        saturated = len(holders) >= threads and waiting > 0
        with self._lock:
            if not saturated or holders != self._holders:
                self._holders = holders if saturated else frozenset()
                self._since = now
                return None
            stalled_s = now - self._since
        if stalled_s < self.stall_s:
            return None
        return (
            f"wedged: all {len(holders)} request threads have been held by the same requests "
            f"for {stalled_s:.0f} s while {waiting} requests wait for one "
            f"(LIVENESS_STALL_S={self.stall_s:g})"
        )

"""A client-side deadline on every wait of a PostgreSQL connection for its server's answer.

The server bounds its own work (``statement_timeout``, ``lock_timeout``), but it cannot answer
when it, its host or the network hangs once a connection is open while the kernel or a proxy
still acknowledges: libpq then waits on the socket until TCP gives up, hours later, holding a
request's thread and one of the pool's connections all along. Here each statement (a cursor's
``execute`` or ``executemany``, which SQLAlchemy's statements, its pre-ping and raw cursors all
go through) and each ``commit`` and ``rollback`` must return within the connection's
``limit_s`` from its start. Past that, one watchdog thread, shared by every connection of the
process, shuts the connection's socket down: libpq's wait wakes, psycopg raises
:class:`psycopg.OperationalError` and marks the connection broken, and SQLAlchemy discards it.
"""

import contextlib
import heapq
import itertools
import os
import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Self, cast

import psycopg


class DeadlineConnection(psycopg.Connection[Any]):
    """A psycopg connection whose statements, commits and rollbacks each get ``limit_s``
    seconds to return (:func:`connect` opens one)."""

    limit_s: float
    """How long one call may wait for the server, s, before its socket is shut down."""

    def commit(self) -> None:
        with _WATCHDOG.bounded(self):
            super().commit()

    def rollback(self) -> None:
        with _WATCHDOG.bounded(self):
            super().rollback()


class DeadlineCursor(psycopg.Cursor[Any]):
    """A cursor of a :class:`DeadlineConnection`, whose executions are bounded like it."""

    def execute(self, *args: Any, **kwargs: Any) -> Self:
        with _WATCHDOG.bounded(cast(DeadlineConnection, self.connection)):
            return super().execute(*args, **kwargs)

    def executemany(self, *args: Any, **kwargs: Any) -> None:
        with _WATCHDOG.bounded(cast(DeadlineConnection, self.connection)):
            super().executemany(*args, **kwargs)


def connect(limit_s: float, *args: Any, **kwargs: Any) -> DeadlineConnection:
    """Open a connection (``psycopg.connect``'s arguments) whose every call that waits for the
    server is shut down after ``limit_s`` seconds; opening it is bounded by libpq's own
    ``connect_timeout``."""
    connection = DeadlineConnection.connect(*args, cursor_factory=DeadlineCursor, **kwargs)
    connection.limit_s = limit_s
    return connection


@dataclass(eq=False)
class _Call:
    """One call in flight on ``connection``; ``expired`` once the watchdog shut it down."""

    connection: DeadlineConnection
    pending: bool = True
    expired: bool = False


class _Watchdog:
    """A daemon thread that shuts down the socket of every connection whose call outlives its
    deadline; the calls wait in a heap, earliest deadline first."""

    def __init__(self) -> None:
        self._due: list[tuple[float, int, _Call]] = []  # (time.monotonic() deadline, order, call)
        self._order = itertools.count()
        self._changed = threading.Condition()
        self._thread: threading.Thread | None = None

    @contextmanager
    def bounded(self, connection: DeadlineConnection) -> Iterator[None]:
        """Watch the call made inside; its error names the deadline when it was shut down."""
        call = _Call(connection)
        with self._changed:
            entry = (time.monotonic() + connection.limit_s, next(self._order), call)
            heapq.heappush(self._due, entry)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="store-deadline")
                self._thread.daemon = True
                self._thread.start()
            if self._due[0] is entry:
                self._changed.notify()
        try:
            yield
        except psycopg.OperationalError as err:
            if call.expired:
                raise psycopg.OperationalError(
                    f"no answer from PostgreSQL within {connection.limit_s:g} s "
                    "(the client's deadline): the connection was shut down"
                ) from err
            raise
        finally:
            with self._changed:
                call.pending = False

    def _run(self) -> None:
        with self._changed:
            while True:
                now = time.monotonic()
                while self._due and (self._due[0][0] <= now or not self._due[0][2].pending):
                    call = heapq.heappop(self._due)[2]
                    if call.pending:
                        call.expired = True
                        _shut_down(call.connection)
                self._changed.wait(self._due[0][0] - now if self._due else None)


def _shut_down(connection: psycopg.Connection[Any]) -> None:
    """Shut ``connection``'s socket down both ways, which wakes whoever waits on it, through a
    duplicate of its descriptor (closing the connection's own is psycopg's business)."""
    with (
        contextlib.suppress(psycopg.Error, OSError),
        socket.socket(fileno=os.dup(connection.pgconn.socket)) as duplicate,
    ):
        duplicate.shutdown(socket.SHUT_RDWR)


_WATCHDOG = _Watchdog()

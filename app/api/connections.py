"""uvicorn's h11 protocol with connections bounded in number and in time: ``--http
app.api.connections:BoundedH11Protocol``.

**Heads.** uvicorn closes a keep-alive connection that stays idle for ``--timeout-keep-alive``
seconds after a response, but not one that has sent nothing since it opened, nor one that sends
part of a head and stops: each holds a descriptor for as long as the client likes, and 20,400
of them filled the server's 20,000 and failed every probe. Here every connection must complete
a request head within ``--timeout-keep-alive`` seconds (5 by default) of opening or of its
previous response, else it is closed. A head is at most 64 KiB
(``--h11-max-incomplete-event-size``): on any link a client uses it arrives well within that.
The body's own time limit is ``BODY_READ_TIMEOUT_S`` (:mod:`app.api.middleware`).

**Answers.** An answer is written into the connection's buffer whole, and stays there, in this
process's memory, until the client reads it: 20 clients that asked for 78 MB each and read
nothing held 2.2 GB for as long as they stayed. Here, once the buffer is over its high-water
mark (the transport paused writing), it must shrink within ``RESPONSE_WRITE_TIMEOUT_S`` seconds,
and again every as many seconds until it is drained, else the connection is aborted and the
buffer freed: a client that reads slowly keeps its answer, one that stops reading loses it.

**Number.** Past ``MAX_CONNECTIONS`` open connections (by default the process's descriptor
limit less :data:`RESERVED_DESCRIPTORS`), each new connection closes the one that has been idle
(waiting for a request head) the longest: the descriptors never run out, so a probe's
connection is accepted and answered under any number of idle ones. Connections busy with a
request are never closed for room; their number is bounded by the request threads and the
body, head and write timeouts. uvicorn's own ``--limit-concurrency`` is no help here: past it,
it answers every request a 503, the probes included.
"""

import asyncio
import logging
import resource

import h11
from uvicorn.protocols.http.h11_impl import H11Protocol

from app.config import get_settings

logger = logging.getLogger(__name__)

RESERVED_DESCRIPTORS = 256
"""Descriptors kept for other than client connections under the default ``MAX_CONNECTIONS``:
the listening socket, the store's connections (5 pooled, 5 waiting), each worker's pipe and
process sentinel, log files, libraries' files; a server at rest holds 24 (``ls
/proc/<pid>/fd``)."""


def max_connections() -> int:
    """``MAX_CONNECTIONS``, or the descriptor limit (``RLIMIT_NOFILE``, soft) less
    :data:`RESERVED_DESCRIPTORS`, at least 1."""
    configured = get_settings().max_connections
    if configured is not None:
        return configured
    soft, _ = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft == resource.RLIM_INFINITY:
        soft = 1 << 20
    return max(1, soft - RESERVED_DESCRIPTORS)


class BoundedH11Protocol(H11Protocol):
    """:class:`H11Protocol` that closes a connection whose next request head is not complete
    within ``timeout_keep_alive`` seconds, one whose client stops reading its answer for
    ``RESPONSE_WRITE_TIMEOUT_S`` seconds, and the longest idle one past ``MAX_CONNECTIONS``."""

    _head_timer: asyncio.TimerHandle | None = None
    _write_timer: asyncio.TimerHandle | None = None
    _buffered = 0
    _idle: "dict[BoundedH11Protocol, None]" = {}
    """This process's connections waiting for a request head, the longest waiting first."""

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._make_room()
        self._arm()

    def _make_room(self) -> None:
        """Close the longest idle connections while more than ``MAX_CONNECTIONS`` are open."""
        excess = len(self.connections) - max_connections()
        while excess > 0 and self._idle:
            oldest = next(iter(self._idle))
            oldest._disarm()
            oldest.transport.close()
            excess -= 1

    def data_received(self, data: bytes) -> None:
        super().data_received(data)
        if self.conn.their_state is not h11.IDLE:  # a whole head arrived: the request is on
            self._disarm()

    def on_response_complete(self) -> None:
        super().on_response_complete()
        if not self.transport.is_closing() and self.conn.their_state is h11.IDLE:
            self._arm()  # waiting for the next head (a pipelined one has already disarmed it)

    def pause_writing(self) -> None:
        super().pause_writing()
        self._buffered = self.transport.get_write_buffer_size()
        self._watch_writes()

    def resume_writing(self) -> None:
        self._stop_watching_writes()
        super().resume_writing()

    def connection_lost(self, exc: Exception | None) -> None:
        self._disarm()
        self._stop_watching_writes()
        super().connection_lost(exc)

    def _arm(self) -> None:
        self._disarm()
        self._head_timer = self.loop.call_later(self.timeout_keep_alive, self._head_timed_out)
        self._idle[self] = None

    def _disarm(self) -> None:
        self._idle.pop(self, None)
        if self._head_timer is not None:
            self._head_timer.cancel()
            self._head_timer = None

    def _head_timed_out(self) -> None:
        self._disarm()
        if not self.transport.is_closing() and self.conn.their_state is h11.IDLE:
            logger.debug("closing %s: no complete request head in time", self.client)
            self.transport.close()

    def _watch_writes(self) -> None:
        timeout_s = get_settings().response_write_timeout_s
        self._write_timer = self.loop.call_later(timeout_s, self._writes_checked)

    def _stop_watching_writes(self) -> None:
        if self._write_timer is not None:
            self._write_timer.cancel()
            self._write_timer = None

    def _writes_checked(self) -> None:
        """The client read nothing since the last check: abort (frees the buffer)."""
        self._write_timer = None
        buffered = self.transport.get_write_buffer_size()
        if buffered < self._buffered:
            self._buffered = buffered
            self._watch_writes()
            return
        logger.warning("aborting %s: %d bytes of answer unread for RESPONSE_WRITE_TIMEOUT_S",
                       self.client, buffered)  # fmt: skip
        self.transport.abort()

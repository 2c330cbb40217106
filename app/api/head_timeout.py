"""uvicorn's h11 protocol with request heads bounded in time: ``--http
app.api.head_timeout:BoundedHeadH11Protocol``.

uvicorn closes a keep-alive connection that stays idle for ``--timeout-keep-alive`` seconds after
a response, but not one that has sent nothing since it opened, nor one that sends part of a head
and stops: each holds a descriptor for as long as the client likes, and 20,400 of them filled
the server's 20,000 and failed every probe. Here every connection must complete a request head
within ``--timeout-keep-alive`` seconds (5 by default) of opening or of its previous response,
else it is closed. A head is at most 64 KiB (``--h11-max-incomplete-event-size``): on any link a
client uses it arrives well within that. The body's own time limit is ``BODY_READ_TIMEOUT_S``
(:mod:`app.api.middleware`).
"""

import asyncio
import logging

import h11
from uvicorn.protocols.http.h11_impl import H11Protocol

logger = logging.getLogger(__name__)


class BoundedHeadH11Protocol(H11Protocol):
    """:class:`H11Protocol` that closes a connection whose next request head is not complete
    within ``timeout_keep_alive`` seconds."""

    _head_timer: asyncio.TimerHandle | None = None

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._arm()

    def data_received(self, data: bytes) -> None:
        super().data_received(data)
        if self.conn.their_state is not h11.IDLE:  # a whole head arrived: the request is on
            self._disarm()

    def on_response_complete(self) -> None:
        super().on_response_complete()
        if not self.transport.is_closing() and self.conn.their_state is h11.IDLE:
            self._arm()  # waiting for the next head (a pipelined one has already disarmed it)

    def connection_lost(self, exc: Exception | None) -> None:
        self._disarm()
        super().connection_lost(exc)

    def _arm(self) -> None:
        self._disarm()
        self._head_timer = self.loop.call_later(self.timeout_keep_alive, self._head_timed_out)

    def _disarm(self) -> None:
        if self._head_timer is not None:
            self._head_timer.cancel()
            self._head_timer = None

    def _head_timed_out(self) -> None:
        self._head_timer = None
        if not self.transport.is_closing() and self.conn.their_state is h11.IDLE:
            logger.debug("closing %s: no complete request head in time", self.client)
            self.transport.close()

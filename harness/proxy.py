"""A TCP proxy on loopback that a test can pause: the store "hung" without stopping it.

While it forwards, bytes pass both ways between a client and ``upstream``. Paused, it still
accepts connections but moves no byte on any of them, new or old: what a client sees of a
database whose host froze (its kernel still acknowledges). Without an upstream it never
forwards: a database that accepts connections and then says nothing.
"""

import contextlib
import socket
import threading
from collections.abc import Iterator
from contextlib import contextmanager


class StallingProxy:
    """Listen on a free loopback port; forward to ``upstream`` unless paused."""

    def __init__(self, upstream: tuple[str, int] | None) -> None:
        self.upstream = upstream
        self.forwarding = threading.Event()
        if upstream is not None:
            self.forwarding.set()
        self._listener = socket.create_server(("127.0.0.1", 0))
        self.port = int(self._listener.getsockname()[1])
        self._sockets: list[socket.socket] = [self._listener]
        self._closed = threading.Event()
        threading.Thread(target=self._accept, daemon=True).start()

    def pause(self) -> None:
        """Stop moving bytes, on open connections and new ones."""
        self.forwarding.clear()

    def resume(self) -> None:
        """Forward again (when there is an upstream)."""
        if self.upstream is not None:
            self.forwarding.set()

    def close(self) -> None:
        """Close the listener and every connection."""
        self._closed.set()
        self.forwarding.set()  # release the pumps, which then find their sockets closed
        for sock in self._sockets:
            with contextlib.suppress(OSError):
                sock.close()

    def _accept(self) -> None:
        while not self._closed.is_set():
            try:
                client, _ = self._listener.accept()
            except OSError:
                return
            self._sockets.append(client)
            threading.Thread(target=self._connect, args=(client,), daemon=True).start()

    def _connect(self, client: socket.socket) -> None:
        self.forwarding.wait()
        if self._closed.is_set() or self.upstream is None:
            return
        server = socket.create_connection(self.upstream)
        self._sockets.append(server)
        for source, target in ((client, server), (server, client)):
            threading.Thread(target=self._pump, args=(source, target), daemon=True).start()

    def _pump(self, source: socket.socket, target: socket.socket) -> None:
        with contextlib.suppress(OSError):
            while not self._closed.is_set():
                self.forwarding.wait()
                data = source.recv(65536)
                if not data:
                    break
                self.forwarding.wait()  # paused meanwhile: hold the bytes
                target.sendall(data)
        for sock in (source, target):
            with contextlib.suppress(OSError):
                sock.shutdown(socket.SHUT_RDWR)


@contextmanager
def stalling_proxy(upstream: tuple[str, int] | None) -> Iterator[StallingProxy]:
    """A :class:`StallingProxy`, closed on exit."""
    proxy = StallingProxy(upstream)
    try:
        yield proxy
    finally:
        proxy.close()

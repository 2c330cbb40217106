"""ASGI middleware of the service."""

import asyncio

from starlette.exceptions import HTTPException
from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send


class BodySizeLimit:
    """Refuse with 413 a request body larger than ``max_bytes``.

    A declared ``Content-Length`` above the limit is refused before the body is read (uvicorn
    rejects malformed lengths itself). A body without one (``Transfer-Encoding: chunked``) is
    counted as it arrives: the chunk that crosses the limit raises a 413 ``HTTPException``,
    which FastAPI passes through its body parsing to the exception handlers, so the route
    never runs on a truncated body.
    """

    def __init__(self, app: ASGIApp, *, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        length = dict(scope.get("headers", ())).get(b"content-length")
        if length is not None and length.isdigit() and int(length) > self.max_bytes:
            response = JSONResponse({"detail": self.message(int(length))}, status_code=413)
            await response(scope, receive, send)
            return
        await self.app(scope, self.counting(receive), send)

    def counting(self, receive: Receive) -> Receive:
        """``receive`` that raises a 413 once the body read so far exceeds the limit."""
        received = 0

        async def receive_counted() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    raise HTTPException(413, detail=self.message(received, at_least=True))
            return message

        return receive_counted

    def message(self, size: int, *, at_least: bool = False) -> str:
        """The 413's detail: the size and the setting that limits it."""
        size_text = f"at least {size}" if at_least else f"{size}"
        return f"request body of {size_text} bytes exceeds MAX_BODY_BYTES={self.max_bytes}"


class HeaderSizeLimit:
    """Refuse with 431 a request whose headers (names and values) exceed ``max_bytes``.

    The server has read the head by then: this bounds what the app works with. The head's
    memory is bounded by the server itself, ``--h11-max-incomplete-event-size`` (Makefile,
    Dockerfile); httptools, uvicorn's default when installed, has no such bound.
    """

    def __init__(self, app: ASGIApp, *, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            size = sum(len(name) + len(value) for name, value in scope.get("headers", ()))
            if size > self.max_bytes:
                detail = f"request headers of {size} bytes exceed MAX_HEADER_BYTES={self.max_bytes}"
                response = JSONResponse({"detail": detail}, status_code=431)
                await response(scope, receive, send)
                return
        await self.app(scope, receive, send)


class BodyReadTimeout:
    """Answer 408 when a request body has not arrived ``timeout_s`` after the app first asked
    for it (a stalled or trickling client would hold a connection and its buffers forever).

    The deadline covers the whole body; once it is complete, ``receive`` is passed through (a
    response may wait for the client's disconnect).
    """

    def __init__(self, app: ASGIApp, *, timeout_s: float) -> None:
        self.app = app
        self.timeout_s = timeout_s

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        await self.app(scope, self.timed(receive), send)

    def timed(self, receive: Receive) -> Receive:
        """``receive`` that raises a 408 ``HTTPException`` past the body's deadline."""
        deadline: float | None = None
        complete = False

        async def receive_timed() -> Message:
            nonlocal deadline, complete
            if complete:
                return await receive()
            loop = asyncio.get_running_loop()
            deadline = deadline or loop.time() + self.timeout_s
            try:
                message = await asyncio.wait_for(receive(), max(deadline - loop.time(), 0.0))
            except TimeoutError:
                limit = f"BODY_READ_TIMEOUT_S={self.timeout_s:g}"
                detail = f"the request body did not arrive within {limit} s"
                raise HTTPException(408, detail=detail, headers={"Connection": "close"}) from None
            complete = message["type"] != "http.request" or not message.get("more_body", False)
            return message

        return receive_timed

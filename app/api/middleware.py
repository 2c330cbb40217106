"""ASGI middleware of the service."""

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

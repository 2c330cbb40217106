"""ASGI middleware of the service."""

from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Receive, Scope, Send


class BodySizeLimit:
    """Refuse with 413 a request whose declared ``Content-Length`` exceeds ``max_bytes``, before
    reading its body (uvicorn rejects malformed lengths itself)."""

    def __init__(self, app: ASGIApp, *, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        length = dict(scope.get("headers", ())).get(b"content-length", b"0")
        if scope["type"] == "http" and length.isdigit() and int(length) > self.max_bytes:
            message = f"request body of {int(length)} bytes exceeds MAX_BODY_BYTES={self.max_bytes}"
            response = JSONResponse({"detail": message}, status_code=413)
            await response(scope, receive, send)
            return
        await self.app(scope, receive, send)

"""Large request bodies handled off the event loop.

Decoding a JSON body of megabytes, validating it and estimating the frequency response of its
time histories (all of which FastAPI does before the route runs) take a large fraction of a
second of CPU. On the event loop, a flood of such bodies would delay every other request,
``/livez`` included. A request whose body holds at least ``OFFLOAD_BODY_BYTES`` is therefore
read on the event loop (bounded by ``MAX_BODY_BYTES`` and ``BODY_READ_TIMEOUT_S``), then handled
whole, from decoding to the rendered response, on a worker thread with an event loop of its
own; at most ``MAX_CONCURRENT_HEAVY`` at once, as for fits (a request waits up to
``HEAVY_QUEUE_WAIT_S`` for its turn, then gets a 503 with ``Retry-After``).

The route's handler finds the body already read (Starlette keeps it on the request), so it
never calls the event loop's ``receive`` from the worker.
"""

import threading
from collections.abc import Awaitable, Callable
from functools import lru_cache

import anyio
import anyio.to_thread
from fastapi import HTTPException, Request, Response, status

from app.config import get_settings

Handler = Callable[[Request], Awaitable[Response]]


@lru_cache
def _turns() -> threading.BoundedSemaphore:
    """This process's turns at handling a large body: ``MAX_CONCURRENT_HEAVY``."""
    return threading.BoundedSemaphore(get_settings().max_concurrent_heavy)


async def handle(handler: Handler, request: Request) -> Response:
    """``handler(request)``, on a worker thread when the request's body is large."""
    if not _may_have_large_body(request):
        return await handler(request)
    body = await request.body()
    if len(body) < get_settings().offload_body_bytes:
        return await handler(request)
    return await anyio.to_thread.run_sync(_handle_in_worker, handler, request)


def _may_have_large_body(request: Request) -> bool:
    length = request.headers.get("content-length")
    if length is not None:
        return length.isdigit() and int(length) >= get_settings().offload_body_bytes
    return "transfer-encoding" in request.headers


def _handle_in_worker(handler: Handler, request: Request) -> Response:
    settings = get_settings()
    turns = _turns()
    if not turns.acquire(timeout=settings.heavy_queue_wait_s):
        raise HTTPException(
            status.HTTP_503_SERVICE_UNAVAILABLE,
            detail="the server is handling as many large request bodies as it may "
            "(MAX_CONCURRENT_HEAVY); retry after the Retry-After delay",
            headers={"Retry-After": "1"},
        )
    try:
        return anyio.run(handler, request)
    finally:
        turns.release()

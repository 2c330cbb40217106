"""A long computation answered as a stream of progress events, for a client that asks for one
with ``Accept: application/x-ndjson`` (newline-delimited JSON, as Docker's and Ollama's APIs
stream their progress).

Each line is one JSON object with an ``event``:

- ``{"event": "progress", "stage": "trying actuator_lag", "done": 3, "total": 12}`` as each
  stage starts (``done`` of ``total`` stages are finished);
- then exactly one of ``{"event": "result", "status": 200, "body": {...}}``, the answer the
  request would have had without streaming, or ``{"event": "error", "status": 422,
  "body": {"detail": ...}}``, the error it would have had (the HTTP status of the stream
  itself is 200: it was sent before the outcome was known).

Closing the connection cancels the computation: it stops as its next stage starts (within one
candidate's refit, a few seconds), frees its slot, and stores nothing. Errors found before the
computation starts (validation, budgets, a full server) are plain HTTP errors, as without
streaming. A request answered by a worker process (a large body, :mod:`app.api.offload`)
streams all its lines at the end.
"""

import asyncio
import contextlib
import json
import logging
import queue
import threading
from collections.abc import AsyncIterator, Callable
from typing import Any

import orjson
from fastapi import Request
from fastapi.responses import StreamingResponse
from starlette.background import BackgroundTask
from starlette.responses import Response

NDJSON = "application/x-ndjson"
POLL_S = 0.1
"""How often the stream looks for a new event, s: stages last seconds, so the lag is small."""

STREAMED: dict[int | str, dict[str, Any]] = {
    200: {
        "description": "The answer as JSON; with `Accept: application/x-ndjson`, one JSON "
        'event per line: `{"event": "progress", "stage", "done", "total"}` as each stage '
        "starts, then one "
        '`{"event": "result", "status": 200, "body"}` (the JSON answer) or '
        '`{"event": "error", "status", "body"}` (the error it would have been). Closing the '
        "connection cancels the work.",
        "content": {NDJSON: {"schema": {"type": "string"}}},
    }
}
"""The OpenAPI description of a route's streamed answer (its ``responses``)."""

Progress = Callable[[str, int, int], None]
"""A stage's description, the stages done, the stages in all (as the services take it)."""
logger = logging.getLogger(__name__)


class CancelledError(Exception):
    """The client closed the connection: the computation stops at its next stage."""


def wants_progress(request: Request) -> bool:
    """Whether the request asks for a stream of progress events (``Accept`` names NDJSON)."""
    return NDJSON in request.headers.get("accept", "")


def stream(
    request: Request, work: Callable[[Progress], Any], release: Callable[[], None]
) -> Response:
    """Start ``work(progress)`` on a thread of its own now and answer with its events.

    ``work`` returns the answer's plain data (its JSON body) or raises what the route would
    raise; ``release`` (the heavy slot's) is called on that thread once ``work`` has ended,
    cancelled or not.
    """
    events: queue.SimpleQueue[tuple[bytes, bool]] = queue.SimpleQueue()  # (line, last)
    cancelled = threading.Event()

    def progress(stage: str, done: int, total: int) -> None:
        if cancelled.is_set():
            raise CancelledError
        events.put(
            (_line({"event": "progress", "stage": stage, "done": done, "total": total}), False)
        )

    def run() -> None:
        try:
            events.put((_line({"event": "result", "status": 200, "body": work(progress)}), True))
        except CancelledError:
            logger.info("%s %s cancelled by the client", request.method, request.url.path)
        except Exception as err:  # rendered as the route's error handlers render it
            events.put((_line(_error_event(request, err)), True))
        finally:
            release()

    threading.Thread(target=run, name="progress-stream", daemon=True).start()

    async def lines() -> AsyncIterator[bytes]:
        try:
            while True:
                try:
                    line, last = events.get_nowait()
                except queue.Empty:
                    await asyncio.sleep(POLL_S)
                    continue
                yield line
                if last:
                    return
        finally:
            cancelled.set()  # the client went away (or the answer is sent: then a no-op)

    # The background task runs however the stream ends, even if it never started (a client
    # gone before its first line): then it is what cancels the work.
    return StreamingResponse(lines(), media_type=NDJSON, background=BackgroundTask(cancelled.set))


def _line(event: dict[str, Any]) -> bytes:
    """One NDJSON line (orjson, as :class:`app.api.responses.FastJSONResponse` renders)."""
    return orjson.dumps(event, option=orjson.OPT_SERIALIZE_NUMPY) + b"\n"


def _error_event(request: Request, err: Exception) -> dict[str, Any]:
    """``err`` as the error event of the response the app's handlers would give it."""
    handlers = request.app.exception_handlers
    handler = next((handlers[kind] for kind in type(err).__mro__ if kind in handlers), None)
    response = None
    if handler is not None:
        with contextlib.suppress(Exception):
            response = asyncio.run(handler(request, err))
    if response is None:
        logger.error("unhandled error in a progress stream", exc_info=err)
        return {"event": "error", "status": 500, "body": {"detail": "Internal Server Error"}}
    return {"event": "error", "status": response.status_code, "body": json.loads(response.body)}

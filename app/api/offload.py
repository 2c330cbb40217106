"""Large request bodies answered by worker processes (:mod:`app.api.workers`).

A request whose body holds at least ``OFFLOAD_BODY_BYTES`` is read on the event loop (bounded
by ``MAX_BODY_BYTES`` and ``BODY_READ_TIMEOUT_S``), then answered whole, from decoding to the
rendered response, by a worker process, under one of the ``MAX_CONCURRENT_HEAVY`` slots that
fits take too, within ``WORKER_TIME_LIMIT_S``. A route whose small request asks for a large
answer hands it to a worker the same way (:func:`by_a_worker`). The other requests are
answered here.
"""

from collections.abc import Awaitable, Callable

import anyio.to_thread
from fastapi import Request, Response

from app.api import workers
from app.api.limits import heavy_slots
from app.config import get_settings

Handler = Callable[[Request], Awaitable[Response]]


async def handle(handler: Handler, request: Request) -> Response:
    """``handler(request)``, or its response from a worker when the request's body is large."""
    if workers.in_worker() or not _may_have_large_body(request):
        return await handler(request)
    body = await request.body()
    if len(body) < get_settings().offload_body_bytes:
        return await handler(request)
    return await by_a_worker(request)


async def by_a_worker(request: Request) -> Response:
    """The response to ``request`` (its body read), rendered by a worker process: for a large
    body, or a route's large answer, whose building would hold this process's interpreter
    (and delay the probes) for tens of milliseconds."""
    scope = {key: request.scope[key] for key in workers.SCOPE_KEYS if key in request.scope}
    job = workers.Job(scope, await request.body())
    reply = await anyio.to_thread.run_sync(_answered_by_a_worker, job)
    response = Response(content=reply.body, status_code=reply.status)
    response.raw_headers = reply.headers
    return response


def _may_have_large_body(request: Request) -> bool:
    length = request.headers.get("content-length")
    if length is not None:
        return length.isdigit() and int(length) >= get_settings().offload_body_bytes
    return "transfer-encoding" in request.headers


def _answered_by_a_worker(job: workers.Job) -> workers.Reply:
    """``job`` answered by a worker once a slot is free (a 503 when none frees in time)."""
    time_limit_s = get_settings().worker_time_limit_s
    with heavy_slots().slot(time_limit_s):
        return workers.answer(job, time_limit_s)

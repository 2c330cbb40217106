"""What the service tells its operators: one JSON log line per request, carrying a request id
that is echoed in the response, and Prometheus metrics per route template.

Metrics (``GET /metrics``):

- ``http_requests_total{method, route, status}``: requests answered;
- ``http_request_duration_seconds{method, route}``: latency histogram, from the first byte
  of the request reaching the app to the last byte of the response;
- ``identification_duration_seconds{kind}``: wall-clock duration of fits and diagnoses
  (``kind`` is ``fit`` or ``diagnosis``).

``route`` is the matched route's template (``/v1/presets/{name}``), or ``unmatched``;
``method`` is one of :data:`METHODS`, or ``other``; ``status`` is a status the service chose: so
the number of series stays bounded whatever paths and methods clients try (the log line keeps
the request's own method and path). With several worker processes
per server, set ``PROMETHEUS_MULTIPROC_DIR`` to an empty folder shared by the workers, and
``/metrics`` aggregates them (prometheus_client's multiprocess mode).
"""

import json
import logging
import os
import re
import sys
import time
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime

from prometheus_client import (
    REGISTRY,
    CollectorRegistry,
    Counter,
    Histogram,
    generate_latest,
    multiprocess,
)
from starlette.types import ASGIApp, Message, Receive, Scope, Send

REQUEST_ID_HEADER = "X-Request-ID"
REQUEST_ID_PATTERN = re.compile(r"[A-Za-z0-9._:-]{1,128}")
"""Request ids a client may choose; any other value is replaced by a generated one."""

ACCESS_LOGGER = "app.access"
ERROR_LOGGER = "app.errors"

METHODS = frozenset({"GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS", "CONNECT",
                     "TRACE"})  # fmt: skip
"""The methods HTTP defines (RFC 9110, PATCH: RFC 5789): the ``method`` label's values, with
``other`` for any other token a client sends."""

REQUESTS = Counter("http_requests_total", "HTTP requests answered.", ["method", "route", "status"])
LATENCY = Histogram(
    "http_request_duration_seconds",
    "Time from a request's arrival to its last response byte, s.",
    ["method", "route"],
    buckets=(0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60),
)
IDENTIFICATION = Histogram(
    "identification_duration_seconds",
    "Wall-clock duration of one fit or diagnosis, s.",
    ["kind"],
    buckets=(0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 20, 30, 60),
)


class RequestObservation:
    """ASGI middleware: request id, access log line and request metrics of every request.

    The request id is the client's ``X-Request-ID`` when it is a plain token (letters, digits,
    ``._:-``, at most 128 characters), otherwise a new UUID; the response carries it in the
    same header, the log line holds it, and so does the scope's ``state`` (``request_id``), for
    :class:`UnhandledErrors`, which answers the app's unhandled exceptions.
    """

    def __init__(self, app: ASGIApp) -> None:
        self.app = app
        self.logger = logging.getLogger(ACCESS_LOGGER)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        request_id = _request_id(scope)
        scope.setdefault("state", {})["request_id"] = request_id
        header = (REQUEST_ID_HEADER.lower().encode(), request_id.encode())
        status = 500  # unless the app starts a response
        start = time.perf_counter()

        async def send_with_id(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = message["status"]
                message["headers"] = [*message.get("headers", ()), header]
            await send(message)

        try:
            await self.app(scope, receive, send_with_id)
        finally:
            self.observe(scope, request_id, status, time.perf_counter() - start)

    def observe(self, scope: Scope, request_id: str, status: int, duration_s: float) -> None:
        """Count the request, time it, and write its log line."""
        route = getattr(scope.get("route"), "path", "unmatched")
        method = scope["method"]
        label = method if method in METHODS else "other"
        REQUESTS.labels(label, route, str(status)).inc()
        LATENCY.labels(label, route).observe(duration_s)
        if self.logger.isEnabledFor(logging.INFO):
            self.logger.info(
                "request",
                extra={
                    "request_id": request_id,
                    "method": method,
                    "route": route,
                    "path": scope["path"],
                    "status": status,
                    "duration_ms": round(duration_s * 1e3, 3),
                },
            )


class UnhandledErrors:
    """ASGI middleware: an exception that escapes the app is logged as a JSON line with the
    request id (set by :class:`RequestObservation`) and its traceback, and answered with a
    JSON 500 naming the request id when no response has started (else raised again: nothing
    more can be sent), instead of Starlette's plain-text one. Added inside the CORS middleware,
    so that the 500 carries its headers as every other answer does: Starlette renders the
    unhandled errors outside every middleware."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app
        self.errors = logging.getLogger(ERROR_LOGGER)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def send_tracked(message: Message) -> None:
            nonlocal started
            started = started or message["type"] == "http.response.start"
            await send(message)

        try:
            await self.app(scope, receive, send_tracked)
        except Exception:
            request_id = scope["state"]["request_id"]
            self.errors.exception("unhandled error", extra={"request_id": request_id})
            if started:
                raise
            await _internal_error(send, request_id)


async def _internal_error(send: Send, request_id: str) -> None:
    """A JSON 500 that names the request id (the log line with the traceback holds it too)."""
    body = json.dumps({"detail": f"internal error; request id {request_id}"}).encode()
    await send({"type": "http.response.start", "status": 500,
                "headers": [(b"content-type", b"application/json"),
                            (b"content-length", str(len(body)).encode())]})  # fmt: skip
    await send({"type": "http.response.body", "body": body})


def _request_id(scope: Scope) -> str:
    for name, value in scope["headers"]:
        if name == b"x-request-id":
            text: str = value.decode("latin-1")
            if REQUEST_ID_PATTERN.fullmatch(text):
                return text
            break
    return uuid.uuid4().hex


_reported: list[tuple[str, float]] | None = None
"""In a worker process (:mod:`app.api.workers`), the job's identifications (kind, s), which
the worker reports to the server's process, whose metrics are the ones exposed."""


@contextmanager
def timed_identification(kind: str) -> Iterator[None]:
    """Record the duration of the enclosed fit or diagnosis in ``identification_duration``."""
    start = time.perf_counter()
    try:
        yield
    finally:
        duration_s = time.perf_counter() - start
        if _reported is None:
            IDENTIFICATION.labels(kind).observe(duration_s)
        else:  # counted once, by the server's process
            _reported.append((kind, duration_s))


@contextmanager
def reported_identifications() -> Iterator[list[tuple[str, float]]]:
    """The identifications (kind, duration in s) timed within, for a worker to report."""
    global _reported
    _reported = []
    try:
        yield _reported
    finally:
        _reported = None


def record_identifications(identifications: list[tuple[str, float]]) -> None:
    """Record in ``identification_duration`` the identifications a worker reported."""
    for kind, duration_s in identifications:
        IDENTIFICATION.labels(kind).observe(duration_s)


def metrics_text() -> bytes:
    """The metrics in Prometheus' text format (aggregated over workers in multiprocess mode)."""
    if "PROMETHEUS_MULTIPROC_DIR" not in os.environ:
        return generate_latest(REGISTRY)
    registry = CollectorRegistry()
    # prometheus_client leaves MultiProcessCollector.__init__ unannotated
    multiprocess.MultiProcessCollector(registry)  # type: ignore[no-untyped-call]
    return generate_latest(registry)


# -- JSON logs --------------------------------------------------------------------------------
RECORD_FIELDS = frozenset(vars(logging.LogRecord("", 0, "", 0, "", None, None))) | {"message"}
"""Attributes every log record has; the others are a call's ``extra`` fields."""


class JSONFormatter(logging.Formatter):
    """One JSON object per record: time (UTC, ISO 8601), level, logger, message, the
    ``extra`` fields, and the formatted exception, if any."""

    def format(self, record: logging.LogRecord) -> str:
        entry = {
            "time": datetime.fromtimestamp(record.created, UTC).isoformat(timespec="milliseconds"),
            "level": record.levelname.lower(),
            "logger": record.name,
            "message": record.getMessage(),
        }
        entry.update((k, v) for k, v in vars(record).items() if k not in RECORD_FIELDS)
        if record.exc_info:
            entry["exception"] = self.formatException(record.exc_info)
        return json.dumps(entry, default=str)


def configure_logging(*, access_log: bool) -> None:
    """JSON lines on stderr for the ``app`` loggers; the access lines only if ``access_log``."""
    logger = logging.getLogger("app")
    if not any(isinstance(h.formatter, JSONFormatter) for h in logger.handlers):
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(JSONFormatter())
        logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    logger.propagate = False
    logging.getLogger(ACCESS_LOGGER).setLevel(logging.INFO if access_log else logging.WARNING)

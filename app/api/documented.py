"""The answers any route may give besides its own, as the OpenAPI document states them: the
limits the middleware enforces on every request, and the 503 of a server whose compute slots
are all taken (:mod:`app.api.limits`, :mod:`app.api.workers`)."""

from typing import Any

from fastapi import status

Responses = dict[int | str, dict[str, Any]]

RETRY_AFTER: dict[str, Any] = {
    "Retry-After": {
        "description": "Seconds to wait before retrying.",
        "required": True,
        "schema": {"type": "integer", "minimum": 0},
    }
}

LIMITS: Responses = {
    status.HTTP_408_REQUEST_TIMEOUT: {
        "description": "The body did not arrive within BODY_READ_TIMEOUT_S; the connection is "
        "closed."
    },
    status.HTTP_413_CONTENT_TOO_LARGE: {"description": "Body over MAX_BODY_BYTES."},
    status.HTTP_431_REQUEST_HEADER_FIELDS_TOO_LARGE: {
        "description": "Request head over MAX_HEADER_BYTES."
    },
}
"""What the middleware answers to any request, before its route runs."""

BUSY: Responses = {
    status.HTTP_503_SERVICE_UNAVAILABLE: {
        "description": "No slot of MAX_CONCURRENT_HEAVY freed in time for a fit, a diagnosis, a "
        "simulation or a large body, or the worker handling a large body ran past "
        "WORKER_TIME_LIMIT_S: retry after Retry-After.",
        "headers": RETRY_AFTER,
    }
}
"""What a compute route answers when the server is too busy for it."""

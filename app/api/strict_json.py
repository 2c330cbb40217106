"""Request bodies decoded strictly (:mod:`app.schemas.json_text`): every router of the API
uses :class:`StrictJSONRoute`, whose requests decode their JSON with
:func:`app.schemas.json_text.loads` instead of ``json.loads``.

A refused body raises a ``json.JSONDecodeError``, which FastAPI answers as its 422
``json_invalid`` at ``["body", <position>]``; the reason is in ``ctx.error`` and, through
:func:`app.api.errors.validation_error_handler`, in the message.
"""

from collections.abc import Callable, Coroutine
from typing import Any

from fastapi import Request, Response
from fastapi.routing import APIRoute

from app.api import offload
from app.schemas import json_text


class StrictJSONRequest(Request):
    """A request whose :meth:`json` refuses duplicate keys, lone surrogates, deep nesting."""

    async def json(self) -> Any:
        if not hasattr(self, "_json"):
            self._json = json_text.loads(await self.body())
        return self._json


class StrictJSONRoute(APIRoute):
    """A route of the service whose endpoint receives a :class:`StrictJSONRequest`, answered
    by a worker process when its body is large (:mod:`app.api.offload`; the worker runs the
    service's own app, :func:`app.main.create_worker_app`)."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handler = super().get_route_handler()

        async def strict_handler(request: Request) -> Response:
            return await offload.handle(handler, StrictJSONRequest(request.scope, request.receive))

        return strict_handler

"""A JSON response for large bodies: serialised by pydantic-core, not the ``json`` module."""

from typing import Any

import pydantic_core
from fastapi.responses import JSONResponse


class FastJSONResponse(JSONResponse):
    """JSON of plain data (dicts, lists, floats) rendered by pydantic-core, several times faster
    than ``json.dumps`` for long lists of floats.

    Routes return it with data already shaped as their declared ``response_model`` (which still
    documents them in the OpenAPI), which skips FastAPI's revalidation of every element. The
    data must hold finite floats only: pydantic-core would write ``NaN`` as a bare token.
    """

    def render(self, content: Any) -> bytes:
        return pydantic_core.to_json(content)

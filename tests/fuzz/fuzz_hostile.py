"""Hostile variations of schemathesis's cases (issue 13, "Keep it tested"), run by ``make fuzz``.

For every operation with a JSON body, each generated case (valid or invalid) has its JSON text
changed in one place, chosen by hypothesis, and sent as raw bytes:

- ``duplicate``: a key of some object given twice;
- ``surrogate``: some string value or key holding a lone UTF-16 surrogate escape (``\\ud800``);
- ``extreme``: some number written as ``1e308``, ``-1e308``, ``1e-320``, ``1e400`` (infinite
  as a double), ten to the 400th, or a boolean;
- ``nesting``: some value wrapped in more levels of arrays or objects than
  :data:`app.schemas.json_text.MAX_DEPTH`.

For every operation, each case is also sent with one more header, which takes the request head
just over ``MAX_HEADER_BYTES`` (a 431) or just under it (answered as usual).

No answer may be a 5xx; a duplicate key, a surrogate and deep nesting are a 422 ``json_invalid``
whenever the request reaches the operation's body parsing (its path routes to the operation);
every 200 and 201 is strict JSON (no ``NaN`` nor ``Infinity``) and, like every other documented
answer, matches the operation's schema. ``FUZZ_EXAMPLES`` bounds the cases of each operation
(schemathesis's coverage cases are not run here). The store-outage runs (``FUZZ_STORE``) skip
this module: what it varies is refused or answered before the store is used.
"""

import json
import re
from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, Phase, assume, settings
from hypothesis import strategies as st

from app.config import get_settings
from app.schemas.json_text import MAX_DEPTH
from tests.fuzz.fuzz_openapi import CHECKS
from tests.fuzz.target import EXAMPLES, HEADERS, OUTAGE, app, schema

pytestmark = pytest.mark.skipif(OUTAGE, reason="the store-outage runs fuzz the documented answers")

client = TestClient(app, raise_server_exceptions=False)
FUZZ_SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=list(HealthCheck),
    phases=(Phase.generate,),  # @schema.given excludes the documented examples
)
LONE_SURROGATES = ("\\ud800", "\\udfff", "x\\udbff", "\\udc00y")
EXTREME_NUMBERS = ("1e308", "-1e308", "1e-320", "1e400", "-1e400", "1" + "0" * 400)
NOT_NUMBERS = ("true", "false")
REFUSED = ("duplicate", "surrogate", "nesting")
"""The changes that make the JSON text itself invalid: always a 422 ``json_invalid``."""
HEADER_LIMIT = get_settings().max_header_bytes
PADDING = "X-Fuzz-Padding"


def with_json_body(ctx: Any) -> bool:
    """Whether the operation of a schemathesis filter's ``ctx`` takes a JSON body."""
    content = ctx.operation.definition.raw.get("requestBody", {}).get("content", {})
    return "application/json" in content


def without_multipart_body(ctx: Any) -> bool:
    """Whether the operation of a schemathesis filter's ``ctx`` takes no multipart form (the
    uploads): a generated one may hold a number for a file, which httpx cannot encode."""
    content = ctx.operation.definition.raw.get("requestBody", {}).get("content", {})
    return "multipart/form-data" not in content


# -- JSON text changed in one place ----------------------------------------------------------------
def emit(value: Any, at: tuple | None = None, raw: str = "") -> str:
    """``value`` as JSON text, the value at the path ``at`` (when given) written as ``raw``."""
    if at == ():
        return raw
    if isinstance(value, dict):
        pairs = (f"{json.dumps(k)}:{emit(v, below(at, k), raw)}" for k, v in value.items())
        return "{" + ",".join(pairs) + "}"
    if isinstance(value, list):
        return "[" + ",".join(emit(v, below(at, i), raw) for i, v in enumerate(value)) + "]"
    return json.dumps(value, allow_nan=False)


def below(at: tuple | None, key: str | int) -> tuple | None:
    """The rest of the path ``at`` inside the item ``key``, or None if it leads elsewhere."""
    return at[1:] if at and at[0] == key else None


def places(value: Any, path: tuple = ()) -> Iterator[tuple[tuple, Any]]:
    """``(path, value)`` of ``value`` and of every value inside it."""
    yield path, value
    if isinstance(value, dict):
        items: Any = value.items()
    elif isinstance(value, list):
        items = enumerate(value)
    else:
        return
    for key, item in items:
        yield from places(item, (*path, key))


def is_json(body: Any) -> bool:
    """Whether ``body`` is a JSON value (a negative case's body may be bytes, or hold some)."""
    try:
        json.dumps(body, allow_nan=False)
    except (TypeError, ValueError):
        return False
    return True


def is_number(value: Any) -> bool:
    """Whether ``value`` is a JSON number (not a boolean)."""
    return isinstance(value, int | float) and not isinstance(value, bool)


def changed(draw: st.DrawFn, kind: str, body: Any) -> str:
    """The JSON text of ``body`` with one change of ``kind``, at a place that ``draw`` picks."""
    everywhere = list(places(body))
    if kind == "duplicate":
        objects = [(p, v) for p, v in everywhere if isinstance(v, dict) and v]
        path, obj = draw(st.sampled_from(objects or [((), {"a": body})]))
        key = draw(st.sampled_from(sorted(obj)))
        again = draw(st.sampled_from([obj[key], None, -1, "x"]))
        return emit(body, path, emit(obj)[:-1] + f",{json.dumps(key)}:{emit(again)}}}")
    if kind == "surrogate":
        lone = '"' + draw(st.sampled_from(LONE_SURROGATES)) + '"'
        keys = [(p, v, k) for p, v in everywhere if isinstance(v, dict) for k in v]
        strings = [(p, None, None) for p, v in everywhere if isinstance(v, str)]
        path, obj, key = draw(st.sampled_from(keys + strings or [((), None, None)]))
        if obj is None:
            return emit(body, path, lone)
        pairs = (f"{lone if k == key else json.dumps(k)}:{emit(v)}" for k, v in obj.items())
        return emit(body, path, "{" + ",".join(pairs) + "}")
    if kind == "extreme":
        numbers = [p for p, v in everywhere if is_number(v)]
        path = draw(st.sampled_from(numbers or [p for p, _ in everywhere]))
        return emit(body, path, draw(st.sampled_from(EXTREME_NUMBERS + NOT_NUMBERS)))
    path, value = draw(st.sampled_from(everywhere))
    depth = draw(st.integers(MAX_DEPTH + 1, 3 * MAX_DEPTH))
    opener, closer = draw(st.sampled_from([("[", "]"), ('{"a":', "}")]))
    return emit(body, path, opener * depth + emit(value) + closer * depth)


# -- the answers ----------------------------------------------------------------------------------
def strict_json(text: str) -> Any:
    """``text`` decoded; a ``NaN``, ``Infinity`` or ``-Infinity`` token raises."""

    def refuse(token: str) -> None:
        raise ValueError(f"{token} in a response body: not JSON")

    return json.loads(text, parse_constant=refuse)


def routes_to(path: str, template: str) -> bool:
    """Whether ``path`` matches the path ``template`` of an operation (each parameter one
    segment, as the app's routes match it): whether the request reaches that operation."""
    parts = re.split(r"\{[^}]+\}", template)
    return re.fullmatch("[^/]+".join(re.escape(part) for part in parts), path) is not None


def transport_kwargs(case: Any) -> dict[str, Any]:
    """The arguments of ``client.request`` that send ``case`` (with :data:`HEADERS`)."""
    request = case.as_transport_kwargs(base_url="http://testserver", headers=HEADERS)
    if not request.get("cookies"):
        request.pop("cookies", None)
    if isinstance(request.get("data"), bytes):  # a raw body: httpx takes it as content
        request["content"] = request.pop("data")
    return request


def send(case: Any, content: bytes | None, headers: dict[str, str]) -> Any:
    """``case`` sent by :data:`client`, with the JSON body ``content`` instead of its own (when
    given) and ``headers`` added; checked with :data:`tests.fuzz.fuzz_openapi.CHECKS` unless it
    is a 431, and as strict JSON if it is a JSON 200 or 201."""
    request = transport_kwargs(case)
    request["headers"].update(headers)
    if content is not None:
        for body in ("json", "data", "files"):
            request.pop(body, None)
        request["content"] = content
        request["headers"]["Content-Type"] = "application/json"
    response = client.request(**request)
    if response.status_code != 431:
        case.validate_response(response, checks=CHECKS)
    json_answer = response.headers.get("content-type", "").startswith("application/json")
    if response.status_code in (200, 201) and json_answer:
        strict_json(response.text)
    return response


@schema.include(with_json_body).parametrize()
@schema.given(data=st.data())
@FUZZ_SETTINGS
def test_a_hostile_json_body_is_a_422_or_a_documented_answer_of_strict_json(case, data):
    assume(case.media_type == "application/json" and is_json(case.body))
    kind = data.draw(st.sampled_from(["duplicate", "surrogate", "extreme", "nesting"]), "kind")
    text = changed(data.draw, kind, case.body)
    response = send(case, text.encode(), {})
    if kind in REFUSED and routes_to(response.request.url.path, case.path):
        assert response.status_code == 422, (kind, response.status_code, text[:300])
        assert response.json()["detail"][0]["type"] == "json_invalid", response.text[:300]


@schema.include(without_multipart_body).parametrize()
@schema.given(data=st.data())
@FUZZ_SETTINGS
def test_a_request_head_over_max_header_bytes_is_a_431_and_under_it_is_answered(case, data):
    # The head's limit is the middleware's, before any route: every operation but the two
    # uploads tests it (test_every_answer_is_documented_and_no_5xx fuzzes those).
    over = data.draw(st.booleans(), "over")
    margin = data.draw(st.integers(1, 4 * HEADER_LIMIT) if over else st.integers(0, 256), "margin")
    head = client.build_request(**transport_kwargs(case)).headers
    head_bytes = sum(len(name) + len(value) for name, value in head.raw) + len(PADDING)
    size = HEADER_LIMIT - head_bytes + (margin if over else -margin)
    response = send(case, None, {PADDING: "p" * size})
    if over:
        assert response.status_code == 431, response.text[:300]
        assert "MAX_HEADER_BYTES" in strict_json(response.text)["detail"]
    else:
        assert response.status_code != 431, response.text[:300]  # and no 5xx: CHECKS

"""Hostile variations of the documented requests never give a 5xx, nor a body that is not
strict JSON (issue 13, "Keep it tested").

Hypothesis takes a documented example request and changes one thing in its JSON text: a string
or a key given a lone surrogate, a number made extreme (near the largest or smallest double,
subnormal, a huge integer), a key given twice, or a value nested deep. Every answer must be a
200 or a 422 whose body parses as JSON without ``NaN`` or ``Infinity``; a surrogate, a
duplicate key and nesting past :data:`app.schemas.json_text.MAX_DEPTH` must be 422s.
"""

import json
from dataclasses import dataclass
from typing import Any

from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.main import app
from app.schemas.json_text import MAX_DEPTH

client = TestClient(app, raise_server_exceptions=False)
EXAMPLE_PATHS = ("/v1/frequency-response", "/v1/compare", "/v1/fit", "/v1/measurements/estimate")
EXTREME_NUMBERS = ("1e308", "-1.7976931348623157e308", "5e-324", "-1e-200", "1e-310",
                   "2.2250738585072014e-308", "1" + "0" * 400, "-0.0", "1e309")  # fmt: skip


def documented_examples() -> list[tuple[str, Any]]:
    spec = app.openapi()
    found = []
    for path in EXAMPLE_PATHS:
        content = spec["paths"][path]["post"]["requestBody"]["content"]["application/json"]
        found += [(path, e["value"]) for e in content.get("examples", {}).values()]
    return found


EXAMPLES = json.loads(json.dumps(documented_examples()))


@dataclass(frozen=True)
class Raw:
    """JSON text written as it is (a lone surrogate escape, an out-of-range number)."""

    text: str


@dataclass(frozen=True)
class Pairs:
    """An object written from its pairs, so that a key may appear twice."""

    pairs: list[tuple[str, Any]]


def emit(value: Any) -> str:
    """``value`` as JSON text, :class:`Raw` and :class:`Pairs` included."""
    if isinstance(value, Raw):
        return value.text
    if isinstance(value, Pairs):
        return "{" + ",".join(f"{emit(k)}:{emit(v)}" for k, v in value.pairs) + "}"
    if isinstance(value, dict):
        return emit(Pairs(list(value.items())))
    if isinstance(value, list):
        return "[" + ",".join(emit(v) for v in value) + "]"
    return json.dumps(value)


def places(value: Any, path: tuple = ()) -> list[tuple]:
    """Paths to every value inside ``value`` (the root excluded)."""
    found = []
    items = (
        value.items()
        if isinstance(value, dict)
        else enumerate(value)
        if isinstance(value, list)
        else ()
    )
    for key, item in items:
        found.append((*path, key))
        found += places(item, (*path, key))
    return found


def replaced(value: Any, path: tuple, new: Any) -> Any:
    if not path:
        return new
    head, *rest = path
    if isinstance(value, dict):
        return {k: replaced(v, tuple(rest), new) if k == head else v for k, v in value.items()}
    return [replaced(v, tuple(rest), new) if i == head else v for i, v in enumerate(value)]


def at(value: Any, path: tuple) -> Any:
    for key in path:
        value = value[key]
    return value


@st.composite
def hostile_requests(draw: st.DrawFn) -> tuple[str, str, str]:
    """``(path, body text, kind of change)``."""
    path, example = draw(st.sampled_from(EXAMPLES))
    where = draw(st.sampled_from(places(example)))
    kind = draw(st.sampled_from(["surrogate", "extreme", "duplicate", "nesting"]))
    target = at(example, where)
    if kind == "surrogate":
        lone = draw(st.sampled_from(["\\ud800", "\\udfff", "x\\udbff", "\\udc00y"]))
        if isinstance(target, dict) and target:
            key = draw(st.sampled_from(sorted(target)))
            new = Pairs([(Raw(f'"{lone}"') if k == key else k, v) for k, v in target.items()])
        else:
            new = Raw(f'"{lone}"')
        return path, emit(replaced(example, where, new)), kind
    if kind == "extreme":
        number = draw(st.sampled_from(EXTREME_NUMBERS))
        return path, emit(replaced(example, where, Raw(number))), "extreme"
    if kind == "duplicate" and isinstance(target, dict) and target:
        key = draw(st.sampled_from(sorted(target)))
        twice = Pairs([*target.items(), (key, draw(st.sampled_from([-1, None, "x", [], {}])))])
        return path, emit(replaced(example, where, twice)), kind
    depth = draw(st.integers(1, 3 * MAX_DEPTH))
    nested = Raw("[" * depth + emit(target) + "]" * depth)
    return path, emit(replaced(example, where, nested)), f"nesting {depth + len(where)}"


def strict_json(text: str) -> Any:
    def refuse(name: str) -> None:
        raise ValueError(f"{name} in a response body")

    return json.loads(text, parse_constant=refuse)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(hostile_requests())
def test_a_hostile_request_is_a_200_or_a_422_of_strict_json(request):
    path, body, kind = request

    response = client.post(
        path, content=body.encode(), headers={"content-type": "application/json"}
    )

    assert response.status_code in (200, 422), (kind, response.status_code, response.text[:300])
    strict_json(response.text)
    if kind in ("surrogate", "duplicate"):
        assert response.status_code == 422, kind
    if kind.startswith("nesting") and int(kind.split()[1]) > MAX_DEPTH:
        assert response.status_code == 422, kind

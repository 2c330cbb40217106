"""Strict decoding of JSON text: the request bodies and the multipart ``model`` field.

Python's ``json`` module accepts what a request must not carry:

- a key given twice in one object (the last one silently wins, which can turn an invalid
  value valid: ``{"mass": -1, "mass": 91.55}``);
- a lone UTF-16 surrogate escape (``"\\ud800"``), a string that cannot be written back as UTF-8
  (in a 422, a stored study or a log line);
- nesting deep enough to exhaust the interpreter's stack (a ``RecursionError``, through the
  decoding, the validation or the storage of the value).

``NaN`` stays accepted (a missing sample or an unknown coherence); the fields refuse infinities.

:func:`loads` refuses each with a :class:`JSONTextError`, a ``json.JSONDecodeError`` (so that
FastAPI answers it as its own 422 ``json_invalid``). Its extra work stays linear and in C
for the bulk of a body (long arrays of numbers): the nesting depth is measured on the brackets
alone, and strings are inspected for surrogates only when the text escapes one.
"""

import json
import re
from typing import Any

import numpy as np

MAX_DEPTH = 64
"""Deepest nesting of arrays and objects accepted: far beyond any request's (a few levels),
far below what exhausts the stack (about a thousand)."""

_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"', re.DOTALL)
_NOT_BRACKETS = bytes(b for b in range(256) if b not in b"[]{}")
_SURROGATE_ESCAPE = re.compile(rb"\\u[dD][89a-fA-F]")


class JSONTextError(json.JSONDecodeError):
    """JSON text that :func:`loads` refuses; ``msg`` says why, ``pos`` where (when known)."""


def loads(text: str | bytes) -> Any:
    """Decode ``text`` strictly (see the module's docstring).

    Raises
    ------
    JSONTextError
        for invalid JSON, a duplicate key, a lone surrogate or nesting beyond :data:`MAX_DEPTH`
    """
    if isinstance(text, bytes):
        raw, document = text, text.decode(json.detect_encoding(text))  # as json.loads does
    else:
        raw, document = text.encode("utf-8", "surrogatepass"), text
    _check_depth(raw, document)
    try:
        value = json.loads(document, object_pairs_hook=_unique_keys)
    except JSONTextError:
        raise
    except json.JSONDecodeError as err:
        raise JSONTextError(err.msg, err.doc, err.pos) from err
    except _RefusedError as err:
        raise JSONTextError(str(err), document, 0) from err
    if _SURROGATE_ESCAPE.search(raw):
        _check_strings(value, document)
    return value


class _RefusedError(ValueError):
    """Raised by the decoding hooks; becomes a :class:`JSONTextError`."""


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    obj = dict(pairs)
    if len(obj) == len(pairs):
        return obj
    seen: set[str] = set()
    for key, _ in pairs:
        if key in seen:
            raise _RefusedError(f"duplicate key {_quoted(key)} in an object: give each key once")
        seen.add(key)
    raise AssertionError("unreachable")  # pragma: no cover


def _check_depth(raw: bytes, document: str) -> None:
    """Refuse nesting beyond :data:`MAX_DEPTH`, counted on the brackets outside strings."""
    brackets = _STRING.sub(b"", raw).translate(None, _NOT_BRACKETS)
    if len(brackets) <= 2 * MAX_DEPTH:
        return
    codes = np.frombuffer(brackets, dtype=np.uint8)
    depth = np.cumsum(np.where((codes == ord("[")) | (codes == ord("{")), 1, -1))
    if depth.max() > MAX_DEPTH:
        message = f"arrays and objects nested deeper than {MAX_DEPTH} levels"
        raise JSONTextError(message, document, 0)


def _check_strings(value: Any, document: str) -> None:
    """Refuse a key or string value holding a lone surrogate (depth already bounded)."""
    pending = [value]
    while pending:
        item = pending.pop()
        if isinstance(item, dict):
            pending.extend(item.keys())
            pending.extend(item.values())
        elif isinstance(item, list):
            pending.extend(x for x in item if isinstance(x, str | list | dict))
        elif isinstance(item, str):
            try:
                item.encode("utf-8")
            except UnicodeEncodeError as err:
                message = (
                    f"a string holds a lone UTF-16 surrogate ({_quoted(item)}): "
                    "strings must be valid Unicode"
                )
                raise JSONTextError(message, document, 0) from err


def _quoted(text: str) -> str:
    """``text`` for a message: quoted, escaped to ASCII, at most 40 characters."""
    shown = text if len(text) <= 40 else text[:37] + "..."
    return json.dumps(shown)

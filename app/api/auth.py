"""API keys: who is calling, for the endpoints that need to know.

When keys are configured (``API_KEYS``, ``API_KEYS_FILE``), a caller presents one as
``Authorization: Bearer <key>`` or ``X-API-Key: <key>``. A missing or unknown key is a 401
with ``WWW-Authenticate``. A known key's owner is the SHA-256 of the key (hex): that is what
the store keeps on the studies it creates, never the key. Without configured keys there is
no owner (``None``) and nothing is required.

Dependencies: :data:`Owner` (the studies router, always) and :func:`compute_access` (the
compute routers: a key only when ``REQUIRE_KEY_FOR_COMPUTE`` is set).
"""

import hashlib
import hmac
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Any

from fastapi import Depends, HTTPException, status
from fastapi.security import APIKeyHeader, HTTPAuthorizationCredentials, HTTPBearer

from app.config import get_settings

bearer = HTTPBearer(
    auto_error=False, description="An API key as a bearer token: Authorization: Bearer <key>."
)
api_key_header = APIKeyHeader(
    name="X-API-Key", auto_error=False, description="An API key: X-API-Key: <key>."
)
UNAUTHORIZED: dict[int | str, dict[str, Any]] = {
    401: {"description": "API keys are configured and the request has no valid one."}
}
COMPUTE_UNAUTHORIZED: dict[int | str, dict[str, Any]] = {
    401: {"description": "REQUIRE_KEY_FOR_COMPUTE is set and the request has no valid API key."}
}


def key_hash(key: str) -> str:
    """The owner of ``key``: its SHA-256, hex (what the store keeps instead of the key)."""
    return hashlib.sha256(key.encode()).hexdigest()


@lru_cache
def _configured(keys: str, keys_file: Path | None) -> tuple[str, ...]:
    """Hashes of the keys in ``keys`` (comma-separated) and in ``keys_file`` (one a line)."""
    listed = keys.split(",")
    if keys_file is not None:
        lines = keys_file.read_text().splitlines()
        in_file = [line for line in lines if line.strip() and not line.strip().startswith("#")]
        if not in_file:  # fail closed: the operator asked for access control
            raise RuntimeError(
                f"API_KEYS_FILE={keys_file} holds no key; refusing to run with the studies open"
            )
        listed += in_file
    return tuple(sorted({key_hash(k.strip()) for k in listed if k.strip()}))


def configured_key_hashes() -> tuple[str, ...]:
    """Hashes of every configured key; empty when access control is off."""
    settings = get_settings()
    return _configured(settings.api_keys.get_secret_value(), settings.api_keys_file)


def caller(
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(bearer)],
    header_key: Annotated[str | None, Depends(api_key_header)],
) -> str | None:
    """The caller's owner (the hash of its key), or None when no keys are configured.

    Raises a 401 when keys are configured and the request presents none, or an unknown one.
    """
    known = configured_key_hashes()
    if not known:
        return None
    key = credentials.credentials if credentials is not None else header_key
    if not key:
        raise _unauthorized(
            "an API key is required: Authorization: Bearer <key> or X-API-Key: <key>", None
        )
    presented = key_hash(key)
    matches = [hmac.compare_digest(presented, k) for k in known]  # every key, in constant time
    if not any(matches):
        raise _unauthorized("the API key is not valid", "invalid_token")
    return presented


Owner = Annotated[str | None, Depends(caller)]
"""The caller's owner, for a route or a dependency (the studies store is scoped by it)."""


def compute_access(
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(bearer)],
    header_key: Annotated[str | None, Depends(api_key_header)],
) -> None:
    """Check the caller's key on a compute endpoint when ``REQUIRE_KEY_FOR_COMPUTE`` is set."""
    if get_settings().require_key_for_compute:
        caller(credentials, header_key)


def _unauthorized(message: str, error: str | None) -> HTTPException:
    challenge = 'Bearer realm="lateral-dynamics"' + (f', error="{error}"' if error else "")
    return HTTPException(
        status.HTTP_401_UNAUTHORIZED, detail=message, headers={"WWW-Authenticate": challenge}
    )

"""A client that calls the ASGI app in-process (httpx.ASGITransport: no network, no server)."""

from collections.abc import Iterator
from typing import Any

import anyio
import httpx
import pytest

from app.api.deps import close_stores, get_store
from app.config import get_settings
from app.main import app
from app.store import Store


class ASGIClient:
    """Synchronous requests to an ASGI app; an exception in the app fails the test."""

    def __init__(self, asgi_app: Any) -> None:
        self.transport = httpx.ASGITransport(app=asgi_app)

    def request(self, method: str, url: str, **kwargs: Any) -> httpx.Response:
        async def send() -> httpx.Response:
            async with httpx.AsyncClient(transport=self.transport, base_url="http://test") as c:
                return await c.request(method, url, **kwargs)

        return anyio.run(send)

    def get(self, url: str, **kwargs: Any) -> httpx.Response:
        return self.request("GET", url, **kwargs)

    def post(self, url: str, **kwargs: Any) -> httpx.Response:
        return self.request("POST", url, **kwargs)


@pytest.fixture(scope="session")
def client() -> ASGIClient:
    """The service, called in-process."""
    return ASGIClient(app)


@pytest.fixture(scope="session")
def client_of() -> type[ASGIClient]:
    """Make a client of another app (e.g. one built with other settings)."""
    return ASGIClient


@pytest.fixture
def database(tmp_path, monkeypatch) -> Iterator[str]:
    """A fresh SQLite store at ``DATABASE_URL`` for one test: the app's, and its workers'."""
    url = f"sqlite:///{tmp_path}/studies.db"
    monkeypatch.setenv("DATABASE_URL", url)
    get_settings.cache_clear()
    yield url
    close_stores()
    get_settings.cache_clear()


@pytest.fixture
def store(database) -> Store:
    """The app's store of :func:`database`."""
    return get_store()

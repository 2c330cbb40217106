"""The routes' dependencies, as ``Annotated`` aliases: the study store, opened once.

The store is opened (and migrated) on first use, not required at start: a replica whose
database is down starts, answers ``/readyz`` 503 and the study endpoints 503, and opens the
store on the first request after the database is back. One thread at a time tries to open it;
the requests meanwhile get the 503 at once instead of queueing behind a hung connect.
"""

import threading
from typing import Annotated

from fastapi import Depends

from app.api import auth
from app.config import get_settings
from app.store import Store, StoreTimeouts, StoreUnavailableError, open_store

_opened: dict[str, Store] = {}
_opening = threading.Lock()


def _store(url: str) -> Store:
    store = _opened.get(url)
    if store is not None:
        return store
    if not _opening.acquire(blocking=False):
        raise StoreUnavailableError("the study store is being opened; retry shortly")
    try:
        if url not in _opened:
            _opened[url] = open_store(url, store_timeouts())
        return _opened[url]
    finally:
        _opening.release()


def store_timeouts() -> StoreTimeouts:
    """The store's timeouts from the settings (``STORE_*_TIMEOUT_S``)."""
    settings = get_settings()
    return StoreTimeouts(
        connect_s=settings.store_connect_timeout_s,
        statement_s=settings.store_statement_timeout_s,
        pool_s=settings.store_pool_timeout_s,
    )


def get_store() -> Store:
    """The store at ``DATABASE_URL``, opened (and migrated) on first use.

    Raises
    ------
    StoreUnavailableError
        while the database cannot be reached (a 503)
    """
    return _store(get_settings().database_url)


def close_stores() -> None:
    """Dispose of every opened store's connections (at shutdown)."""
    while _opened:
        _opened.popitem()[1].engine.dispose()


def get_owned_store(store: Annotated[Store, Depends(get_store)], owner: auth.Owner) -> Store:
    """The store as the caller sees it: only its own studies when API keys are configured."""
    return store.owned_by(owner)


StoreDep = Annotated[Store, Depends(get_owned_store)]
"""The caller's view of the store (:func:`get_owned_store`)."""

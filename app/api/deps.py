"""The routes' dependencies, as ``Annotated`` aliases: the study store, opened once."""

from functools import lru_cache
from typing import Annotated

from fastapi import Depends

from app.api import auth
from app.config import get_settings
from app.store import Store, open_store


@lru_cache
def _store(url: str) -> Store:
    return open_store(url)


def get_store() -> Store:
    """The store at ``DATABASE_URL``, opened (and migrated) on first use."""
    return _store(get_settings().database_url)


def get_owned_store(store: Annotated[Store, Depends(get_store)], owner: auth.Owner) -> Store:
    """The store as the caller sees it: only its own studies when API keys are configured."""
    return store.owned_by(owner)


StoreDep = Annotated[Store, Depends(get_owned_store)]
"""The caller's view of the store (:func:`get_owned_store`)."""

"""Persistence of studies (SQLAlchemy 2, schema migrated by Alembic): SQLite or PostgreSQL."""

import logging

from sqlalchemy.exc import DBAPIError

from app.store.database import StoreTimeouts, create_store_engine, migrate
from app.store.repository import (
    IterationContent,
    IterationNotFoundError,
    Store,
    StoreError,
    StoreUnavailableError,
    StudyContent,
    StudyNotFoundError,
    StudySummary,
    WriteConflictError,
)
from app.store.tables import Iteration, Study

logger = logging.getLogger(__name__)


def open_store(url: str, timeouts: StoreTimeouts | None = None) -> Store:
    """Connect to the store at ``url`` and bring its schema to the latest revision.

    Raises
    ------
    StoreUnavailableError
        when the database cannot be reached (the engine is disposed of)
    """
    timeouts = timeouts or StoreTimeouts()
    engine = create_store_engine(url, timeouts)
    try:
        migrate(engine)
    except DBAPIError as err:
        engine.dispose()
        logger.warning("the study store cannot be opened: %s", err.orig)
        raise StoreUnavailableError(
            "the study store cannot be opened; the server's log has the database's message"
        ) from err
    return Store(engine, slot_timeout_s=timeouts.pool_s)


__all__ = [
    "Iteration",
    "IterationContent",
    "IterationNotFoundError",
    "Store",
    "StoreError",
    "StoreTimeouts",
    "StoreUnavailableError",
    "Study",
    "StudyContent",
    "StudyNotFoundError",
    "StudySummary",
    "WriteConflictError",
    "create_store_engine",
    "migrate",
    "open_store",
]

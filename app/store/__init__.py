"""Persistence of studies (SQLAlchemy 2, schema migrated by Alembic): SQLite or PostgreSQL."""

from app.store.database import create_store_engine, migrate
from app.store.repository import (
    IterationContent,
    IterationNotFoundError,
    Store,
    StoreError,
    StudyContent,
    StudyNotFoundError,
    StudySummary,
    WriteConflictError,
)
from app.store.tables import Iteration, Study


def open_store(url: str) -> Store:
    """Connect to the store at ``url`` and bring its schema to the latest revision."""
    engine = create_store_engine(url)
    migrate(engine)
    return Store(engine)


__all__ = [
    "Iteration",
    "IterationContent",
    "IterationNotFoundError",
    "Store",
    "StoreError",
    "Study",
    "StudyContent",
    "StudyNotFoundError",
    "StudySummary",
    "WriteConflictError",
    "create_store_engine",
    "migrate",
    "open_store",
]

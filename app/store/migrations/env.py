"""Alembic environment of the study store.

Run programmatically by :func:`app.store.database.migrate` (which hands over a connection), or
from the command line with ``alembic upgrade head`` (which connects to ``DATABASE_URL``).
"""

from alembic import context
from sqlalchemy import Connection, text

from app.config import get_settings
from app.store.database import create_store_engine
from app.store.tables import Base

MIGRATION_LOCK_KEY = 5_150_731_947
"""PostgreSQL advisory-lock key serialising migrations of replicas that start together."""


def run(connection: Connection) -> None:
    """Migrate over ``connection`` inside its transaction."""
    context.configure(
        connection=connection,
        target_metadata=Base.metadata,
        render_as_batch=connection.dialect.name == "sqlite",
    )
    with context.begin_transaction():
        if connection.dialect.name == "postgresql":
            connection.execute(
                text("SELECT pg_advisory_xact_lock(:key)"), {"key": MIGRATION_LOCK_KEY}
            )
        context.run_migrations()


def run_offline() -> None:
    """Emit the SQL for ``DATABASE_URL`` without connecting (``alembic upgrade --sql``)."""
    context.configure(
        url=get_settings().database_url, target_metadata=Base.metadata, literal_binds=True
    )
    with context.begin_transaction():
        context.run_migrations()


if context.is_offline_mode():
    run_offline()
elif (given := context.config.attributes.get("connection")) is not None:
    run(given)
else:
    engine = create_store_engine(get_settings().database_url)
    with engine.begin() as connection:
        run(connection)
    engine.dispose()

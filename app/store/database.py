"""Connecting to the study store: one engine per ``DATABASE_URL``, its schema kept at head.

SQLite (``sqlite:///<path>``, the embedded default) and PostgreSQL
(``postgresql+psycopg://...``, for replicas sharing one store) are both supported. On SQLite
every connection runs in WAL mode (readers never block the writer), with foreign keys enforced
and ``synchronous=FULL`` (a committed transaction survives a crash of the process or of the
machine), and every transaction begins ``IMMEDIATE``: SQLite admits one writer at a time, and
taking its lock at ``BEGIN`` makes "read the last iteration number, insert the next" atomic.
On PostgreSQL every wait is bounded (:class:`StoreTimeouts`), down to a client-side deadline on
each statement for a server that hangs once connected (:mod:`app.store.deadline`).
"""

import json
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from alembic import command
from alembic.config import Config
from sqlalchemy import Engine, create_engine, event
from sqlalchemy.engine import URL, make_url

from app.store import deadline

MIGRATIONS = Path(__file__).with_name("migrations")
"""The Alembic environment and versions of the store's schema."""

SQLITE_BUSY_TIMEOUT_S = 30.0
"""How long a SQLite connection waits for the write lock before failing, s."""

DEADLINE_GRACE_S = 2.0
"""How much longer than its ``statement_timeout`` a PostgreSQL statement may take to return
before the client shuts its connection down, s. The server cancels a statement
``statement_s`` after it began, and its error arrives one round trip later: milliseconds on a
working network. Two seconds leave room for a loaded server (a cancel is seen at the
statement's next interrupt check) or a slow link, so that a server which can answer always
gives its own clean error first (the connection stays usable), while one that cannot answer at
all fails the request only 2 s after ``statement_s``."""


@dataclass(frozen=True)
class StoreTimeouts:
    """How long the store waits on PostgreSQL before giving up, s: a down or hung database
    then fails requests quickly (503) instead of holding their threads.

    Attributes
    ----------
    connect_s : to open a connection (libpq ``connect_timeout``, whole seconds, at least 2)
    statement_s : for one statement, on the server (``statement_timeout``, and as long for a
        lock: ``lock_timeout``); on the client, each statement (the pool's pre-ping too),
        commit and rollback must return within :attr:`deadline_s`, else its connection is
        shut down and discarded (:mod:`app.store.deadline`)
    pool_s : for a pooled connection to come free (SQLAlchemy's ``pool_timeout``)
    """

    connect_s: float = 3.0
    statement_s: float = 10.0
    pool_s: float = 5.0

    @property
    def deadline_s(self) -> float:
        """The client's deadline on one call, s: ``statement_s`` + :data:`DEADLINE_GRACE_S`."""
        return self.statement_s + DEADLINE_GRACE_S


def create_store_engine(url: str | URL, timeouts: StoreTimeouts | None = None) -> Engine:
    """An engine for ``url``; for a SQLite file, its folder is created when missing.

    JSON is written strictly (``allow_nan=False``): a NaN or infinity in a result is a bug to
    surface, not a value PostgreSQL could store. On PostgreSQL every wait is bounded
    (:class:`StoreTimeouts`): connections are :class:`app.store.deadline.DeadlineConnection`.
    """
    url = make_url(url)
    serializer = partial(json.dumps, allow_nan=False)
    if url.get_backend_name() != "sqlite":
        timeouts = timeouts or StoreTimeouts()
        engine = create_engine(
            url,
            json_serializer=serializer,
            pool_pre_ping=True,
            pool_timeout=timeouts.pool_s,
            connect_args=_postgres_timeouts(url, timeouts),
        )
        event.listen(engine, "do_connect", partial(_connect_with_deadline, timeouts.deadline_s))
        return engine
    if url.database and url.database != ":memory:":
        Path(url.database).parent.mkdir(parents=True, exist_ok=True)
    engine = create_engine(
        url,
        json_serializer=serializer,
        connect_args={"timeout": SQLITE_BUSY_TIMEOUT_S, "check_same_thread": False},
    )
    event.listen(engine, "connect", _configure_sqlite)
    event.listen(engine, "begin", _begin_immediate)
    return engine


def _postgres_timeouts(url: URL, timeouts: StoreTimeouts) -> dict[str, Any]:
    """libpq's connection arguments that bound the waits; ``options`` given in ``url`` (such as
    a ``search_path``) are kept."""
    statement_ms = round(timeouts.statement_s * 1000)
    given = url.query.get("options", "")
    options = " ".join(
        [*([given] if isinstance(given, str) else given),
         f"-c statement_timeout={statement_ms}", f"-c lock_timeout={statement_ms}"]
    ).strip()  # fmt: skip
    return {"connect_timeout": max(2, round(timeouts.connect_s)), "options": options}


def _connect_with_deadline(
    deadline_s: float, _dialect: Any, _record: Any, args: list[Any], kwargs: dict[str, Any]
) -> deadline.DeadlineConnection:
    """Open the connection SQLAlchemy asks for (``do_connect``), with the client's deadline."""
    return deadline.connect(deadline_s, *args, **kwargs)


def _configure_sqlite(dbapi_connection: Any, _record: Any) -> None:
    # Autocommit at the driver level, so that SQLAlchemy's "begin" event issues BEGIN itself.
    dbapi_connection.isolation_level = None
    cursor = dbapi_connection.cursor()
    for pragma in ("journal_mode=WAL", "foreign_keys=ON", "synchronous=FULL"):
        cursor.execute(f"PRAGMA {pragma}")
    cursor.close()


def _begin_immediate(connection: Any) -> None:
    connection.exec_driver_sql("BEGIN IMMEDIATE")


def migrate(engine: Engine, revision: str = "head") -> None:
    """Upgrade the store behind ``engine`` to ``revision`` with Alembic, in one transaction.

    Safe to run from several processes at once: on PostgreSQL the migration environment holds
    an advisory lock, on SQLite the write lock, while it reads the version and migrates.
    """
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS))
    with engine.begin() as connection:
        config.attributes["connection"] = connection
        command.upgrade(config, revision)

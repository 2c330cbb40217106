"""The study store's operations, each one transaction.

Rows come back detached and fully loaded (``expire_on_commit=False``), so callers read them
after the session is gone. Computations (fits, diagnoses) run before a write begins: a
transaction only inserts what was computed, which keeps write locks short.

    StoreError (Exception)
    ├── StudyNotFoundError (LookupError)   no study has the id (or it is another owner's)
    ├── IterationNotFoundError (LookupError)  the study has no iteration with that number
    ├── WriteConflictError                 concurrent writers kept taking the next number
    └── StoreUnavailableError              the database is down, hung or too slow

Every operation holds one of a bounded number of slots (``max_concurrent``, the engine's pool
size) while it talks to the database, and waits at most ``slot_timeout_s`` for one, with at most
as many others waiting: a hung database then holds twice the pool's size of request threads,
not every thread of the server, and the other study requests fail at once. A failure of
the database itself (refused or timed-out connection, a statement past its timeout, or past
the client's deadline when the server cannot answer at all, a pool exhausted) is raised as a
:class:`StoreUnavailableError`.
"""

import copy
import logging
import random
import re
import threading
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from datetime import datetime
from typing import Any
from uuid import uuid4

from sqlalchemy import Engine, Text, cast, func, select
from sqlalchemy.exc import DBAPIError, IntegrityError
from sqlalchemy.exc import TimeoutError as PoolTimeoutError
from sqlalchemy.orm import Session, load_only, selectinload, sessionmaker

from app.store.tables import ID_LENGTH, Iteration, Study, utc_now

logger = logging.getLogger(__name__)

WRITE_ATTEMPTS = 20
"""Tries to insert an iteration before giving up on a study that concurrent writers keep
extending (each try takes the then-next number)."""

STUDY_ID = re.compile(f"[0-9a-f]{{{ID_LENGTH}}}")
"""What a study id looks like: a UUID4 in hex."""


_HISTORY_COLUMNS = (Iteration.number, Iteration.parent, Iteration.change, Iteration.costs)
"""What the history and the study list read of an iteration."""


class StoreError(Exception):
    """Base class of the store's errors."""


SHOWN_ID_CHARS = 64
"""Longest id a 404 quotes in full (a study id is 32 characters): a longer one is cut, so that
an answer never echoes an id the size of the request."""


def shown_id(study_id: str) -> str:
    """``study_id`` quoted for a message, cut to :data:`SHOWN_ID_CHARS` with its length."""
    if len(study_id) <= SHOWN_ID_CHARS:
        return repr(study_id)
    return f"{study_id[:SHOWN_ID_CHARS]!r}... ({len(study_id)} characters)"


class StudyNotFoundError(StoreError, LookupError):
    """No study has the given id."""

    def __init__(self, study_id: str) -> None:
        super().__init__(f"no study with id {shown_id(study_id)}")
        self.study_id = study_id


class IterationNotFoundError(StoreError, LookupError):
    """The study has no iteration with the given number."""


class WriteConflictError(StoreError):
    """An iteration could not be given a number after :data:`WRITE_ATTEMPTS` tries."""


class StoreUnavailableError(StoreError):
    """The database did not answer in time, or refused: the operation did not happen."""


STORE_FAILED = "the study store failed; the server's log has the database's message"
"""What a client is told of a database error: the driver's message names the database's
address and port, which only the operator needs (it is logged)."""


@dataclass(frozen=True)
class IterationContent:
    """What one iteration holds (see :class:`app.store.tables.Iteration`); JSON-ready data."""

    change: dict[str, Any]
    model: dict[str, Any]
    parameters: dict[str, Any]
    costs: dict[str, Any]
    failing_bands: list[Any]
    fit: dict[str, Any] | None = None
    diagnosis: dict[str, Any] | None = None
    parent: int | None = None


@dataclass(frozen=True)
class StudyContent:
    """What a new study holds besides its iterations (see :class:`app.store.tables.Study`)."""

    measurement: dict[str, Any]
    measurement_data: dict[str, Any]
    starting_model: dict[str, Any]
    provenance: dict[str, Any] | None = None
    name: str | None = None
    truth: dict[str, Any] | None = None
    revealed_at: datetime | None = None
    owner: str | None = None
    verification: list[Any] | None = None


@dataclass(frozen=True)
class StudySummary:
    """One line of the study list: the study (heavy columns not loaded) and its latest step."""

    study: Study
    challenge: bool
    iteration_count: int
    latest: Iteration


class Store:
    """The studies behind one engine (see :func:`app.store.database.create_store_engine`)."""

    def __init__(
        self, engine: Engine, *, max_concurrent: int | None = None, slot_timeout_s: float = 5.0
    ) -> None:
        self.engine = engine
        self.owner: str | None = None
        self.slot_timeout_s = slot_timeout_s
        size = max_concurrent or getattr(engine.pool, "size", lambda: 5)()
        self._slots = threading.BoundedSemaphore(size)
        self._waiting = threading.BoundedSemaphore(size)
        self._sessions = sessionmaker(engine, expire_on_commit=False)

    @contextmanager
    def _transaction(self) -> Iterator[Session]:
        """A session in one transaction, on one of the store's slots; the database's own
        failures raised as :class:`StoreUnavailableError`."""
        if not self._take_slot():
            raise StoreUnavailableError(
                "every connection to the study store is busy: the database is slow or hung"
            )
        try:
            with self._sessions.begin() as session:
                yield session
        except PoolTimeoutError as err:
            raise StoreUnavailableError("no connection to the study store came free") from err
        except DBAPIError as err:
            if isinstance(err, IntegrityError):
                raise
            logger.warning("the study store failed: %s", _first_line(err))
            raise StoreUnavailableError(STORE_FAILED) from err
        finally:
            self._slots.release()

    def _take_slot(self) -> bool:
        """A slot at once, or after waiting up to ``slot_timeout_s`` unless too many wait."""
        if self._slots.acquire(blocking=False):
            return True
        if not self._waiting.acquire(blocking=False):
            return False
        try:
            return self._slots.acquire(timeout=self.slot_timeout_s)
        finally:
            self._waiting.release()

    def owned_by(self, owner: str | None) -> "Store":
        """This store as one owner sees it: only the studies it owns, and new studies stamped
        with it (another owner's study is not found); None: every study, as stored."""
        scoped = copy.copy(self)
        scoped.owner = owner
        return scoped

    def create_study(self, content: StudyContent, iterations: Sequence[IterationContent]) -> Study:
        """Store a new study with its first ``iterations`` (numbered 0, 1, ...); return it."""
        fields = asdict(content) | ({} if self.owner is None else {"owner": self.owner})
        study = Study(id=uuid4().hex, **fields)
        study.iterations = [
            Iteration(number=number, **asdict(item)) for number, item in enumerate(iterations)
        ]
        with self._transaction() as session:
            session.add(study)
        return study

    def get_study(self, study_id: str) -> Study:
        """The study with all its iterations, in order."""
        with self._transaction() as session:
            return self._require(session, study_id, selectinload(Study.iterations))

    def stored_size(self, study_id: str) -> int:
        """Characters of the study's measurement and verification records as stored (their
        JSON): most of what reading the study costs, found without reading it. Raises
        :class:`StudyNotFoundError` as :meth:`get_study` does (another owner's study too)."""
        if not STUDY_ID.fullmatch(study_id):
            raise StudyNotFoundError(study_id)
        size = func.length(cast(Study.measurement, Text)) + func.coalesce(
            func.length(cast(Study.verification, Text)), 0
        )
        query = select(size).where(Study.id == study_id)
        if self.owner is not None:
            query = query.where(Study.owner == self.owner)
        with self._transaction() as session:
            stored = session.scalar(query)
        if stored is None:
            raise StudyNotFoundError(study_id)
        return int(stored)

    def list_studies(self, *, limit: int, offset: int = 0) -> list[StudySummary]:
        """Studies, newest first, each with its iteration count and latest iteration."""
        counts = (
            select(
                Iteration.study_id,
                func.max(Iteration.number).label("last"),
                func.count().label("count"),
            )
            .group_by(Iteration.study_id)
            .subquery()
        )
        query = (
            select(Study, Study.truth.is_not(None), counts.c.count, Iteration)
            .join(counts, counts.c.study_id == Study.id)
            .join(
                Iteration,
                (Iteration.study_id == Study.id) & (Iteration.number == counts.c.last),
            )
            .options(
                load_only(Study.id, Study.name, Study.owner, Study.created_at, Study.revealed_at),
                load_only(*_HISTORY_COLUMNS),
            )
            .order_by(Study.created_at.desc(), Study.id)
            .limit(limit)
            .offset(offset)
        )
        if self.owner is not None:
            query = query.where(Study.owner == self.owner)
        with self._transaction() as session:
            rows = session.execute(query).all()
        return [StudySummary(*row) for row in rows]

    def history(self, study_id: str) -> list[Iteration]:
        """The study's iterations in order, with only :data:`_HISTORY_COLUMNS` loaded."""
        with self._transaction() as session:
            self._require(session, study_id)
            query = (
                select(Iteration)
                .where(Iteration.study_id == study_id)
                .options(load_only(*_HISTORY_COLUMNS))
                .order_by(Iteration.number)
            )
            return list(session.scalars(query))

    def add_iteration(self, study_id: str, content: IterationContent) -> Iteration:
        """Append an iteration with the next free number; return it.

        The number is ``max + 1`` read and inserted in one transaction. Two writers that read
        the same maximum cannot both insert it (the unique constraint on the study and number
        refuses the second), so the loser tries again with the new maximum: concurrent
        iterations both land, on consecutive numbers. On SQLite the write lock taken at
        ``BEGIN`` already serialises them.
        """
        for attempt in range(WRITE_ATTEMPTS):
            try:
                return self._insert_next(study_id, content)
            except IntegrityError:
                time.sleep(random.uniform(0.0, 0.005 * (attempt + 1)))
        raise WriteConflictError(
            f"could not number a new iteration of study {study_id!r} after "
            f"{WRITE_ATTEMPTS} attempts: too many concurrent writers"
        )

    def _insert_next(self, study_id: str, content: IterationContent) -> Iteration:
        with self._transaction() as session:
            self._require(session, study_id)
            last = session.scalar(
                select(func.max(Iteration.number)).where(Iteration.study_id == study_id)
            )
            row = Iteration(
                study_id=study_id, number=(-1 if last is None else last) + 1, **asdict(content)
            )
            session.add(row)
        return row

    def set_diagnosis(self, study_id: str, number: int, diagnosis: dict[str, Any]) -> Iteration:
        """Record the diagnosis of iteration ``number`` (replacing an earlier one)."""
        with self._transaction() as session:
            self._require(session, study_id)
            query = select(Iteration).where(
                Iteration.study_id == study_id, Iteration.number == number
            )
            row = session.scalars(query).one_or_none()
            if row is None:
                missing = f"study {shown_id(study_id)} has no iteration {number}"
                raise IterationNotFoundError(missing)
            row.diagnosis = diagnosis
        return row

    def reveal(self, study_id: str) -> Study:
        """Mark the study's truth revealed (the first time) and return it, iterations loaded."""
        with self._transaction() as session:
            study = self._require(session, study_id, selectinload(Study.iterations))
            if study.truth is not None and study.revealed_at is None:
                study.revealed_at = utc_now()
        return study

    def delete_study(self, study_id: str) -> None:
        """Delete the study and (by the foreign key's cascade) its iterations."""
        with self._transaction() as session:
            session.delete(self._require(session, study_id))

    def _require(self, session: Session, study_id: str, *options: Any) -> Study:
        """The study, when it exists and this store's owner may see it.

        The owner is a condition of the query, so another owner's study loads nothing (no
        iterations, no columns) and costs what a missing id costs: no timing tells them apart.
        """
        if not STUDY_ID.fullmatch(study_id):  # no lookup of what cannot be an id (NUL bytes...)
            raise StudyNotFoundError(study_id)
        query = select(Study).where(Study.id == study_id).options(*options)
        if self.owner is not None:
            query = query.where(Study.owner == self.owner)
        study = session.scalars(query).one_or_none()
        if study is None:
            raise StudyNotFoundError(study_id)
        return study


def _first_line(err: DBAPIError) -> str:
    """The driver's message, first line (without the SQL and parameters SQLAlchemy adds)."""
    lines = str(err.orig).strip().splitlines()
    return lines[0] if lines else type(err.orig).__name__

"""The client-side deadline on PostgreSQL calls (``app.store.deadline``), through a TCP proxy
that can be paused: a server that answers gives its own statement timeout first; one that
never answers once connected fails each call at the deadline, its connection discarded; a
call that returned in time is never shut down later."""

import threading
import time
from collections.abc import Callable, Iterator
from functools import partial

import pytest
from sqlalchemy import Connection, Engine, text
from sqlalchemy.exc import OperationalError

from app.store import StoreTimeouts, create_store_engine
from app.store.database import DEADLINE_GRACE_S
from harness.proxy import StallingProxy, stalling_proxy
from tests.store.conftest import postgres_url

TIMEOUTS = StoreTimeouts(connect_s=2, statement_s=0.5, pool_s=1)
MARGIN_S = 1.0
"""Slack on a measured duration, s (two shared cores, a loaded CI machine)."""


@pytest.fixture
def proxied() -> Iterator[tuple[Engine, StallingProxy]]:
    """An engine with :data:`TIMEOUTS` on the test PostgreSQL through a forwarding proxy."""
    url = postgres_url()
    with stalling_proxy((url.host or "127.0.0.1", url.port or 5432)) as proxy:
        engine = create_store_engine(url.set(host="127.0.0.1", port=proxy.port), TIMEOUTS)
        try:
            yield engine, proxy
        finally:
            engine.dispose()


def at_once(calls: list[Callable[[], object]], within_s: float) -> list[tuple[Exception, float]]:
    """Each call on a thread of its own: what it raised and how long it took, s. Fails when one
    is still waiting after ``within_s`` (its daemon thread is freed when the proxy closes)."""
    outcomes: dict[int, tuple[Exception, float]] = {}

    def run(index: int) -> None:
        start = time.perf_counter()
        try:
            calls[index]()
        except Exception as err:
            outcomes[index] = err, time.perf_counter() - start

    threads = [threading.Thread(target=run, args=(i,), daemon=True) for i in range(len(calls))]
    for thread in threads:
        thread.start()
    end = time.monotonic() + within_s
    for thread in threads:
        thread.join(max(0.0, end - time.monotonic()))
    assert not any(thread.is_alive() for thread in threads), f"still waiting after {within_s} s"
    assert len(outcomes) == len(calls), "a call returned"
    return [outcomes[i] for i in range(len(calls))]


def select_one(connection: Connection) -> None:
    connection.execute(text("SELECT 1"))


def commit(connection: Connection) -> None:
    connection.commit()


def test_the_deadline_is_the_statement_timeout_and_a_grace():
    assert TIMEOUTS.deadline_s == TIMEOUTS.statement_s + DEADLINE_GRACE_S == 2.5


@pytest.mark.parametrize("call", [select_one, commit])
def test_calls_the_server_never_answers_fail_at_the_deadline(
    proxied, call: Callable[[Connection], None]
):
    engine, proxy = proxied
    connections = [engine.connect() for _ in range(3)]
    for connection in connections:
        select_one(connection)  # in a transaction: a commit has a COMMIT to send
    proxy.pause()

    calls = [partial(call, connection) for connection in connections]
    outcomes = at_once(calls, within_s=TIMEOUTS.deadline_s + MARGIN_S)

    for (error, took), connection in zip(outcomes, connections, strict=True):
        assert isinstance(error, OperationalError), error
        assert "the client's deadline" in str(error.orig)
        assert TIMEOUTS.deadline_s <= took, took
        assert connection.invalidated
        connection.close()
    watchdogs = [thread for thread in threading.enumerate() if thread.name == "store-deadline"]
    assert len(watchdogs) == 1


def test_the_pre_ping_of_a_pooled_connection_is_bounded(proxied):
    engine, proxy = proxied
    with engine.connect() as connection:
        select_one(connection)
    proxy.pause()

    limit = TIMEOUTS.deadline_s + TIMEOUTS.connect_s  # the ping shut down, then a new connection
    [(error, took)] = at_once([engine.connect], within_s=limit + MARGIN_S)

    assert isinstance(error, OperationalError), error
    assert TIMEOUTS.deadline_s <= took, took


def test_a_server_that_answers_cancels_a_long_statement_itself(proxied):
    engine, _ = proxied
    with engine.connect() as connection:
        start = time.perf_counter()
        with pytest.raises(OperationalError, match="statement timeout"):
            connection.execute(text("SELECT pg_sleep(5)"))
        took = time.perf_counter() - start
        assert TIMEOUTS.statement_s <= took < TIMEOUTS.deadline_s, took
        assert not connection.invalidated
        connection.rollback()
        assert connection.execute(text("SELECT 2")).scalar() == 2


def test_a_call_that_returned_in_time_is_not_shut_down_later(proxied):
    engine, _ = proxied
    with engine.connect() as connection:
        driver = connection.connection.dbapi_connection
        connection.execute(text("SELECT pg_sleep(0.2)"))
        connection.commit()
        time.sleep(TIMEOUTS.deadline_s + 0.5)  # both calls' deadlines have passed

        assert connection.execute(text("SELECT 3")).scalar() == 3
        assert connection.connection.dbapi_connection is driver


def test_a_raw_cursor_is_bounded_too(proxied):
    """What the readiness probe's check uses: the driver's own cursor of a pooled connection."""
    engine, proxy = proxied
    raw = engine.raw_connection()
    cursor = raw.cursor()
    cursor.execute("SELECT 1")
    proxy.pause()

    [(error, took)] = at_once([partial(cursor.execute, "SELECT 1")], TIMEOUTS.deadline_s + MARGIN_S)

    assert "the client's deadline" in str(error), error
    assert TIMEOUTS.deadline_s <= took, took
    raw.invalidate()

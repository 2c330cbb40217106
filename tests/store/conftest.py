"""The store tests run against SQLite (a temporary file) and a real PostgreSQL server.

PostgreSQL is ``TEST_DATABASE_URL`` when set (``.ci/run`` sets it), else the local server that
``.ci/run`` creates (role and password ``studies``, database ``studies_test`` on
127.0.0.1:5432). Each test gets a schema of its own, dropped afterwards. When no local server
answers, the PostgreSQL cases are skipped, saying why; when ``TEST_DATABASE_URL`` names a server
that does not answer, they fail (CI must not pass by skipping them).
"""

import os
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from uuid import uuid4

import pytest
from sqlalchemy import create_engine, text
from sqlalchemy.engine import URL, make_url
from sqlalchemy.exc import OperationalError

LOCAL_POSTGRES = "postgresql+psycopg://studies:studies@127.0.0.1:5432/studies_test"


@cache
def _postgres() -> tuple[URL | None, str]:
    """The PostgreSQL URL to test against and, when it is unreachable, why."""
    url = make_url(os.environ.get("TEST_DATABASE_URL", LOCAL_POSTGRES))
    engine = create_engine(url, connect_args={"connect_timeout": 3})
    try:
        with engine.connect():
            return url, ""
    except OperationalError as err:
        reason = str(err.orig).strip().splitlines()[0]
        return None, (
            f"no PostgreSQL server at {url.render_as_string(hide_password=True)} ({reason}); "
            "set TEST_DATABASE_URL or start a local server (see .ci/run)"
        )
    finally:
        engine.dispose()


def postgres_url() -> URL:
    """The test PostgreSQL's URL; the test is skipped without one, and fails when
    ``TEST_DATABASE_URL`` names a server that does not answer."""
    url, reason = _postgres()
    if url is None and "TEST_DATABASE_URL" in os.environ:
        pytest.fail(reason)
    if url is None:
        pytest.skip(reason)
    return url


@contextmanager
def empty_schema() -> Iterator[tuple[URL, str]]:
    """``(url, schema)``: a schema of its own on the test PostgreSQL, dropped afterwards."""
    url = postgres_url()
    schema = f"test_{uuid4().hex[:16]}"
    admin = create_engine(url)
    with admin.begin() as connection:
        connection.execute(text(f"CREATE SCHEMA {schema}"))
    try:
        yield url, schema
    finally:
        with admin.begin() as connection:
            connection.execute(text(f"DROP SCHEMA {schema} CASCADE"))
        admin.dispose()


@pytest.fixture(params=["sqlite", "postgresql"])
def database_url(request: pytest.FixtureRequest, tmp_path) -> Iterator[str]:
    """A URL of an empty database on each backend."""
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path}/store/studies.db"
        return
    with empty_schema() as (url, schema):
        scoped = url.update_query_dict({"options": f"-csearch_path={schema}"})
        yield scoped.render_as_string(hide_password=False)

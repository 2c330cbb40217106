"""Store outages through a real server (uvicorn on loopback): a PostgreSQL that is down, or
hung (a TCP proxy that accepts and then moves no byte), is a 503 with ``Retry-After`` on the
study endpoints within the store's timeouts; the compute endpoints and the probes keep
answering; a replica starts without its store and becomes ready once the store is back.

The tests of a store that is down or hung from the start need no database; those where it
comes back, or hangs once opened, need the PostgreSQL of ``tests/store/conftest.py``.
"""

import re
import socket
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from uuid import uuid4

import httpx
import pytest

from app.store.database import DEADLINE_GRACE_S
from harness.proxy import StallingProxy, stalling_proxy
from harness.server import Server, loopback_server
from tests.store.conftest import empty_schema

TIMEOUTS = {"STORE_CONNECT_TIMEOUT_S": "4", "STORE_POOL_TIMEOUT_S": "1",
            "STORE_STATEMENT_TIMEOUT_S": "2", "ACCESS_LOG": "false"}  # fmt: skip
STUDY = {
    "model": {"aircraft": {"preset": "navion"}},
    "measurement": {
        "kind": "frequency_response",
        "omega_rad_s": [1.0, 4.0, 5.0],
        "channels": {"r": {"magnitude_db": [1.7, 7.7, 11.4], "phase_deg": [-53.5, -84.2, -159.9]}},
    },
}
FREQUENCY_RESPONSE = {"frequency": {"start": 0.1, "stop": 10.0, "points": 50}}
PROMPT_S = 2.0
"""How soon the probes and the compute endpoints answer meanwhile, s: less than the store's
connect timeout (4 s), which a request queued behind the store would wait, with room for a
flood's load on two shared cores (the flood is as many requests as the request threads)."""
POOL_SIZE = 5
"""The store's connections (and slots) per process: SQLAlchemy's default pool."""


def postgres_url(port: int, database: str = "studies_test", schema: str | None = None) -> str:
    url = f"postgresql+psycopg://studies:studies@127.0.0.1:{port}/{database}"
    return url if schema is None else f"{url}?options=-csearch_path%3D{schema}"


def answered_again(get: Callable[[], httpx.Response]) -> httpx.Response:
    """The first 200 of ``get()`` once the store is back, within 30 s; every answer before
    it a 503."""
    deadline = time.monotonic() + 30
    while (answer := get()).status_code != 200:
        assert answer.status_code == 503 and time.monotonic() < deadline
        time.sleep(0.5)
    return answer


def closed_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])  # nothing listens once it is closed


def timed(call, *args, **kwargs) -> tuple[httpx.Response, float]:
    start = time.perf_counter()
    response = call(*args, **kwargs)
    return response, time.perf_counter() - start


def assert_unavailable(response: httpx.Response) -> None:
    """A 503 with Retry-After that names the store but not where it is (the log does)."""
    assert response.status_code == 503, response.text
    assert int(response.headers["retry-after"]) >= 1
    detail = response.json()["detail"]
    assert "store" in detail
    assert not re.search(r"\d+\.\d+\.\d+\.\d+|port \d+|localhost", detail), detail


def assert_compute_and_probes_answer(
    server: Server, client: httpx.Client | None = None, *, within_s: float = PROMPT_S
) -> None:
    """``/livez``, ``/health`` and a frequency response answer 200 within ``within_s`` each
    (on ``client``'s open connection when given: the connection's setup is not the server's
    answer)."""
    client = client or httpx.Client(timeout=10)
    for path in ("/livez", "/health"):
        response, took = timed(client.get, f"{server.url}{path}")
        assert response.status_code == 200 and took < within_s, (path, took)
    response, took = timed(
        client.post, f"{server.url}/v1/frequency-response", json=FREQUENCY_RESPONSE
    )
    assert response.status_code == 200 and took < within_s, took


@pytest.fixture
def postgres_schema() -> Iterator[tuple[str, int]]:
    """``(schema, port)`` of an empty schema of the test PostgreSQL; skipped without one."""
    with empty_schema() as (url, schema):
        yield schema, int(url.port or 5432)


def test_a_replica_starts_with_the_store_down_and_answers_503s(tmp_path):
    environment = {**TIMEOUTS, "DATABASE_URL": postgres_url(closed_port())}
    with loopback_server(environment=environment, log=tmp_path / "server.log") as server:
        ready = httpx.get(f"{server.url}/readyz", timeout=10)
        created, took = timed(httpx.post, f"{server.url}/v1/studies", json=STUDY, timeout=10)
        listed = httpx.get(f"{server.url}/v1/studies", timeout=10)

        assert ready.status_code == 503
        assert_unavailable(created)
        assert_unavailable(listed)
        assert took < 5.0
        assert_compute_and_probes_answer(server)


def send_at_once(server: Server, count: int) -> list[httpx.Response]:
    def one(i: int) -> httpx.Response:
        if i % 2:
            return httpx.get(f"{server.url}/v1/studies/{uuid4().hex}", timeout=60)
        return httpx.post(f"{server.url}/v1/studies", json=STUDY, timeout=60)

    with ThreadPoolExecutor(count) as pool:
        return list(pool.map(one, range(count)))


def assert_floods_fail_fast_while_compute_answers(server: Server, *, count: int = 40) -> None:
    """A flood of study requests: each a 503 in bounded time; meanwhile the compute endpoints
    and the probes answer within :data:`PROMPT_S`."""
    answers: list[httpx.Response] = []
    probes = httpx.Client(timeout=10)
    assert_compute_and_probes_answer(server, probes)  # its connection open before the flood
    start = time.perf_counter()
    flood = threading.Thread(target=lambda: answers.extend(send_at_once(server, count)))
    flood.start()
    time.sleep(0.5)
    while flood.is_alive() and time.perf_counter() - start < 30:
        assert_compute_and_probes_answer(server, probes)
        time.sleep(0.2)
    flood.join(timeout=60)
    assert not flood.is_alive()
    assert time.perf_counter() - start < 30
    assert len(answers) == count
    for response in answers:
        assert_unavailable(response)


def test_a_store_hung_from_the_start_is_a_503_and_compute_keeps_answering(tmp_path):
    with stalling_proxy(None) as proxy:  # accepts, never answers
        environment = {**TIMEOUTS, "DATABASE_URL": postgres_url(proxy.port)}
        with loopback_server(environment=environment, log=tmp_path / "server.log") as server:
            ready, took = timed(httpx.get, f"{server.url}/readyz", timeout=10)
            assert ready.status_code == 503 and took < 3.0
            assert_readiness_fails_at_once(server)

            assert_floods_fail_fast_while_compute_answers(server)


def assert_readiness_fails_at_once(server: Server) -> None:
    """Once a check failed or hung past its timeout, ``/readyz`` is a 503 at once."""
    with httpx.Client(timeout=10) as client:
        for _ in range(10):
            ready, took = timed(client.get, f"{server.url}/readyz")
            assert ready.status_code == 503 and took < 0.5, took
            time.sleep(0.3)


def test_a_replica_becomes_ready_when_its_store_comes_back(tmp_path, postgres_schema):
    schema, port = postgres_schema
    proxy = StallingProxy(("127.0.0.1", port))
    proxy.pause()
    environment = {**TIMEOUTS, "DATABASE_URL": postgres_url(proxy.port, schema=schema)}
    try:
        with loopback_server(environment=environment, log=tmp_path / "server.log") as server:
            assert httpx.get(f"{server.url}/readyz", timeout=10).status_code == 503
            assert_unavailable(httpx.post(f"{server.url}/v1/studies", json=STUDY, timeout=10))

            proxy.resume()
            deadline = time.monotonic() + 20
            while httpx.get(f"{server.url}/readyz", timeout=10).status_code != 200:
                assert time.monotonic() < deadline, "never ready"
                time.sleep(0.5)
            created = httpx.post(f"{server.url}/v1/studies", json=STUDY, timeout=30)
            assert created.status_code == 201, created.text
    finally:
        proxy.close()


def test_a_store_that_hangs_once_open_is_a_503_then_recovers(tmp_path, postgres_schema):
    schema, port = postgres_schema
    with stalling_proxy(("127.0.0.1", port)) as proxy:
        environment = {**TIMEOUTS, "DATABASE_URL": postgres_url(proxy.port, schema=schema)}
        with loopback_server(environment=environment, log=tmp_path / "server.log") as server:
            created = httpx.post(f"{server.url}/v1/studies", json=STUDY, timeout=30)
            assert created.status_code == 201, created.text
            study = f"{server.url}/v1/studies/{created.json()['id']}"

            proxy.pause()
            ready, took = timed(httpx.get, f"{server.url}/readyz", timeout=10)
            assert ready.status_code == 503 and took < 3.0
            assert_readiness_fails_at_once(server)
            assert_floods_fail_fast_while_compute_answers(server)

            proxy.resume()
            answer = answered_again(partial(httpx.get, study, timeout=30))
            assert answer.json()["id"] == created.json()["id"]


def test_a_store_that_hangs_for_good_frees_its_requests_and_connections(tmp_path, postgres_schema):
    """With the store hung once open and never back, each study request is a 503 within the
    client's deadline on its statements (``STORE_STATEMENT_TIMEOUT_S`` + the grace, here the
    pool's pre-ping) and the connect timeout of the one new connection tried after it: its
    thread is freed, not held until the client gives up. Then requests as many as the pool's
    connections each get a slot and a connection (no 503 for "busy"), and fail as promptly."""
    schema, port = postgres_schema
    connect_s = float(TIMEOUTS["STORE_CONNECT_TIMEOUT_S"])
    deadline_s = float(TIMEOUTS["STORE_STATEMENT_TIMEOUT_S"]) + DEADLINE_GRACE_S
    with stalling_proxy(("127.0.0.1", port)) as proxy:
        environment = {**TIMEOUTS, "DATABASE_URL": postgres_url(proxy.port, schema=schema)}
        with loopback_server(environment=environment, log=tmp_path / "server.log") as server:
            created = httpx.post(f"{server.url}/v1/studies", json=STUDY, timeout=30)
            assert created.status_code == 201, created.text
            study = f"{server.url}/v1/studies/{created.json()['id']}"
            client = httpx.Client(timeout=30)
            read = partial(timed, client.get, study)
            write = partial(timed, client.post, f"{server.url}/v1/studies", json=STUDY)

            proxy.pause()
            with ThreadPoolExecutor(2) as pool:
                hung = [pool.submit(read), pool.submit(write)]
            for response, took in (future.result() for future in hung):
                assert_unavailable(response)
                assert took < deadline_s + connect_s + PROMPT_S, took

            with ThreadPoolExecutor(POOL_SIZE) as pool:
                after = [pool.submit([read, write][i % 2]) for i in range(POOL_SIZE)]
            for response, took in (future.result() for future in after):
                assert_unavailable(response)
                assert response.json()["detail"].startswith("the study store failed")
                assert took < connect_s + PROMPT_S, took

            proxy.resume()
            answer = answered_again(partial(client.get, study))
            assert answer.json()["id"] == created.json()["id"]

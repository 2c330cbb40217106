"""Limits of the transport, through a real server (uvicorn on loopback, started as ``make serve``
starts it): request heads bounded in size, request bodies in the time they may take to arrive,
the probes answering meanwhile, the metrics bounded whatever methods clients send, and the
Retry-After of a flood of fits."""

import contextlib
import math
import socket
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor

import httpx
import pytest

from app.schemas.fit import EXAMPLE_REQUESTS as FIT_EXAMPLES
from harness.server import Server, loopback_server

BODY_READ_TIMEOUT_S = 1.0
PROBE_TIMEOUT_S = 1.0  # Kubernetes' default timeoutSeconds: a slower probe restarts the replica
FIT = FIT_EXAMPLES["fit"]["value"]


@pytest.fixture(scope="module")
def server() -> Iterator[Server]:
    environment = {"BODY_READ_TIMEOUT_S": str(BODY_READ_TIMEOUT_S), "ACCESS_LOG": "false"}
    with loopback_server(environment=environment, log_level="warning") as running:
        yield running


def address(server: Server) -> tuple[str, int]:
    host, port = server.url.removeprefix("http://").split(":")
    return host, int(port)


def status_of(answer: bytes) -> int:
    """The status code of a raw HTTP/1.1 answer (0 when the server sent nothing)."""
    return int(answer.split(b" ", 2)[1]) if answer.startswith(b"HTTP/1.1 ") else 0


def read_answer(sock: socket.socket, timeout_s: float) -> bytes:
    """What the server sends until it closes the connection or ``timeout_s`` passes."""
    sock.settimeout(timeout_s)
    chunks = []
    try:
        while chunk := sock.recv(65536):
            chunks.append(chunk)
    except (TimeoutError, ConnectionResetError):
        pass  # the server keeps the connection open, or reset it after its answer
    return b"".join(chunks)


def assert_probes_answer_fast(server: Server) -> None:
    """Each probe answers, on a new connection as a kubelet's, within its default timeout. The
    client is built first: building one (its TLS context) took 0.03-0.06 s here, more on CI."""
    with httpx.Client(limits=httpx.Limits(max_keepalive_connections=0), timeout=5) as client:
        for probe in ("/livez", "/health"):
            start = time.perf_counter()
            assert client.get(f"{server.url}{probe}").status_code == 200
            assert time.perf_counter() - start < PROBE_TIMEOUT_S, probe


def test_headers_over_max_header_bytes_are_a_431(server):
    response = httpx.get(f"{server.url}/health", headers={"X-Padding": "x" * 40_000}, timeout=10)

    assert response.status_code == 431
    assert "MAX_HEADER_BYTES" in response.json()["detail"]


def test_a_head_of_a_megabyte_is_refused_without_being_read_whole(server):
    head = b"GET /health HTTP/1.1\r\nHost: x\r\nX-API-Key: " + b"k" * 1_000_000 + b"\r\n\r\n"
    start = time.perf_counter()
    with socket.create_connection(address(server)) as sock:
        with contextlib.suppress(BrokenPipeError, ConnectionResetError):
            sock.sendall(head)  # the server may stop reading and close: as refused
        answer = read_answer(sock, 5.0)

    assert status_of(answer) in (0, 400, 431)
    assert time.perf_counter() - start < 3.0
    assert_probes_answer_fast(server)


def test_a_stalled_body_is_a_408_after_body_read_timeout_s(server):
    with socket.create_connection(address(server)) as sock:
        sock.sendall(
            b"POST /v1/frequency-response HTTP/1.1\r\nHost: x\r\n"
            b'Content-Type: application/json\r\nContent-Length: 1000\r\n\r\n{"freq'
        )
        start = time.perf_counter()
        answer = read_answer(sock, 10 * BODY_READ_TIMEOUT_S)
        waited = time.perf_counter() - start

    assert status_of(answer) == 408, answer[:200]
    assert b"BODY_READ_TIMEOUT_S" in answer
    assert BODY_READ_TIMEOUT_S * 0.9 <= waited < BODY_READ_TIMEOUT_S + 3.0


def test_many_stalled_bodies_neither_stall_the_probes_nor_outlive_the_timeout(server):
    head = (
        b"POST /v1/compare HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        b"Content-Length: 100000\r\n\r\n{"
    )
    sockets = [socket.create_connection(address(server)) for _ in range(200)]
    try:
        for sock in sockets:
            sock.sendall(head)
        assert_probes_answer_fast(server)
        time.sleep(BODY_READ_TIMEOUT_S + 1.0)
        answers = [read_answer(sock, 2.0) for sock in sockets[:20]]
    finally:
        for sock in sockets:
            sock.close()

    assert {status_of(a) for a in answers} == {408}
    assert_probes_answer_fast(server)


def test_made_up_methods_do_not_grow_the_metrics(server):
    """Each method a client makes up was a series of its own: 20,000 took /metrics from 40 KB
    to 35.7 MB. They are all ``method="other"`` now."""
    metrics = f"{server.url}/metrics"
    httpx.get(metrics)  # its own series exists before the size is taken
    before = len(httpx.get(metrics).content)
    for number in range(200):
        with socket.create_connection(address(server)) as sock:
            sock.sendall(f"M{number:06d} /health HTTP/1.1\r\nHost: x\r\n"
                         "Connection: close\r\n\r\n".encode())  # fmt: skip
            assert status_of(read_answer(sock, 5.0)) == 405
    text = httpx.get(metrics).text

    assert 'http_requests_total{method="other",route="/health",status="405"} 200.0' in text
    assert "M000000" not in text
    assert len(text.encode()) - before < 4096  # one new series, its histogram: about 2.5 KB


def test_the_retry_after_of_a_flood_of_fits_is_the_measured_fit_duration(tmp_path):
    environment = {"MAX_CONCURRENT_HEAVY": "1", "HEAVY_QUEUE_WAIT_S": "0", "MAX_HEAVY_WAITING": "0",
                   "FIT_TIME_LIMIT_S": "30", "ACCESS_LOG": "false"}  # fmt: skip
    with loopback_server(environment=environment, log=tmp_path / "server.log") as running:
        fit = f"{running.url}/v1/fit"
        start = time.perf_counter()
        assert httpx.post(fit, json=FIT, timeout=60).status_code == 200
        measured_s = time.perf_counter() - start
        with ThreadPoolExecutor(8) as pool:
            answers = list(pool.map(lambda _: httpx.post(fit, json=FIT, timeout=60), range(8)))

    refused = [a for a in answers if a.status_code == 503]
    assert refused, "no 503: the flood did not saturate the one slot"
    assert {a.status_code for a in answers} <= {200, 503}
    for answer in refused:
        assert 1 <= int(answer.headers["retry-after"]) <= math.ceil(measured_s) + 1  # not 30

"""Connections bounded in time (app/api/connections.py), through a real server started
as ``make serve`` starts it: a connection that sends nothing, or half a head, is closed after
the 5 s keep-alive timeout; one that completes its head in time is answered and kept alive;
many such idle connections leave the probes answering; a client that stops reading its answer
loses it after the write timeout, and one that reads slowly does not."""

import contextlib
import select
import socket
import time

import httpx
import pytest

from harness.server import loopback_server

HEAD_TIMEOUT_S = 5.0  # --timeout-keep-alive in harness.server.HTTP_OPTIONS, as in the Makefile


@pytest.fixture(scope="module")
def server():
    with loopback_server(environment={"ACCESS_LOG": "false"}, log_level="warning") as running:
        host, port = running.url.removeprefix("http://").split(":")
        yield running.url, (host, int(port))


def closed_after_s(sock: socket.socket, limit_s: float) -> float | None:
    """Seconds until the server closes ``sock`` (reads give b""), or None if still open."""
    start = time.perf_counter()
    sock.settimeout(limit_s)
    try:
        while sock.recv(65536):
            pass
    except TimeoutError:
        return None
    except ConnectionResetError:
        pass
    return time.perf_counter() - start


@pytest.mark.parametrize("sent", [b"", b"GET /health HTTP/1.1\r\nHost: x\r\n"])
def test_a_connection_without_a_whole_head_is_closed_after_the_timeout(server, sent):
    _, address = server
    with socket.create_connection(address) as sock:
        sock.sendall(sent)
        waited = closed_after_s(sock, HEAD_TIMEOUT_S + 5.0)
    assert waited is not None, "still open 10 s later"
    assert HEAD_TIMEOUT_S * 0.9 <= waited <= HEAD_TIMEOUT_S + 2.0


def test_a_keep_alive_connection_serves_requests_then_times_out_idle(server):
    _, address = server
    with socket.create_connection(address) as sock:
        sock.settimeout(5.0)
        for _ in range(3):  # each head in time: answered on the same connection
            sock.sendall(b"GET /health HTTP/1.1\r\nHost: x\r\n\r\n")
            answer = b""
            while not answer.endswith(b"}"):  # the head, then the JSON body
                answer += sock.recv(65536)
            assert answer.startswith(b"HTTP/1.1 200 ")
            time.sleep(1.0)
        waited = closed_after_s(sock, HEAD_TIMEOUT_S + 5.0)
    assert waited is not None and waited <= HEAD_TIMEOUT_S + 2.0


def test_idle_connections_leave_the_probes_answering_and_are_released(server):
    url, address = server
    idle = [socket.create_connection(address) for _ in range(300)]
    try:
        for _ in range(3):
            start = time.perf_counter()
            assert httpx.get(f"{url}/livez", timeout=5).status_code == 200
            assert time.perf_counter() - start < 1.0  # Kubernetes' default probe timeout
        released = [closed_after_s(sock, HEAD_TIMEOUT_S + 5.0) for sock in idle[:20]]
    finally:
        for sock in idle:
            sock.close()
    assert all(waited is not None for waited in released)


WRITE_TIMEOUT_S = 2.0
"""RESPONSE_WRITE_TIMEOUT_S of the write tests' server (30 s by default)."""


@pytest.fixture(scope="module")
def write_timed_server():
    environment = {"ACCESS_LOG": "false", "RESPONSE_WRITE_TIMEOUT_S": str(WRITE_TIMEOUT_S)}
    with loopback_server(environment=environment, log_level="warning") as running:
        host, port = running.url.removeprefix("http://").split(":")
        yield int(port)


def asked_for_an_answer(port: int, points: int) -> socket.socket:
    """A connection with a small receive buffer that asked for a frequency response of every
    pair of the T-37 at ``points`` frequencies (some 80 bytes a point and pair)."""
    body = (b'{"aircraft": {"preset": "t37"}, "models": {"steady": {"effects": []}}, '
            b'"frequency": {"start": 0.01, "stop": 100, "points": %d}}' % points)  # fmt: skip
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 16384)
    sock.connect(("127.0.0.1", port))
    head = b"POST /v1/frequency-response HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
    sock.sendall(head + b"Content-Length: %d\r\n\r\n%s" % (len(body), body))
    return sock


def read_answer(sock: socket.socket, pause_s: float = 0.0) -> tuple[int, int]:
    """(Content-Length, bytes of the body received) until the server closes or completes."""
    sock.settimeout(10.0)
    received = b""
    length = None
    with contextlib.suppress(ConnectionResetError):
        while chunk := sock.recv(65536):
            received += chunk
            if length is None and b"\r\n\r\n" in received:
                head = received.split(b"\r\n\r\n", 1)[0].decode()
                length = int(head.lower().split("content-length: ", 1)[1].split("\r\n")[0])
            if length is not None and len(received.split(b"\r\n\r\n", 1)[1]) >= length:
                break
            time.sleep(pause_s)
    assert length is not None, received[:200]
    return length, len(received.split(b"\r\n\r\n", 1)[1])


def test_a_client_that_stops_reading_its_answer_loses_it_after_the_write_timeout(
    write_timed_server,
):
    """16 MB asked for, then nothing read for 3 write timeouts: the server aborted the
    connection (its buffer freed), so the body arrives cut short. Without the timeout the whole
    answer waits in the server's memory for as long as the client stays."""
    with asked_for_an_answer(write_timed_server, 20_000) as sock:
        time.sleep(3 * WRITE_TIMEOUT_S)
        length, received = read_answer(sock)
    assert length > 15_000_000
    assert received < length, "the whole answer was kept for a client that read nothing"


def test_a_client_that_reads_slowly_gets_its_whole_answer(write_timed_server):
    """About 1.6 MB read 64 KiB at a time, 0.2 s apart (some 5 s in all, over twice the write
    timeout): the buffer shrinks at every check, so the answer is whole."""
    with asked_for_an_answer(write_timed_server, 2_000) as sock:
        start = time.perf_counter()
        length, received = read_answer(sock, pause_s=0.2)
        took = time.perf_counter() - start
    assert received == length
    assert took > 2 * WRITE_TIMEOUT_S, took  # the timeout was live throughout


def closed_by_the_server(sockets: list[socket.socket]) -> list[bool]:
    """Which of ``sockets`` the server has closed (readable within 0.2 s: the server sends
    nothing else to a connection that sent nothing)."""
    readable, _, _ = select.select(sockets, [], [], 0.2)
    return [sock in readable for sock in sockets]


def test_past_max_connections_the_longest_idle_ones_make_room_for_the_probes():
    """The issue's 20,400 idle connections against 20,000 descriptors, scaled down: 300 idle
    connections against MAX_CONNECTIONS=100. Each new one closes the longest idle one, so the
    probes are answered, and the newest idle connections are the ones kept."""
    environment = {"ACCESS_LOG": "false", "MAX_CONNECTIONS": "100"}
    with loopback_server(environment=environment, log_level="warning") as running:
        host, port = running.url.removeprefix("http://").split(":")
        idle = [socket.create_connection((host, int(port))) for _ in range(300)]
        try:
            probes = []
            for _ in range(3):
                start = time.perf_counter()
                assert httpx.get(f"{running.url}/livez", timeout=5).status_code == 200
                probes.append(time.perf_counter() - start)
            closed = closed_by_the_server(idle)  # well within the 5 s head timeout
        finally:
            for sock in idle:
                sock.close()
    assert max(probes) < 1.0, probes  # Kubernetes' default probe timeout
    assert sum(not c for c in closed) <= 100
    assert all(closed[:150]) and not any(closed[-50:])  # the oldest went first

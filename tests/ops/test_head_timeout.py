"""Request heads bounded in time (app/api/head_timeout.py), through a real server started as
``make serve`` starts it: a connection that sends nothing, or half a head, is closed after the
5 s keep-alive timeout; one that completes its head in time is answered and kept alive; and
many such idle connections leave the probes answering."""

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

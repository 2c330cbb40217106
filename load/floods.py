"""The probes under floods, the 5xx answers of the floods, the server's memory, and the timing
of another key's study: the figures of issues 13 and 25, against a real server."""

import json
import multiprocessing
import os
import socket
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import httpx
import numpy as np

from harness.proxy import stalling_proxy
from harness.report import Row
from harness.server import Server, loopback_server
from harness.timing import median_difference_interval, percentile_ms
from load.mix import REQUESTS
from load.oracle import KEYS, owner_timings

FLOOD_S = float(os.environ.get("LOAD_FLOOD_S", "10"))
FLOOD_CLIENTS = int(os.environ.get("LOAD_FLOOD_CLIENTS", "12"))
PROBE_INTERVAL_S = 0.05
ORACLE_POINTS, ORACLE_PAIRS = 20_000, 300
PROBE_GOAL_MS = 100.0

TITLE = "Load: probes under floods, and no timing oracle"

RSS_GOAL_MIB = 1024.0
"""The README's sizing of one process of a replica (the server's, or one worker's), MiB."""
IDLE_PER_CLIENT = 200
"""Connections each client of the idle-connections flood opens and leaves idle: 2,400 in all,
on a server whose MAX_CONNECTIONS is 1,000 (the issue's 20,400 against 20,000, scaled)."""

Send = Callable[[httpx.Client], int]
"""One request of a flood on the client's connection; its status (what the client saw)."""


@cache
def time_history_body(samples: int = 100_000) -> bytes:
    """A compare request of one record of ``samples`` samples (about 5 MB of JSON): a random
    aileron input and a roll rate that follows it through a first-order lag, with noise."""
    rng = np.random.default_rng(0)
    u = rng.normal(size=samples)
    y = np.convolve(u, np.exp(-np.arange(50) / 10.0))[:samples] + 0.1 * rng.normal(size=samples)
    record = {"t": (np.arange(samples) * 0.01).tolist(), "delta_a": u.tolist(), "p": y.tolist()}
    body = {"model": {}, "measurement": {"kind": "time_history", "records": [record]}}
    return json.dumps(body).encode()


def fits(client: httpx.Client) -> int:
    path, body = REQUESTS["fit"]
    return client.post(path, json=body).status_code


def large_bodies(client: httpx.Client) -> int:
    headers = {"content-type": "application/json"}
    return client.post("/v1/compare", content=time_history_body(), headers=headers).status_code


def study_requests(client: httpx.Client) -> int:
    path, body = REQUESTS["compare"]
    return client.post("/v1/studies", json=body).status_code


WIDE_HEADER = ",".join(["omega_rad_s", *(f"c{i}" for i in range(21_000))]).encode() + b"\n"
"""The issue's 63 KB CSV whose header holds 21,000 columns (6.6 s each to refuse, before)."""


def wide_headers(client: httpx.Client) -> int:
    files = [("measurement", ("wide.csv", WIDE_HEADER, "text/csv"))]
    model = json.dumps({"aircraft": {"preset": "navion"}})
    return client.post("/v1/compare/upload", data={"model": model}, files=files).status_code


def largest_answer(points: int = 20_000, models: int = 1) -> dict[str, Any]:
    """A frequency-response request of every pair of the T-37 under ``models`` models at
    ``points`` frequencies: 16 MB of answer for one model (MAX_ANSWER_POINTS)."""
    lags = {f"lag {i}": {"effects": [{"name": "actuator_lag", "params": {"tau": 0.05 * (i + 1)}}]}
            for i in range(models - 1)}  # fmt: skip
    return {"aircraft": {"preset": "t37"}, "models": {"steady": {"effects": []}} | lags,
            "frequency": {"start": 0.01, "stop": 100.0, "points": points}}  # fmt: skip


def large_answers(client: httpx.Client) -> int:
    return client.post("/v1/frequency-response", json=largest_answer()).status_code


def oversized_answers(client: httpx.Client) -> int:
    """The issue's 218-byte request of 20,000 points x 5 models (78 MB before; now a 422)."""
    return client.post("/v1/frequency-response", json=largest_answer(models=5)).status_code


def unread_answers(client: httpx.Client) -> int:
    """Ask for the largest answer on a connection of its own, read none of it for 5 s, hang
    up: the answer waits in the server's buffer meanwhile. The status is not read: 200."""
    host, port = str(client.base_url.host), int(client.base_url.port or 80)
    body = json.dumps(largest_answer()).encode()
    with socket.create_connection((host, port)) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 16384)
        head = b"POST /v1/frequency-response HTTP/1.1\r\nHost: x\r\nContent-Type: application/json"
        sock.sendall(head + b"\r\nContent-Length: %d\r\n\r\n%s" % (len(body), body))
        time.sleep(5.0)
    return 200


def idle_connections(client: httpx.Client) -> int:
    """Open :data:`IDLE_PER_CLIENT` connections that send nothing, hold them 2 s, close them;
    the status of the last ``/health`` on the client's own connection."""
    host, port = str(client.base_url.host), int(client.base_url.port or 80)
    idle = [socket.create_connection((host, port)) for _ in range(IDLE_PER_CLIENT)]
    time.sleep(2.0)
    for sock in idle:
        sock.close()
    return client.get("/health").status_code


def made_up_methods(client: httpx.Client) -> int:
    """A request whose method is no HTTP method (each a new /metrics series, before)."""
    return client.request(f"M{time.perf_counter_ns() % 10**6:06d}", "/health").status_code


@contextmanager
def plain_server() -> Iterator[Server]:
    with loopback_server(environment={"ACCESS_LOG": "false"}, log_level="warning") as server:
        yield server


@contextmanager
def server_with_a_large_study() -> Iterator[Server]:
    """A server storing one study of a 100,000-sample time history (5 MB)."""
    with plain_server() as server:
        headers = {"content-type": "application/json"}
        created = httpx.post(f"{server.url}/v1/studies", content=time_history_body(),
                             headers=headers, timeout=120)  # fmt: skip
        created.raise_for_status()
        yield server


def large_study_reads(client: httpx.Client) -> int:
    study = client.get("/v1/studies", params={"limit": 1}).json()["studies"][0]["id"]
    return client.get(f"/v1/studies/{study}").status_code


@contextmanager
def server_of_1000_connections() -> Iterator[Server]:
    environment = {"ACCESS_LOG": "false", "MAX_CONNECTIONS": "1000"}
    with loopback_server(environment=environment, log_level="warning") as server:
        yield server


@contextmanager
def server_with_a_hung_store() -> Iterator[Server]:
    """A server whose PostgreSQL accepts connections and never answers."""
    with stalling_proxy(None) as proxy:
        url = f"postgresql+psycopg://studies:studies@127.0.0.1:{proxy.port}/studies"
        environment = {"ACCESS_LOG": "false", "DATABASE_URL": url}
        with loopback_server(environment=environment, log_level="warning") as server:
            httpx.get(f"{server.url}/readyz", timeout=10)  # its first check: 503 after 2 s
            yield server


FLOODS: dict[str, tuple[Callable[[], AbstractContextManager[Server]], Send]] = {
    "fits (POST /v1/fit, 4 free, beyond MAX_CONCURRENT_HEAVY)": (plain_server, fits),
    "large bodies (POST /v1/compare, 5 MB time histories)": (plain_server, large_bodies),
    "store hung (POST /v1/studies, PostgreSQL silent)": (server_with_a_hung_store, study_requests),
    "wide CSV headers (POST /v1/compare/upload, 21,000 columns)": (plain_server, wide_headers),
    "largest answers (POST /v1/frequency-response, 16 MB each)": (plain_server, large_answers),
    "oversized answers (20,000 points x 5 models: 422)": (plain_server, oversized_answers),
    "unread answers (16 MB asked for, none read for 5 s)": (plain_server, unread_answers),
    "idle connections (2,400 against MAX_CONNECTIONS=1000)": (
        server_of_1000_connections,
        idle_connections,
    ),
    "made-up methods (GET /health as M000000 ...)": (plain_server, made_up_methods),
    "large study reads (GET /v1/studies/{id}, 5 MB measurement)": (
        server_with_a_large_study,
        large_study_reads,
    ),
}


@dataclass
class FloodResult:
    """The probes' latencies (ms) by path, the floods' answers by status (or error), the
    largest resident sizes seen (MiB) of the server's process and of any of its workers, and
    the size of ``/metrics`` after the flood (bytes)."""

    probes_ms: dict[str, list[float]]
    statuses: Counter
    server_rss_mib: float
    worker_rss_mib: float
    metrics_bytes: int


def rss_mib(pid: int) -> float:
    """The resident size of process ``pid``, MiB (Linux ``/proc``; 0 once it has ended)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return 0.0
    line = next(line for line in status.splitlines() if line.startswith("VmRSS:"))
    return int(line.split()[1]) / 1024


def children(pid: int) -> list[int]:
    """The processes ``pid`` started, from any of its threads (Linux ``/proc``)."""
    found = []
    for listing in Path(f"/proc/{pid}/task").glob("*/children"):
        found += [int(child) for child in listing.read_text().split()]
    return found


def flood(server: Server, send: Send) -> FloodResult:
    """From the server's start (its workers may still be starting), ``FLOOD_CLIENTS`` clients
    send ``send`` for ``FLOOD_S`` s while a prober, in a process of its own (as a kubelet is:
    the clients' threads do not delay its timing), times ``/livez`` and ``/readyz`` on a
    connection of its own and samples the server's memory."""
    statuses: Counter = Counter()
    lock = threading.Lock()

    def client_loop() -> None:
        with httpx.Client(base_url=server.url, timeout=120) as client:
            while time.perf_counter() < deadline:
                try:
                    status: int | str = send(client)
                except (httpx.HTTPError, OSError) as err:
                    status = type(err).__name__
                with lock:
                    statuses[status] += 1

    threads = [threading.Thread(target=client_loop) for _ in range(FLOOD_CLIENTS)]
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as prober:
        probed = prober.submit(probe, server.url, server.process.pid, FLOOD_S)
        while not Path(probe_started(server.process.pid)).exists():  # it times from here
            time.sleep(0.01)
        deadline = time.perf_counter() + FLOOD_S
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
        probes_ms, server_rss, worker_rss = probed.result()
    metrics_bytes = len(httpx.get(f"{server.url}/metrics", timeout=30).content)
    return FloodResult(probes_ms, statuses, server_rss, worker_rss, metrics_bytes)


def probe_started(pid: int) -> str:
    """The file the prober of server ``pid`` creates when it starts timing."""
    return os.path.join(tempfile.gettempdir(), f"load-prober-{pid}")


def probe(url: str, pid: int, duration_s: float) -> tuple[dict[str, list[float]], float, float]:
    """For ``duration_s`` s: ``GET /livez`` and ``GET /readyz`` every ``PROBE_INTERVAL_S``,
    timed (ms); the largest RSS (MiB) of process ``pid`` and of any of its children."""
    probes_ms: dict[str, list[float]] = {"/livez": [], "/readyz": []}
    server_rss = worker_rss = 0.0
    with httpx.Client(base_url=url, timeout=30) as prober:
        prober.get("/livez")
        Path(probe_started(pid)).touch()
        deadline = time.perf_counter() + duration_s
        while time.perf_counter() < deadline:
            for path, times in probes_ms.items():
                start = time.perf_counter()
                prober.get(path)
                times.append((time.perf_counter() - start) * 1e3)
            server_rss = max(server_rss, rss_mib(pid))
            worker_rss = max([worker_rss, *(rss_mib(child) for child in children(pid))])
            time.sleep(PROBE_INTERVAL_S)
    Path(probe_started(pid)).unlink()
    return probes_ms, server_rss, worker_rss


def rows() -> list[Row]:
    """Ten floods, each against a fresh single-worker uvicorn server on loopback, for
    ``LOAD_FLOOD_S`` s (default 10) from ``LOAD_FLOOD_CLIENTS`` clients (default 12, threads
    with httpx in one process on the same machine, each on its own kept-alive connection): fits
    of 4 derivatives (more than ``MAX_CONCURRENT_HEAVY`` = 2 at once), compares of 5 MB time
    histories (decoded, validated and estimated off the event loop), and study requests while
    PostgreSQL accepts connections and never answers (a stalling TCP proxy), each from the
    server's start, with no warm-up: the worker processes for large bodies start with the
    server, at a lower CPU priority, and may still be importing the service (2-6 s) when the
    flood begins. Then issue 25's: uploads of a 63 KB CSV whose header holds 21,000 columns (a
    422 in linear time), frequency responses of the largest answer allowed (16 MB each), the
    issue's 20,000 points x 5 models (a 422 at MAX_ANSWER_POINTS), clients that ask for 16 MB
    and read none of it for 5 s, 200 idle connections per client held 2 s (2,400 against
    MAX_CONNECTIONS=1000), requests whose method is made up, and GETs of a study of a 5 MB time
    history. Meanwhile one prober, in a process of its own as a kubelet is, alternates ``GET
    /livez`` and ``GET /readyz`` every 50 ms on a connection of its own; their latencies are
    timed by the prober (``/readyz`` is a 503 when the store is hung: its latency is what
    counts), which also samples the resident size of the server's process and of its worker
    processes; ``/metrics`` is read after each flood. A 503 with ``Retry-After`` is the floods'
    expected refusal; any other 5xx, or a transport error, is counted as an error. Then the
    timing oracle: another key's study of 20,000 points against a missing id, 300 interleaved
    pairs on one connection, the median of the paired differences with its bootstrap 99 %
    interval."""
    table: list[Row] = []
    time_history_body()  # made once here: in the flood, 12 threads would encode it at once
    for name, (serve, send) in FLOODS.items():
        with serve() as server:
            result = flood(server, send)
        for path, times in result.probes_ms.items():
            p99 = percentile_ms(np.asarray(times) / 1e3, 99)
            table.append(Row(f"{name}: {path} p99 ({len(times)} probes)", p99, "ms",
                             f"< {PROBE_GOAL_MS:g} ms", p99 < PROBE_GOAL_MS))  # fmt: skip
        sent = sum(result.statuses.values())
        refused = result.statuses.get(503, 0)
        errors = sum(n for s, n in result.statuses.items() if not isinstance(s, int) or
                     (s >= 500 and s != 503))  # fmt: skip
        seen = ", ".join(f"{n} x {code}" for code, n in sorted(result.statuses.items(), key=str))
        table += [
            Row(f"{name}: requests answered ({refused} refused with 503; {seen})", sent, ""),
            Row(f"{name}: 5xx other than 503, transport errors", errors, "", "= 0", errors == 0),
            Row(f"{name}: peak RSS, server process", result.server_rss_mib, "MiB",
                f"< {RSS_GOAL_MIB:g} MiB", result.server_rss_mib < RSS_GOAL_MIB),
            Row(f"{name}: peak RSS, largest worker", result.worker_rss_mib, "MiB",
                f"< {RSS_GOAL_MIB:g} MiB", result.worker_rss_mib < RSS_GOAL_MIB),
            Row(f"{name}: /metrics after it", result.metrics_bytes / 1024, "KiB"),
        ]  # fmt: skip
    with tempfile.TemporaryDirectory() as scratch:
        environment = {"API_KEYS": KEYS, "ACCESS_LOG": "false",
                       "DATABASE_URL": f"sqlite:///{scratch}/studies.db"}  # fmt: skip
        with loopback_server(environment=environment, log_level="warning") as server:
            others, missing = owner_timings(server.url, points=ORACLE_POINTS, pairs=ORACLE_PAIRS)
    difference, low, high = median_difference_interval(others, missing)
    table += [
        Row(f"another key's study - missing id ({ORACLE_POINTS:,} points): median difference",
            difference, "ms", "within +-0.1 ms", abs(difference) < 0.1),
        Row("its 99 % bootstrap interval, low", low, "ms"),
        Row("its 99 % bootstrap interval, high", high, "ms"),
    ]  # fmt: skip
    return table

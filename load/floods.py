"""The probes under floods, the 5xx answers of the floods, and the timing of another key's
study: the figures of issue 13, against a real server."""

import json
import os
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from functools import cache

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

Send = Callable[[httpx.Client], httpx.Response]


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


def fits(client: httpx.Client) -> httpx.Response:
    path, body = REQUESTS["fit"]
    return client.post(path, json=body)


def large_bodies(client: httpx.Client) -> httpx.Response:
    headers = {"content-type": "application/json"}
    return client.post("/v1/compare", content=time_history_body(), headers=headers)


def study_requests(client: httpx.Client) -> httpx.Response:
    path, body = REQUESTS["compare"]
    return client.post("/v1/studies", json=body)


@contextmanager
def plain_server() -> Iterator[Server]:
    with loopback_server(environment={"ACCESS_LOG": "false"}, log_level="warning") as server:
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
}


@dataclass
class FloodResult:
    """The probes' latencies (ms) by path, and the floods' answers by status (or error)."""

    probes_ms: dict[str, list[float]]
    statuses: Counter


def flood(server: Server, send: Send) -> FloodResult:
    """From the server's start (its workers may still be starting), ``FLOOD_CLIENTS`` clients
    send ``send`` for ``FLOOD_S`` s while a prober times ``/livez`` and ``/readyz`` on a
    connection of its own."""
    statuses: Counter = Counter()
    lock = threading.Lock()

    def client_loop() -> None:
        with httpx.Client(base_url=server.url, timeout=120) as client:
            while time.perf_counter() < deadline:
                try:
                    status = send(client).status_code
                except httpx.HTTPError as err:
                    status = type(err).__name__
                with lock:
                    statuses[status] += 1

    probes_ms: dict[str, list[float]] = {"/livez": [], "/readyz": []}
    threads = [threading.Thread(target=client_loop) for _ in range(FLOOD_CLIENTS)]
    deadline = time.perf_counter() + FLOOD_S
    with httpx.Client(base_url=server.url, timeout=30) as prober:
        prober.get("/livez")
        for thread in threads:
            thread.start()
        while time.perf_counter() < deadline:
            for path, times in probes_ms.items():
                start = time.perf_counter()
                prober.get(path)
                times.append((time.perf_counter() - start) * 1e3)
            time.sleep(PROBE_INTERVAL_S)
    for thread in threads:
        thread.join()
    return FloodResult(probes_ms, statuses)


def rows() -> list[Row]:
    """Three floods, each against a fresh single-worker uvicorn server on loopback, for
    ``LOAD_FLOOD_S`` s (default 10) from ``LOAD_FLOOD_CLIENTS`` clients (default 12, threads
    with httpx in one process on the same machine, each on its own kept-alive connection): fits
    of 4 derivatives (more than ``MAX_CONCURRENT_HEAVY`` = 2 at once), compares of 5 MB time
    histories (decoded, validated and estimated off the event loop), and study requests while
    PostgreSQL accepts connections and never answers (a stalling TCP proxy), each from the
    server's start, with no warm-up: the worker processes for large bodies start with the
    server, at a lower CPU priority, and may still be importing the service (2-6 s) when the
    flood begins. Meanwhile one prober alternates ``GET
    /livez`` and ``GET /readyz`` every 50 ms on a connection of its own; their latencies are
    timed by the prober (``/readyz`` is a 503 when the store is hung: its latency is what
    counts). A 503 with ``Retry-After`` is the floods' expected refusal; any other 5xx, or a
    transport error, is counted as an error. Then the timing oracle: another key's study of
    20,000 points against a missing id, 300 interleaved pairs on one connection, the median of
    the paired differences with its bootstrap 99 % interval."""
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
        table += [
            Row(f"{name}: requests answered ({refused} refused with 503)", sent, ""),
            Row(f"{name}: 5xx other than 503, transport errors", errors, "", "= 0", errors == 0),
        ]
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

"""Drive the mix of :mod:`load.mix` from concurrent clients against a multi-worker server."""

import asyncio
import os
import random
import tempfile
import time
from collections import defaultdict
from dataclasses import dataclass, field

import httpx
from prometheus_client.parser import text_string_to_metric_families

from harness.report import Row
from harness.server import loopback_server
from harness.timing import percentile_ms
from load.mix import MIX, REQUESTS

WORKERS = int(os.environ.get("LOAD_WORKERS", "2"))
CLIENTS = int(os.environ.get("LOAD_CLIENTS", "8"))
DURATION_S = float(os.environ.get("LOAD_DURATION_S", "20"))
WARMUP_ROUNDS = 2  # of every kind, from every client, before the clock starts
TIMEOUT_S = 60.0


@dataclass
class Tally:
    """What the clients saw: latencies per kind (s), errors, fit statuses, requests sent."""

    latencies: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    errors: list[str] = field(default_factory=list)
    fit_statuses: dict[str, int] = field(default_factory=lambda: defaultdict(int))
    sent: dict[str, int] = field(default_factory=lambda: defaultdict(int))


TITLE = "Load: frequency response, compare and fit from concurrent clients"


def rows() -> list[Row]:
    """A uvicorn server (``app.main:app``, ``LOAD_WORKERS`` worker processes, default 2) on
    loopback; ``LOAD_CLIENTS`` concurrent clients (default 8; asyncio and httpx, in one
    process on the same machine), each on its own keep-alive connection, send requests one
    after another for ``LOAD_DURATION_S`` seconds (default 20), each request's kind drawn at
    random: 60 % ``POST /v1/frequency-response`` (the Navion's steady and unsteady models, 200
    frequencies), 30 % ``POST /v1/compare`` and 10 % ``POST /v1/fit`` (4 free derivatives),
    both on a measurement of 4 channels x 100 frequencies. After a warm-up, latency is timed
    per request by the client. Any answer other than a 200 is an error. At the end the
    server's own request counts (``/metrics``, aggregated over the workers in Prometheus'
    multiprocess mode) must equal what the clients sent."""
    with tempfile.TemporaryDirectory() as metrics_dir:
        environment = {"PROMETHEUS_MULTIPROC_DIR": metrics_dir}
        with loopback_server(
            workers=WORKERS, environment=environment, log_level="warning"
        ) as server:
            tally, elapsed_s = asyncio.run(_drive(server.url))
            counted = _counted_by_server(server.url)
    return _figures(tally, elapsed_s, counted)


async def _drive(base_url: str) -> tuple[Tally, float]:
    tally = Tally()
    async with asyncio.TaskGroup() as group:
        for client in range(CLIENTS):
            group.create_task(_warm_up(base_url, client, tally))
    tally.latencies.clear()
    start = time.perf_counter()
    deadline = start + DURATION_S
    async with asyncio.TaskGroup() as group:
        for client in range(CLIENTS):
            group.create_task(_client(base_url, random.Random(client), deadline, tally))
    return tally, time.perf_counter() - start


async def _warm_up(base_url: str, client: int, tally: Tally) -> None:
    async with httpx.AsyncClient(base_url=base_url, timeout=TIMEOUT_S) as session:
        for _ in range(WARMUP_ROUNDS):
            for kind in REQUESTS:
                await _send(session, kind, tally)


async def _client(base_url: str, draw: random.Random, deadline: float, tally: Tally) -> None:
    kinds, weights = list(MIX), list(MIX.values())
    async with httpx.AsyncClient(base_url=base_url, timeout=TIMEOUT_S) as session:
        while time.perf_counter() < deadline:
            await _send(session, draw.choices(kinds, weights)[0], tally)


async def _send(session: httpx.AsyncClient, kind: str, tally: Tally) -> None:
    path, body = REQUESTS[kind]
    tally.sent[kind] += 1
    start = time.perf_counter()
    try:
        response = await session.post(path, json=body)
    except httpx.HTTPError as err:
        tally.errors.append(f"{kind}: {type(err).__name__}: {err}")
        return
    seconds = time.perf_counter() - start
    if response.status_code != 200:
        tally.errors.append(f"{kind}: {response.status_code} {response.text[:200]}")
        return
    tally.latencies[kind].append(seconds)
    if kind == "fit":
        tally.fit_statuses[response.json()["status"]] += 1


def _counted_by_server(base_url: str) -> int:
    """POSTs to the mix's routes that the server's metrics counted, over all workers."""
    text = httpx.get(f"{base_url}/metrics", timeout=TIMEOUT_S).text
    paths = {path for path, _ in REQUESTS.values()}
    return int(
        sum(
            sample.value
            for family in text_string_to_metric_families(text)
            if family.name == "http_requests"
            for sample in family.samples
            if sample.name == "http_requests_total"
            and sample.labels["method"] == "POST"
            and sample.labels["route"] in paths
        )
    )


def _figures(tally: Tally, elapsed_s: float, counted: int) -> list[Row]:
    completed = sum(len(times) for times in tally.latencies.values())
    sent = sum(tally.sent.values())
    table = [
        Row(f"throughput, all kinds ({completed} requests in {elapsed_s:.1f} s)",
            completed / elapsed_s, "req/s"),
        Row("errors (answers other than 200, transport errors)", len(tally.errors), "",
            "= 0", not tally.errors),
        Row("requests the server's /metrics missed (sent - counted, all workers)",
            sent - counted, "", "= 0", sent == counted),
    ]  # fmt: skip
    for kind in REQUESTS:
        times = tally.latencies[kind]
        p50, p99 = (percentile_ms(times, q) if times else float("nan") for q in (50, 99))
        table += [
            Row(f"{kind}: throughput ({len(times)} requests)", len(times) / elapsed_s, "req/s"),
            Row(f"{kind}: p50", p50, "ms"),
            Row(f"{kind}: p99", p99, "ms"),
        ]
    stopped = sum(n for status, n in tally.fit_statuses.items() if status != "converged")
    table.append(Row("fits that did not converge (status other than converged)", stopped, ""))
    for message in tally.errors[:5]:
        print("error:", message)
    return table

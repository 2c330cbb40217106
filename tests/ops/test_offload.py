"""Large request bodies are decoded, validated and answered by worker processes
(:mod:`app.api.workers`): in process, the same answer as this process gives, within the
workers' time limit, with their identifications in this process's metrics, and a worker that
dies replaced; through a real server, the workers' start with it, at a lower priority,
``/readyz`` waiting for them, a worker killed while idle replaced before a request meets it,
and the probes' latency under a flood of large time histories."""

import json
import multiprocessing
import os
import signal
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.api import workers
from app.config import get_settings
from app.main import app
from harness.server import loopback_server

JSON = {"content-type": "application/json"}
A_START_S = 15
"""More than a worker takes to start, s (2-6 s on two busy cores): the bound of the
``Retry-After`` of a 503 of a worker that was replaced."""


@pytest.fixture
def settings_from(monkeypatch):
    """Set environment variables and read the settings again (the workers follow them)."""

    def configure(**variables: str) -> None:
        for name, value in variables.items():
            monkeypatch.setenv(name, value)
        get_settings.cache_clear()

    yield configure
    monkeypatch.undo()
    get_settings.cache_clear()
    workers.stop_pool()


@pytest.fixture
def answered_by_workers(monkeypatch) -> list[workers.Job]:
    """The jobs that the workers answer."""
    jobs: list[workers.Job] = []
    answer = workers.answer

    def recorded(job: workers.Job, time_limit_s: float) -> workers.Reply:
        jobs.append(job)
        return answer(job, time_limit_s)

    monkeypatch.setattr(workers, "answer", recorded)
    return jobs


def test_a_worker_answers_a_large_body_as_this_process_does(settings_from, answered_by_workers):
    fit = json.loads(time_history_body(20_000)) | {"free": ["Cl_p", "Cn_r"]}
    invalid = json.loads(time_history_body(20_000))
    invalid["measurement"]["records"][0]["p"][5] = "fast"
    client = TestClient(app)
    settings_from(OFFLOAD_BODY_BYTES=str(64 * 1024 * 1024))  # answered here
    here = [client.post("/v1/fit", json=fit), client.post("/v1/compare", json=invalid)]
    assert answered_by_workers == []
    settings_from(OFFLOAD_BODY_BYTES="65536")  # answered by a worker
    there = [client.post("/v1/fit", json=fit), client.post("/v1/compare", json=invalid)]

    assert len(answered_by_workers) == 2
    assert [r.status_code for r in there] == [200, 422]
    assert there[0].json()["estimates"] == here[0].json()["estimates"]
    assert there[1].json() == here[1].json()  # the 422 names the same field, rendered there
    assert "X-Request-ID" in there[1].headers  # this process's middleware applied to it


def test_a_large_answer_to_a_small_request_is_built_by_a_worker(settings_from, answered_by_workers):
    """OFFLOAD_ANSWER_POINTS: 2,000 frequencies x 1 model x 10 pairs = 20,000 points (1.6 MB
    of JSON from a 150-byte body) go to a worker; the answer is the one this process gives."""
    body = {"aircraft": {"preset": "t37"}, "models": {"steady": {"effects": []}},
            "frequency": {"start": 0.01, "stop": 100.0, "points": 2_000}}  # fmt: skip
    client = TestClient(app)
    settings_from(OFFLOAD_ANSWER_POINTS="20001")
    here = client.post("/v1/frequency-response", json=body)
    assert answered_by_workers == []
    settings_from(OFFLOAD_ANSWER_POINTS="20000")
    there = client.post("/v1/frequency-response", json=body)

    assert len(answered_by_workers) == 1
    assert len(answered_by_workers[0].body) < 200
    assert there.status_code == here.status_code == 200
    assert there.json() == here.json()


def test_a_large_study_is_read_and_rendered_by_a_worker(settings_from, answered_by_workers):
    """A study whose stored measurement reaches OFFLOAD_BODY_BYTES: its GET and its export
    (bodiless requests) are answered by a worker, as this process answers them."""
    client = TestClient(app)
    settings_from(OFFLOAD_BODY_BYTES=str(64 * 1024 * 1024))
    created = client.post("/v1/studies", content=time_history_body(20_000), headers=JSON)
    assert created.status_code == 201, created.text
    url = f"/v1/studies/{created.json()['id']}"
    here = [client.get(url), client.get(f"{url}/export")]
    assert answered_by_workers == []
    settings_from(OFFLOAD_BODY_BYTES="65536")
    there = [client.get(url), client.get(f"{url}/export")]

    assert [job.scope["path"] for job in answered_by_workers] == [url, f"{url}/export"]
    assert [r.status_code for r in there] == [200, 200]
    assert [r.json() for r in there] == [r.json() for r in here]
    assert client.get("/v1/studies/" + "0" * 32).status_code == 404  # found out in process


def test_a_worker_past_its_time_limit_is_replaced_and_its_request_is_a_503(settings_from):
    settings_from(OFFLOAD_BODY_BYTES="65536", WORKER_TIME_LIMIT_S="0.3", MAX_CONCURRENT_HEAVY="1")
    client = TestClient(app)
    quick, slow = time_history_body(3_000), time_history_body(300_000)  # about 0.03 s, 0.6 s
    assert client.post("/v1/compare", content=quick, headers=JSON).status_code == 200

    start = time.perf_counter()
    stopped = client.post("/v1/compare", content=slow, headers=JSON)
    took = time.perf_counter() - start

    assert stopped.status_code == 503
    assert "WORKER_TIME_LIMIT_S=0.3 s and was killed" in stopped.json()["detail"]
    assert 1 <= int(stopped.headers["Retry-After"]) <= A_START_S  # the replacement's start
    assert took < 1.5
    assert client.post("/v1/compare", content=quick, headers=JSON).status_code == 200


def test_the_identifications_of_a_worker_are_in_this_process_metrics(settings_from):
    settings_from(OFFLOAD_BODY_BYTES="65536")
    client = TestClient(app)
    fit = json.loads(time_history_body(20_000)) | {"free": ["Cl_p"]}

    def fits_counted() -> float:
        for line in client.get("/metrics").text.splitlines():
            if line.startswith('identification_duration_seconds_count{kind="fit"}'):
                return float(line.split()[-1])
        return 0.0

    before = fits_counted()
    assert client.post("/v1/fit", json=fit).status_code == 200
    assert fits_counted() == before + 1


def time_history_body(samples: int = 100_000) -> bytes:
    rng = np.random.default_rng(0)
    u = rng.normal(size=samples)
    y = np.convolve(u, np.exp(-np.arange(50) / 10.0))[:samples] + 0.1 * rng.normal(size=samples)
    record = {"t": (np.arange(samples) * 0.01).tolist(), "delta_a": u.tolist(), "p": y.tolist()}
    body = {"model": {}, "measurement": {"kind": "time_history", "records": [record]}}
    return json.dumps(body).encode()


def test_livez_stays_responsive_under_a_flood_of_large_time_histories(tmp_path):
    body = time_history_body()  # 5 MB: decoding, validation and estimation about 0.2 s
    post = {"content": body, "headers": {"content-type": "application/json"}, "timeout": 120}
    latencies_ms: list[float] = []
    with loopback_server(environment={"ACCESS_LOG": "false"}, log=tmp_path / "log") as server:
        probes = httpx.Client(base_url=server.url, timeout=30)
        probes.get("/livez")
        with ThreadPoolExecutor(12) as pool:
            flood = [pool.submit(httpx.post, f"{server.url}/v1/compare", **post) for _ in range(24)]
            while not all(f.done() for f in flood):
                start = time.perf_counter()
                assert probes.get("/livez").status_code == 200
                latencies_ms.append((time.perf_counter() - start) * 1e3)
                time.sleep(0.05)
        statuses = {f.result().status_code for f in flood}

    median, p99 = np.percentile(latencies_ms, [50, 99])
    print(f"/livez under the flood: median {median:.1f} ms, p99 {p99:.1f} ms")
    assert statuses <= {200, 503}
    assert p99 < 100.0, latencies_ms  # the goal; on a thread of the server: 150 ms


def spawned_workers(pid: int) -> list[int]:
    """The worker processes (``multiprocessing`` spawns, not its resource tracker) that the
    process ``pid`` started, from any of its threads (Linux ``/proc``)."""
    children = []
    for listing in Path(f"/proc/{pid}/task").glob("*/children"):
        children += [int(child) for child in listing.read_text().split()]
    return [child for child in children
            if b"spawn_main" in Path(f"/proc/{child}/cmdline").read_bytes()]  # fmt: skip


def test_the_workers_start_with_the_server_at_a_lower_priority(tmp_path):
    """Before any request: their start (2-6 s of two interpreters importing the service) is not
    the first large body's, and it yields the CPU to the server's process."""
    expected = get_settings().max_concurrent_heavy
    with loopback_server(environment={"ACCESS_LOG": "false"}, log=tmp_path / "log") as server:
        deadline = time.monotonic() + workers.STARTUP_TIMEOUT_S
        while len(found := spawned_workers(server.process.pid)) < expected:
            assert time.monotonic() < deadline, found
            time.sleep(0.1)
        server_priority = os.getpriority(os.PRIO_PROCESS, server.process.pid)
        deadline = time.monotonic() + workers.STARTUP_TIMEOUT_S
        while not all(os.getpriority(os.PRIO_PROCESS, pid) == server_priority
                      + workers.WORKER_NICENESS for pid in found):  # fmt: skip
            assert time.monotonic() < deadline, [os.getpriority(os.PRIO_PROCESS, p) for p in found]
            time.sleep(0.1)


def test_a_worker_that_dies_is_replaced_and_its_request_is_a_503(settings_from):
    settings_from(OFFLOAD_BODY_BYTES="65536", MAX_CONCURRENT_HEAVY="1")
    client = TestClient(app)
    quick, slow = time_history_body(3_000), time_history_body(300_000)
    assert client.post("/v1/compare", content=quick, headers=JSON).status_code == 200
    (worker,) = multiprocessing.active_children()

    with ThreadPoolExecutor(1) as pool:
        answer = pool.submit(client.post, "/v1/compare", content=slow, headers=JSON)
        time.sleep(0.2)  # the worker is decoding the body
        os.kill(worker.pid, signal.SIGKILL)
        died = answer.result(timeout=30)

    assert died.status_code == 503
    assert "died (killed by SIGKILL) before it answered" in died.json()["detail"]
    assert "smaller" not in died.json()["detail"]
    assert 1 <= int(died.headers["Retry-After"]) <= A_START_S
    assert client.post("/v1/compare", content=quick, headers=JSON).status_code == 200


def test_a_worker_that_ended_before_it_was_handed_a_request_is_replaced_first(settings_from):
    """No watcher or probe saw the death (killed, then handed the request at once): the
    request waits for the replacement and is answered."""
    settings_from(OFFLOAD_BODY_BYTES="65536", MAX_CONCURRENT_HEAVY="1")
    client = TestClient(app)
    quick = time_history_body(3_000)
    assert client.post("/v1/compare", content=quick, headers=JSON).status_code == 200
    (worker,) = multiprocessing.active_children()
    pool = workers.pool()
    with pool._workers[0].lock:  # the watcher cannot take it meanwhile
        os.kill(worker.pid, signal.SIGKILL)
        worker.join()
    answered = client.post("/v1/compare", content=quick, headers=JSON)

    assert answered.status_code == 200, answered.text
    assert worker.pid not in [child.pid for child in multiprocessing.active_children()]


def wait_until_ready(probes: httpx.Client, within_s: float) -> list[httpx.Response]:
    """The 503s ``/readyz`` answers (every 0.05 s) before its first 200, within ``within_s``."""
    deadline = time.monotonic() + within_s
    starting = []
    while (ready := probes.get("/readyz")).status_code != 200:
        starting.append(ready)
        assert time.monotonic() < deadline, ready.text
        time.sleep(0.05)
    assert ready.json() == {"status": "ready", "checks": {"store": "ok", "workers": "ok"}}
    return starting


def test_readyz_is_a_503_until_the_workers_are_ready_then_a_large_body_is_prompt(tmp_path):
    """The first probe, some 0.1 s after the server's start, finds the workers importing the
    service (2-6 s); from the first 200, a 1 MB time history is answered within 1.5 s (the
    issue's acceptance; it took 4-10.7 s when the probe did not wait for them)."""
    body = time_history_body(20_000)
    expected = get_settings().max_concurrent_heavy
    with loopback_server(environment={"ACCESS_LOG": "false"}, log=tmp_path / "log") as server:
        probes = httpx.Client(base_url=server.url, timeout=10)
        starting = wait_until_ready(probes, workers.STARTUP_TIMEOUT_S)
        start = time.perf_counter()
        answer = httpx.post(f"{server.url}/v1/compare", content=body, headers=JSON, timeout=30)
        took = time.perf_counter() - start
        assert len(spawned_workers(server.process.pid)) == expected

    print(f"{len(starting)} probes 503 while the workers started; then {len(body)} bytes "
          f"answered in {took:.2f} s")  # fmt: skip
    assert starting, "ready before its workers could have started"
    assert {r.status_code for r in starting} == {503}
    checks = starting[0].json()["checks"]
    assert checks["store"] == "ok"
    assert checks["workers"].startswith("starting: ")
    assert f"of {expected} worker processes ready" in checks["workers"]
    assert answer.status_code == 200 and took < 1.5, took


def test_workers_killed_while_idle_are_replaced_before_a_request_meets_them(tmp_path):
    """Every worker killed while idle: the watcher replaces them at once, ``/readyz`` says why
    it is a 503 until the replacements are ready, and the next large body is answered."""
    quick = time_history_body(3_000)
    with loopback_server(environment={"ACCESS_LOG": "false"}, log=tmp_path / "log") as server:
        probes = httpx.Client(base_url=server.url, timeout=10)
        wait_until_ready(probes, workers.STARTUP_TIMEOUT_S)
        killed = spawned_workers(server.process.pid)
        for pid in killed:
            os.kill(pid, signal.SIGKILL)
        time.sleep(0.2)  # the watcher wakes as a worker's process ends
        replacing = probes.get("/readyz")
        wait_until_ready(probes, workers.STARTUP_TIMEOUT_S)
        replacements = spawned_workers(server.process.pid)
        answered = httpx.post(f"{server.url}/v1/compare", content=quick, headers=JSON)

    assert replacing.status_code == 503
    assert "killed by SIGKILL) while idle" in replacing.json()["checks"]["workers"]
    assert answered.status_code == 200, answered.text
    assert len(replacements) == len(killed) and not set(replacements) & set(killed)

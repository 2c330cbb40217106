"""Large request bodies are decoded, validated and answered off the event loop
(:mod:`app.api.offload`): in process, where their validation runs; through a real server, the
probes' latency under a flood of large time histories."""

import json
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import httpx
import numpy as np
from fastapi import APIRouter, FastAPI
from fastapi.testclient import TestClient
from pydantic import BaseModel, field_validator

from app.api.strict_json import StrictJSONRoute
from app.config import get_settings
from bench.server import loopback_server

validated_on: list[int] = []


class Payload(BaseModel):
    values: list[float]

    @field_validator("values")
    @classmethod
    def _where(cls, values: list[float]) -> list[float]:
        validated_on.append(threading.get_ident())
        return values


def recording_app() -> tuple[FastAPI, list[int]]:
    """An app with one StrictJSONRoute; a middleware records the event loop's thread."""
    loop_threads: list[int] = []
    app = FastAPI()
    router = APIRouter(route_class=StrictJSONRoute)

    @router.post("/payload")
    async def payload(body: Payload) -> dict:
        return {"count": len(body.values)}

    app.include_router(router)

    @app.middleware("http")
    async def record(request, call_next):
        loop_threads.append(threading.get_ident())
        return await call_next(request)

    return app, loop_threads


def test_a_large_body_is_validated_off_the_event_loop_and_a_small_one_on_it():
    app, loop_threads = recording_app()
    client = TestClient(app)
    large = {"values": [0.5] * (get_settings().offload_body_bytes // 4)}
    validated_on.clear()

    small_answer = client.post("/payload", json={"values": [1.0, 2.0]})
    large_answer = client.post("/payload", json=large)

    assert small_answer.json() == {"count": 2}
    assert large_answer.json() == {"count": len(large["values"])}
    assert validated_on[0] == loop_threads[0]  # small: on the loop, no thread hop
    assert validated_on[1] != loop_threads[1]  # large: on a worker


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
    assert median < 75.0, latencies_ms  # on the event loop: about 100 ms
    assert max(latencies_ms) < 1500.0

"""Request ids, JSON access logs, Prometheus metrics and the probes, through the ASGI app."""

import io
import json
import logging
import re
import time
from collections.abc import Iterator

import pytest
from fastapi import FastAPI, Response
from fastapi.testclient import TestClient
from prometheus_client import REGISTRY

from app.api import workers
from app.api.observability import (
    ACCESS_LOGGER,
    ERROR_LOGGER,
    JSONFormatter,
    RequestObservation,
    UnhandledErrors,
)
from app.config import get_settings
from app.main import app, create_app
from app.schemas.fit import EXAMPLE_REQUESTS as FIT_EXAMPLES

client = TestClient(app)


@pytest.fixture
def access_lines() -> Iterator[io.StringIO]:
    """The JSON access lines written while the test runs."""
    stream = io.StringIO()
    handler = logging.StreamHandler(stream)
    handler.setFormatter(JSONFormatter())
    logger = logging.getLogger(ACCESS_LOGGER)
    logger.addHandler(handler)
    yield stream
    logger.removeHandler(handler)


def sample(name: str, **labels: str) -> float:
    """A metric's current value in this process (0 when the series does not exist yet)."""
    return REGISTRY.get_sample_value(name, labels) or 0.0


def test_a_client_request_id_is_echoed_and_logged(access_lines):
    response = client.get("/health", headers={"X-Request-ID": "trace-42.a:b"})

    assert response.headers["x-request-id"] == "trace-42.a:b"
    [line] = access_lines.getvalue().splitlines()
    entry = json.loads(line)
    assert entry["request_id"] == "trace-42.a:b"
    assert entry["method"] == "GET" and entry["route"] == "/health" and entry["status"] == 200
    assert 0 < entry["duration_ms"] < 10_000


@pytest.mark.parametrize("given", [None, "x" * 129, "bad id", "inject\\nline"])
def test_a_missing_or_unsafe_request_id_is_replaced_by_a_generated_one(given):
    headers = {} if given is None else {"X-Request-ID": given}

    request_id = client.get("/health", headers=headers).headers["x-request-id"]

    assert re.fullmatch(r"[0-9a-f]{32}", request_id)


def test_the_log_line_names_the_route_template_and_the_status(access_lines):
    client.get("/v1/presets/navion")
    client.get("/v1/presets/nonesuch")

    entries = [json.loads(line) for line in access_lines.getvalue().splitlines()]
    assert [(e["route"], e["path"], e["status"]) for e in entries] == [
        ("/v1/presets/{name}", "/v1/presets/navion", 200),
        ("/v1/presets/{name}", "/v1/presets/nonesuch", 404),
    ]
    assert entries[0]["request_id"] != entries[1]["request_id"]
    assert {"time", "level", "logger", "message"} <= set(entries[0])


def test_requests_are_counted_and_timed_per_route_template():
    labels = {"method": "GET", "route": "/v1/presets/{name}"}
    count = sample("http_requests_total", **labels, status="200")
    timed = sample("http_request_duration_seconds_count", **labels)

    client.get("/v1/presets/navion")
    client.get("/v1/presets/navion", params={"units": "si"})

    assert sample("http_requests_total", **labels, status="200") == count + 2
    assert sample("http_request_duration_seconds_count", **labels) == timed + 2


def test_unknown_paths_share_one_series():
    before = sample("http_requests_total", method="GET", route="unmatched", status="404")

    for path in ("/a", "/b/c", "/v1/nothing-here"):
        assert client.get(path).status_code == 404

    after = sample("http_requests_total", method="GET", route="unmatched", status="404")
    assert after == before + 3


def test_a_fit_records_its_duration():
    before = sample("identification_duration_seconds_count", kind="fit")

    assert client.post("/v1/fit", json=FIT_EXAMPLES["fit"]["value"]).status_code == 200

    assert sample("identification_duration_seconds_count", kind="fit") == before + 1
    assert sample("identification_duration_seconds_sum", kind="fit") > 0


def test_metrics_are_served_in_prometheus_text_format():
    client.get("/health")

    response = client.get("/metrics")

    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/plain; version=0.0.4")
    assert 'http_requests_total{method="GET",route="/health",status="200"}' in response.text
    assert "# TYPE http_request_duration_seconds histogram" in response.text


def test_liveness_is_alive_while_the_request_threads_progress():
    response = client.get("/livez")  # the wedged process: tests/ops/test_liveness.py

    assert response.status_code == 200
    assert response.json() == {"status": "alive", "detail": None}


def test_readiness_is_200_when_the_store_answers(tmp_path, monkeypatch):
    monkeypatch.setenv("DATABASE_URL", f"sqlite:///{tmp_path}/ready.db")
    get_settings.cache_clear()
    try:
        with TestClient(create_app()) as client:
            response = ready(client)
    finally:
        get_settings.cache_clear()
        workers.stop_pool()

    assert response.status_code == 200
    assert response.json() == {"status": "ready", "checks": {"store": "ok", "workers": "ok"}}


def ready(client: TestClient) -> Response:
    """The first ``/readyz`` 200, once the workers have started (some 2-6 s)."""
    deadline = time.monotonic() + workers.STARTUP_TIMEOUT_S
    while (response := client.get("/readyz")).status_code != 200:
        assert response.json()["checks"]["workers"] != "ok", response.text
        assert time.monotonic() < deadline, response.text
        time.sleep(0.05)
    return response


def test_readiness_is_503_when_the_store_is_unreachable(monkeypatch):
    # nothing listens on port 1: the connection is refused at once
    monkeypatch.setenv("DATABASE_URL", "postgresql+psycopg://user:secret@127.0.0.1:1/studies")
    get_settings.cache_clear()
    try:
        response = TestClient(create_app()).get("/readyz")
    finally:
        get_settings.cache_clear()
        workers.stop_pool()

    assert response.status_code == 503
    body = response.json()
    assert body["status"] == "unavailable"
    assert body["checks"]["store"].startswith("unreachable")
    assert "secret" not in response.text


@pytest.mark.parametrize("damage", ["overwrite", "delete"])
def test_readiness_is_503_when_the_sqlite_file_is_damaged_after_start(
    monkeypatch, tmp_path, damage
):
    folder = tmp_path / "store"
    folder.mkdir()
    monkeypatch.setenv("DATABASE_URL", f"sqlite:///{folder}/ready.db")
    get_settings.cache_clear()
    try:
        with TestClient(create_app()) as client:
            assert ready(client).status_code == 200
            for path in folder.iterdir():
                if damage == "overwrite":
                    path.write_bytes(b"not a database" * 512)
                else:
                    path.unlink()
            response = client.get("/readyz")
    finally:
        get_settings.cache_clear()
        workers.stop_pool()

    assert response.status_code == 503
    assert response.json()["checks"]["store"].startswith("unreachable")


def test_an_unhandled_error_is_a_json_500_and_a_json_log_line_with_the_request_id():
    app = FastAPI()

    @app.get("/boom")
    def boom() -> None:
        raise RuntimeError("a bug")

    app.add_middleware(UnhandledErrors)  # as app.main adds them
    app.add_middleware(RequestObservation)

    stream = io.StringIO()
    handler = logging.StreamHandler(stream)
    handler.setFormatter(JSONFormatter())
    errors = logging.getLogger(ERROR_LOGGER)
    errors.addHandler(handler)
    try:
        response = TestClient(app, raise_server_exceptions=False).get(
            "/boom", headers={"X-Request-ID": "trace-42"}
        )
    finally:
        errors.removeHandler(handler)

    assert response.status_code == 500
    assert response.json() == {"detail": "internal error; request id trace-42"}
    assert response.headers["x-request-id"] == "trace-42"
    (line,) = [json.loads(text) for text in stream.getvalue().splitlines()]
    assert line["request_id"] == "trace-42" and "RuntimeError: a bug" in line["exception"]


def test_an_unhandled_error_is_a_500_with_the_cors_headers(monkeypatch):
    """The 500 passes through the CORS middleware as every other answer does, without the
    traceback."""
    origin = "https://dash.example.com"
    monkeypatch.setenv("CORS_ORIGINS", f'["{origin}"]')
    get_settings.cache_clear()
    try:
        app = create_app()
    finally:
        get_settings.cache_clear()

    @app.get("/boom")
    def boom() -> None:
        raise RuntimeError("a bug")

    client = TestClient(app, raise_server_exceptions=False)
    answered = client.get("/health", headers={"Origin": origin})
    failed = client.get("/boom", headers={"Origin": origin, "X-Request-ID": "trace-43"})

    assert answered.headers["access-control-allow-origin"] == origin
    assert failed.status_code == 500
    assert failed.headers["access-control-allow-origin"] == origin
    assert (
        failed.headers["access-control-expose-headers"]
        == answered.headers["access-control-expose-headers"]
    )
    assert failed.json() == {"detail": "internal error; request id trace-43"}
    assert failed.headers["x-request-id"] == "trace-43"


def test_made_up_methods_share_one_series():
    labels = {"route": "/health", "status": "405"}
    before = sample("http_requests_total", method="other", **labels)

    for method in ("M000001", "BREW", "PROPFIND"):
        assert client.request(method, "/health").status_code == 405

    assert sample("http_requests_total", method="other", **labels) == before + 3
    assert sample("http_requests_total", method="BREW", **labels) == 0

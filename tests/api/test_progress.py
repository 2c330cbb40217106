"""A diagnosis answered as a stream of progress events (``Accept: application/x-ndjson``): each
stage as it starts, then the answer or the error; a client that closes the stream cancels the
work, which frees its slot and stores nothing."""

import json
import socket
import threading
import time
from typing import Any

import httpx
import pytest
import uvicorn
from fastapi import FastAPI, Request

from app.api import progress
from app.identification.errors import MeasurementError
from tests.api.test_studies import FREE, create, iterate

STREAMED = {"Accept": progress.NDJSON}


def events(response: httpx.Response) -> list[dict[str, Any]]:
    assert response.status_code == 200, response.text
    assert response.headers["content-type"].startswith(progress.NDJSON)
    return [json.loads(line) for line in response.text.splitlines()]


def test_a_streamed_diagnosis_tells_each_stage_then_answers_what_it_stored(client, store):
    study_id = create(client)["id"]
    iterate(client, study_id, free=FREE)

    answer = client.post(f"/v1/studies/{study_id}/diagnose", json={}, headers=STREAMED)

    *stages, last = events(answer)
    assert {e["event"] for e in stages} == {"progress"} and last["event"] == "result"
    total = stages[0]["total"]
    assert [e["done"] for e in stages] == list(range(total))  # one event per stage, in order
    assert {e["total"] for e in stages} == {total}
    ranked = {c["effect"] for c in last["body"]["diagnosis"]["ranking"]}
    assert {e["stage"].removeprefix("trying ") for e in stages[1:]} == ranked
    assert last["status"] == 200
    stored = client.get(f"/v1/studies/{study_id}").json()["iterations"][-1]
    assert last["body"]["diagnosis"] == stored["diagnosis"] is not None


def test_an_error_once_the_stream_has_started_is_its_last_event(client, store, monkeypatch):
    study_id = create(client)["id"]

    def failing(request, told):
        told("fitting", 0, 2)
        raise MeasurementError("the record is flat", field="measurement.records.0")

    monkeypatch.setattr("app.api.routes.studies.diagnose", failing)
    answer = client.post(f"/v1/studies/{study_id}/diagnose", json={}, headers=STREAMED)

    first, last = events(answer)
    assert first == {"event": "progress", "stage": "fitting", "done": 0, "total": 2}
    assert last["event"] == "error" and last["status"] == 422
    assert last["body"]["detail"][0]["loc"] == ["body", "measurement", "records", 0]
    assert client.get(f"/v1/studies/{study_id}").json()["iterations"][0]["diagnosis"] is None


def test_errors_before_the_work_starts_are_plain_http_errors(client, store):
    study_id = create(client)["id"]
    unknown = {"effects": ["warp_drive"]}
    answer = client.post(f"/v1/studies/{study_id}/diagnose", json=unknown, headers=STREAMED)
    assert answer.status_code == 422 and answer.json()["detail"][0]["loc"] == ["body", "effects", 0]


class SlowWork:
    """Work of ``stages`` stages of ``stage_s`` each, which records how far it got."""

    def __init__(self, stages: int = 1000, stage_s: float = 0.01) -> None:
        self.stages, self.stage_s = stages, stage_s
        self.reached = 0
        self.cancelled = False
        self.released = threading.Event()

    def __call__(self, told: progress.Progress) -> dict[str, int]:
        try:
            for done in range(self.stages):
                told(f"stage {done}", done, self.stages)
                self.reached = done
                time.sleep(self.stage_s)
        except progress.CancelledError:
            self.cancelled = True
            raise
        return {"reached": self.reached}


@pytest.fixture
def slow_server():
    """A one-route app streaming a :class:`SlowWork`, served by uvicorn on loopback."""
    work = SlowWork()
    app = FastAPI()

    @app.post("/work")
    def route(request: Request) -> Any:
        return progress.stream(request, work, work.released.set)

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    while not server.started:
        time.sleep(0.01)
    yield f"http://127.0.0.1:{port}/work", work
    server.should_exit = True
    thread.join(5)


def test_closing_the_stream_stops_the_work_and_frees_its_slot(slow_server):
    url, work = slow_server
    with httpx.stream("POST", url, headers=STREAMED, timeout=5) as answer:
        lines = answer.iter_lines()
        seen = [json.loads(next(lines)) for _ in range(3)]
    closed = time.perf_counter()

    assert work.released.wait(2.0), "the work's slot was not released after the client left"
    stopped_after_s = time.perf_counter() - closed
    assert work.cancelled
    assert [e["done"] for e in seen] == [0, 1, 2]
    # 1000 stages of 10 ms: finished, it would have taken 10 s.
    assert work.reached < 300 and stopped_after_s < 2.0


def test_a_stream_read_to_its_end_is_not_cancelled(slow_server):
    url, work = slow_server
    work.stages = 5
    with httpx.stream("POST", url, headers=STREAMED, timeout=5) as answer:
        read = [json.loads(line) for line in answer.iter_lines()]

    assert work.released.wait(2.0) and not work.cancelled
    assert read[-1] == {"event": "result", "status": 200, "body": {"reached": 4}}
    assert [e["done"] for e in read[:-1]] == list(range(5))

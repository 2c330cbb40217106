"""The request limits through the ASGI app: the body size (declared or streamed), the compute
budgets of frequency responses and fits, the fit time limit, and the 503 of a saturated server.
"""

import contextlib
import threading
import time
from collections.abc import Iterator

import pytest
from fastapi import HTTPException
from fastapi.testclient import TestClient

from app.api import limits
from app.api.limits import HeavySlots, heavy_slots
from app.config import get_settings
from app.main import create_app
from app.schemas.fit import EXAMPLE_REQUESTS as FIT_EXAMPLES

FIT = FIT_EXAMPLES["fit"]["value"]  # 1 free parameter
FIT_POINTS = len(FIT["measurement"]["omega_rad_s"])


@pytest.fixture
def service(monkeypatch) -> Iterator:
    """``service(NAME=value, ...)``: a client of an app built with those settings."""

    def configured(**environment: object) -> TestClient:
        for name, value in environment.items():
            monkeypatch.setenv(name, str(value))
        get_settings.cache_clear()
        heavy_slots.cache_clear()
        return TestClient(create_app())

    yield configured
    get_settings.cache_clear()
    heavy_slots.cache_clear()


def chunks(body: bytes, size: int = 16) -> Iterator[bytes]:
    """``body`` in pieces: httpx sends it chunked, without a Content-Length."""
    for start in range(0, len(body), size):
        yield body[start : start + size]


def frequency_response_body(points: int) -> bytes:
    omega = ", ".join(str(k) for k in range(1, points + 1))
    return f'{{"frequency": {{"omega": [{omega}]}}}}'.encode()


def test_a_chunked_body_over_max_body_bytes_is_refused_with_413(service):
    client = service(MAX_BODY_BYTES=200)
    body = frequency_response_body(80)
    assert len(body) > 200

    response = client.post(
        "/v1/frequency-response", content=chunks(body), headers={"content-type": "application/json"}
    )

    assert response.status_code == 413
    assert "MAX_BODY_BYTES=200" in response.json()["detail"]
    assert "content-length" not in response.request.headers


def test_a_chunked_body_under_max_body_bytes_is_served(service):
    client = service(MAX_BODY_BYTES=200)
    body = frequency_response_body(5)

    response = client.post(
        "/v1/frequency-response", content=chunks(body), headers={"content-type": "application/json"}
    )

    assert response.status_code == 200
    assert len(response.json()["omega_rad_s"]) == 5


def test_frequency_points_times_models_over_the_budget_is_a_422_naming_it(service):
    client = service(MAX_COMPUTE_POINTS=100)
    frequency = {"start": 1.0, "stop": 10.0, "points": 51}  # x 2 default models = 102

    response = client.post("/v1/frequency-response", json={"frequency": frequency})

    assert response.status_code == 422
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "frequency"]
    assert error["type"] == "compute_budget"
    assert "51 frequencies x 2 models = 102" in error["msg"]
    assert "MAX_COMPUTE_POINTS=100" in error["msg"]


def test_frequency_response_at_the_budget_is_served(service):
    client = service(MAX_COMPUTE_POINTS=100)
    frequency = {"start": 1.0, "stop": 10.0, "points": 50}

    assert client.post("/v1/frequency-response", json={"frequency": frequency}).status_code == 200


def test_an_answer_over_max_answer_points_is_a_422_unless_it_asks_for_fewer_pairs(service):
    """The issue's 218-byte request of 20,000 points x 5 models (78 MB of answer): a 422 at
    ``frequency``; the same grid of 2 pairs of one model is answered."""
    client = service()
    lags = [{"name": "actuator_lag", "params": {"tau": tau}} for tau in (0.05, 0.1, 0.2, 0.4)]
    models = {"steady": {"effects": []}} | {f"lag {i}": {"effects": [lag]} for i, lag in
                                             enumerate(lags)}  # fmt: skip
    frequency = {"start": 0.1, "stop": 100.0, "points": 20_000}
    body = {"frequency": frequency, "models": models}

    refused = client.post("/v1/frequency-response", json=body)
    few = {"frequency": frequency, "models": {"steady": models["steady"]}, "pairs": ["p", "r"]}
    served = client.post("/v1/frequency-response", json=few)

    assert refused.status_code == 422, refused.text
    [error] = refused.json()["detail"]
    assert error["loc"] == ["body", "frequency"] and error["type"] == "compute_budget"
    assert "20000 frequencies x 5 models x 10 pairs = 1000000" in error["msg"]
    assert "MAX_ANSWER_POINTS=200000" in error["msg"] and "'pairs'" in error["msg"]
    assert served.status_code == 200, served.text


def test_the_largest_answer_within_the_budget_is_no_larger_than_the_largest_body(service):
    """MAX_ANSWER_POINTS' stated reason: every pair of one model on the largest grid fits,
    and is at most MAX_BODY_BYTES (16 MiB) of JSON."""
    client = service()
    settings = get_settings()
    frequency = {"start": 0.01, "stop": 100.0, "points": settings.max_frequency_points}
    body = {"aircraft": {"preset": "t37"}, "frequency": frequency,
            "models": {"steady": {"effects": []}}}  # fmt: skip

    answer = client.post("/v1/frequency-response", json=body)

    assert answer.status_code == 200, answer.text
    assert len(answer.json()["responses"]["steady"]) == 10
    assert len(answer.content) <= settings.max_body_bytes, len(answer.content)


def test_a_fit_over_the_identification_budget_is_a_422_naming_it(service):
    client = service(MAX_IDENTIFICATION_WORK=FIT_POINTS - 1)

    response = client.post("/v1/fit", json=FIT)

    assert response.status_code == 422
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "free"]
    assert f"{FIT_POINTS} frequencies x 1 free parameters" in error["msg"]
    assert f"MAX_IDENTIFICATION_WORK={FIT_POINTS - 1}" in error["msg"]


def test_a_fit_stops_at_the_configured_time_limit_with_its_best_point(service):
    client = service(FIT_TIME_LIMIT_S=1e-9)

    response = client.post("/v1/fit", json=FIT)

    assert response.status_code == 200
    body = response.json()
    assert body["status"] == "time_limit"
    assert set(body["estimates"]) == {"Cn_r"}


def test_a_fit_on_a_saturated_server_is_a_503_with_retry_after(service):
    client = service(MAX_CONCURRENT_HEAVY=1, HEAVY_QUEUE_WAIT_S=0, FIT_TIME_LIMIT_S=30)

    with heavy_slots().slot(30.0):  # another request's computation
        response = client.post("/v1/fit", json=FIT)
    after = client.post("/v1/fit", json=FIT)

    assert response.status_code == 503
    assert 29 <= int(response.headers["retry-after"]) <= 30
    assert "MAX_CONCURRENT_HEAVY" in response.json()["detail"]
    assert after.status_code == 200


def test_heavy_slots_wait_for_a_slot_to_free_before_refusing():
    slots = HeavySlots(1, wait_s=0.05, max_waiting=1)
    with slots.slot(10.0):
        start = time.monotonic()
        with pytest.raises(HTTPException) as refusal, slots.slot(1.0):
            pass
        assert refusal.value.status_code == 503
        assert time.monotonic() - start >= 0.05
    with slots.slot(1.0):  # released: free again
        pass


def test_heavy_slots_refuse_at_once_when_enough_requests_already_wait():
    slots = HeavySlots(1, wait_s=5.0, max_waiting=1)
    waiting = threading.Event()

    def wait_for_a_slot() -> None:
        waiting.set()
        with contextlib.suppress(HTTPException), slots.slot(1.0):
            pass

    with slots.slot(10.0):
        waiter = threading.Thread(target=wait_for_a_slot)
        waiter.start()
        waiting.wait()
        time.sleep(0.05)  # the waiter is now inside the semaphore's wait
        start = time.monotonic()
        with pytest.raises(HTTPException) as refusal, slots.slot(1.0):
            pass
        assert refusal.value.status_code == 503
        assert time.monotonic() - start < 1.0  # not the 5 s wait
    waiter.join()


class FakeClock:
    """``time.monotonic`` of :mod:`app.api.limits`, advanced by hand."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture
def clock(monkeypatch) -> FakeClock:
    fake = FakeClock()
    monkeypatch.setattr(limits.time, "monotonic", fake)
    return fake


def measure(slots: HeavySlots, clock: FakeClock, *durations: float) -> None:
    """Run computations of these durations (s) on ``slots``, one after the other."""
    for duration in durations:
        with slots.slot(30.0):
            clock.now += duration


def test_retry_after_is_the_measured_duration_not_the_time_limit(clock):
    slots = HeavySlots(1, wait_s=0, max_waiting=0)
    measure(slots, clock, 1.5, 2.5, 2.0)  # median 2 s; the time limit is 30 s

    with slots.slot(30.0):
        clock.now += 0.5
        with pytest.raises(HTTPException) as refusal, slots.slot(30.0):
            pass

    assert refusal.value.headers == {"Retry-After": "2"}  # 2 s expected, 0.5 s done: 1.5 s


def test_retry_after_of_a_slot_held_past_the_typical_duration_is_not_1_s(clock):
    """The issue's case: slots held 60 s by outliers (70,000-column uploads) while fits take
    0.5 s. Each such slot is expected to run as long again as it has run, within its limit."""
    slots = HeavySlots(1, wait_s=0, max_waiting=0)
    measure(slots, clock, 0.5, 0.5, 0.5)

    with slots.slot(60.0):
        clock.now += 20.0
        at_20_s = slots.retry_after_s()
        clock.now += 35.0
        at_55_s = slots.retry_after_s()

    assert (at_20_s, at_55_s) == (20, 5)  # 20 s more; then only the 5 s to the time limit


def test_retry_after_counts_the_requests_already_waiting(clock):
    slots = HeavySlots(2, wait_s=0, max_waiting=8)
    measure(slots, clock, 3.0, 3.0, 3.0)
    with slots.slot(30.0), slots.slot(30.0):
        clock.now += 1.0
        alone = slots.retry_after_s()
        slots._waiting = 4  # four requests already wait: two more rounds of 3 s
        queued = slots.retry_after_s()

    assert (alone, queued) == (2, 8)


def test_retry_after_falls_back_to_the_time_limit_until_a_duration_is_measured(clock):
    slots = HeavySlots(1, wait_s=0, max_waiting=0)

    with slots.slot(12.0):
        clock.now += 2.0
        assert slots.retry_after_s() == 10

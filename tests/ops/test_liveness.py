"""``/livez`` reflects a wedged process (:mod:`app.api.liveness`): the rule in process, then
through a real server whose only request thread a hung store holds while requests wait."""

import threading
import time

import httpx

from app.api.liveness import ThreadProgress
from harness.proxy import stalling_proxy
from harness.server import loopback_server

A, B, C = object(), object(), object()


def test_the_same_holders_with_requests_waiting_past_the_stall_are_wedged():
    progress = ThreadProgress(stall_s=10.0)
    assert progress.judge(frozenset({A, B}), 2, 3, now=0.0) is None
    assert progress.judge(frozenset({A, B}), 2, 3, now=9.9) is None
    problem = progress.judge(frozenset({A, B}), 2, 3, now=10.0)
    assert problem is not None and "LIVENESS_STALL_S=10" in problem


def test_new_holders_free_threads_or_no_waiters_are_progress():
    progress = ThreadProgress(stall_s=10.0)
    progress.judge(frozenset({A, B}), 2, 3, now=0.0)
    assert progress.judge(frozenset({A, C}), 2, 3, now=11.0) is None  # B was answered
    assert progress.judge(frozenset({A, C}), 2, 3, now=20.0) is None  # 9 s since then
    assert progress.judge(frozenset({A}), 2, 3, now=40.0) is None  # a thread is free
    assert progress.judge(frozenset({A, C}), 2, 0, now=60.0) is None  # nobody waits
    assert progress.judge(frozenset({A, C}), 2, 1, now=65.0) is None  # the stall starts anew
    assert progress.judge(frozenset({A, C}), 2, 1, now=75.0) is not None


def test_livez_is_a_503_while_a_hung_store_holds_the_only_request_thread(tmp_path):
    """One request thread, a store that accepts connections and never answers, a connect
    timeout of 4 s: the first study request holds the thread while it connects, the second
    waits for it; past LIVENESS_STALL_S = 1 s the process is wedged, and alive again once the
    connect timed out and the threads moved on."""
    with stalling_proxy(None) as proxy:
        url = f"postgresql+psycopg://studies:studies@127.0.0.1:{proxy.port}/studies"
        environment = {"DATABASE_URL": url, "STORE_CONNECT_TIMEOUT_S": "4", "REQUEST_THREADS": "1",
                       "LIVENESS_STALL_S": "1", "ACCESS_LOG": "false"}  # fmt: skip
        with loopback_server(environment=environment, log=tmp_path / "server.log") as server:
            assert httpx.get(f"{server.url}/livez").status_code == 200
            studies = [
                threading.Thread(
                    target=httpx.get, args=(f"{server.url}/v1/studies",), kwargs={"timeout": 60}
                )
                for _ in range(2)
            ]
            for request in studies:
                request.start()
            time.sleep(0.5)
            assert httpx.get(f"{server.url}/livez").status_code == 200  # the stall begins
            time.sleep(1.5)
            wedged = httpx.get(f"{server.url}/livez", timeout=5)
            assert wedged.status_code == 503, wedged.text
            assert wedged.json()["status"] == "wedged"
            assert "request threads" in wedged.json()["detail"]
            for request in studies:
                request.join()
            assert httpx.get(f"{server.url}/livez").status_code == 200

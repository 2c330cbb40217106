"""The readiness check's states (app/api/readiness.py), on a check run at once: passing,
failing, and passing again; a check that ends before its callback is registered (a fast
store) must not deadlock the probe."""

import asyncio
import threading
from concurrent.futures import Future

import pytest

from app.api import readiness
from app.api.readiness import StoreReadiness


class AtOnce:
    """An executor that runs the check in the caller: its future is done when returned."""

    def submit(self, check) -> Future:
        future: Future = Future()
        try:
            check()
        except Exception as err:
            future.set_exception(err)
        else:
            future.set_result(None)
        return future


@pytest.fixture(autouse=True)
def checks_at_once(monkeypatch):
    monkeypatch.setattr(readiness, "_EXECUTOR", AtOnce())


def ask(state: StoreReadiness) -> str | None:
    """The probe's answer, on a thread of its own: a deadlock fails the test, not hangs it."""
    answers: list[str | None] = []
    asking = threading.Thread(target=lambda: answers.append(asyncio.run(state.problem())))
    asking.daemon = True
    asking.start()
    asking.join(timeout=5)
    assert not asking.is_alive(), "the probe deadlocked"
    return answers[0]


def test_a_store_that_answers_at_once_is_ready_probe_after_probe():
    state = StoreReadiness(lambda: None)

    assert [ask(state) for _ in range(3)] == [None, None, None]


def test_a_failure_is_the_answer_until_a_check_passes():
    broken = True

    def check() -> None:
        if broken:
            raise ConnectionRefusedError

    state = StoreReadiness(check)
    first, second = ask(state), ask(state)
    broken = False
    recovered = [ask(state), ask(state)]

    assert first == second == "unreachable (ConnectionRefusedError)"
    assert recovered[-1] is None

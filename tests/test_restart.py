"""A study survives a crash of the service: created, the server killed (SIGKILL), started again,
and the study read back whole, from the SQLite file that ``DATABASE_URL`` names."""

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
import numpy as np

from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.model import LateralModel
from app.schemas.measurement import measurement_data

ROOT = Path(__file__).resolve().parents[1]
STARTUP_S = 60.0
MEASUREMENT = measurement_data(
    noisy_frequency_response(LateralModel(NAVION), np.logspace(-1, 1.3, 40), 0.9, 20, seed=8)
)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def server(database_url: str, log: Path) -> Iterator[tuple[str, subprocess.Popen]]:
    """A uvicorn process of the service on a free loopback port; killed on exit."""
    port = free_port()
    env = {**os.environ, "DATABASE_URL": database_url}
    command = [sys.executable, "-m", "uvicorn", "app.main:app", "--port", str(port)]
    with log.open("ab") as out:
        process = subprocess.Popen(command, cwd=ROOT, env=env, stdout=out, stderr=out)
    base = f"http://127.0.0.1:{port}"
    try:
        _wait_until_up(base, process, log)
        yield base, process
    finally:
        if process.poll() is None:
            process.kill()
        process.wait(timeout=10)


def _wait_until_up(base: str, process: subprocess.Popen, log: Path) -> None:
    deadline = time.monotonic() + STARTUP_S
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise AssertionError(f"the server exited with {process.returncode}:\n{log.read_text()}")
        try:
            if httpx.get(f"{base}/health", timeout=1.0).status_code == 200:
                return
        except httpx.TransportError:
            time.sleep(0.1)
    raise AssertionError(f"the server did not answer within {STARTUP_S} s:\n{log.read_text()}")


def test_a_study_is_read_back_whole_after_the_server_is_killed(tmp_path):
    url = f"sqlite:///{tmp_path}/data/studies.db"
    log = tmp_path / "server.log"
    with server(url, log) as (base, process):
        model = {"aircraft": {"preset": "navion", "Cn_r": -0.12}}
        created = httpx.post(
            f"{base}/v1/studies", json={"measurement": MEASUREMENT, "model": model}, timeout=30
        )
        assert created.status_code == 201, created.text
        study_id = created.json()["id"]
        step = httpx.post(
            f"{base}/v1/studies/{study_id}/iterations", json={"free": ["Cn_r"]}, timeout=30
        )
        assert step.status_code == 201, step.text
        before = httpx.get(f"{base}/v1/studies/{study_id}").json()
        process.send_signal(signal.SIGKILL)
        assert process.wait(timeout=10) == -signal.SIGKILL
    with server(url, log) as (base, _):
        after = httpx.get(f"{base}/v1/studies/{study_id}")
        assert after.status_code == 200
        assert after.json() == before
        assert [i["number"] for i in after.json()["iterations"]] == [0, 1]
        again = httpx.post(f"{base}/v1/studies/{study_id}/iterations", json={}, timeout=30)
        assert again.status_code == 201 and again.json()["number"] == 2

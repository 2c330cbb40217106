"""A study survives a crash of the service: created, the server killed (SIGKILL), started again,
and the study read back whole, from the SQLite file that ``DATABASE_URL`` names; a study of time
histories with its provenance (which records made which channel)."""

import signal

import httpx
import numpy as np

from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.model import LateralModel
from app.schemas.measurement import measurement_data
from harness.server import loopback_server
from tests.api.test_study_provenance import BY_CHANNEL, MODEL, TIME_HISTORY

MEASUREMENT = measurement_data(
    noisy_frequency_response(LateralModel(NAVION), np.logspace(-1, 1.3, 40), 0.9, 20, seed=8)
)


def test_a_study_is_read_back_whole_after_the_server_is_killed(tmp_path):
    environment = {"DATABASE_URL": f"sqlite:///{tmp_path}/data/studies.db"}
    log = tmp_path / "server.log"
    with loopback_server(environment=environment, log=log) as running:
        base, process = running.url, running.process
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
        body = {"measurement": TIME_HISTORY, "model": MODEL}
        swept = httpx.post(f"{base}/v1/studies", json=body, timeout=30)
        assert swept.status_code == 201, swept.text
        assert swept.json()["provenance"]["records_by_channel"] == BY_CHANNEL
        process.send_signal(signal.SIGKILL)
        assert process.wait(timeout=10) == -signal.SIGKILL
    with loopback_server(environment=environment, log=log) as running:
        base = running.url
        after = httpx.get(f"{base}/v1/studies/{study_id}")
        assert after.status_code == 200
        assert after.json() == before
        assert httpx.get(f"{base}/v1/studies/{swept.json()['id']}").json() == swept.json()
        assert [i["number"] for i in after.json()["iterations"]] == [0, 1]
        again = httpx.post(f"{base}/v1/studies/{study_id}/iterations", json={}, timeout=30)
        assert again.status_code == 201 and again.json()["number"] == 2

"""The start-up's objects frozen out of the garbage collector (app/api/collector.py), in a
fresh interpreter that starts the application as a server does (its lifespan)."""

import subprocess
import sys

STARTED = """
import gc
from fastapi.testclient import TestClient
from app.main import create_app
before = gc.get_freeze_count()
with TestClient(create_app()) as client:
    client.get("/livez")
    print(before, gc.get_freeze_count())
"""


def test_the_service_started_has_its_objects_frozen_out_of_the_collector(tmp_path):
    """The imported service is some 195,000 objects, whose traversal made each full collection
    a 115-137 ms pause of the event loop; once started they are frozen."""
    environment = {"DATABASE_URL": f"sqlite:///{tmp_path}/studies.db", "PATH": ""}
    run = subprocess.run([sys.executable, "-c", STARTED], capture_output=True, text=True,
                         env=environment, timeout=120, check=True)  # fmt: skip
    before, after = map(int, run.stdout.split()[-2:])
    assert before == 0 and after > 100_000, run.stdout

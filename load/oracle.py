"""Timing of another key's study against a missing id, through a real server.

Both are the same 404; :func:`owner_timings` times them interleaved, in a random order within
each pair, on one kept-alive connection, so that the machine's drift and noise fall on both
alike. Used by the load test's report and by ``tests/ops/test_timing_oracle.py``.
"""

import random
import time

import httpx
import numpy as np

OWNER, OTHER = "owner-3b7e1f9a0c2d4e58", "other-8c1d2e3f4a5b6c70"
"""The API keys of the study's owner and of the other caller (``API_KEYS``)."""
KEYS = f"{OWNER},{OTHER}"
MISSING_ID = "0" * 32


def large_study(points: int) -> dict:
    """A study request whose measurement has ``points`` frequencies (a large row)."""
    omega = np.geomspace(0.1, 100.0, points)
    channel = {"magnitude_db": (-20.0 * np.log10(omega)).round(6).tolist(),
               "phase_deg": [-90.0] * points}  # fmt: skip
    measurement = {"kind": "frequency_response", "omega_rad_s": omega.tolist(),
                   "channels": {"r": channel}}  # fmt: skip
    return {"measurement": measurement, "model": {"aircraft": {"preset": "navion"}}}


def owner_timings(base_url: str, *, points: int, pairs: int) -> tuple[list[float], list[float]]:
    """Durations (ms) of ``GET /v1/studies/{id}`` by :data:`OTHER`, of :data:`OWNER`'s study
    of ``points`` frequencies and of a missing id, ``pairs`` of each; each must be a 404.
    The server must have :data:`KEYS` configured."""
    with httpx.Client(base_url=base_url, timeout=60) as client:
        owned = client.post("/v1/studies", json=large_study(points), headers={"X-API-Key": OWNER})
        if owned.status_code != 201:
            raise RuntimeError(f"the study was not created: {owned.status_code} {owned.text}")
        paths = {"other's": f"/v1/studies/{owned.json()['id']}",
                 "missing": f"/v1/studies/{MISSING_ID}"}  # fmt: skip
        durations: dict[str, list[float]] = {kind: [] for kind in paths}
        headers = {"X-API-Key": OTHER}
        order = list(paths)
        for kind in order * 20:  # warm both paths up
            client.get(paths[kind], headers=headers)
        for _ in range(pairs):
            random.shuffle(order)
            for kind in order:
                start = time.perf_counter()
                response = client.get(paths[kind], headers=headers)
                durations[kind].append((time.perf_counter() - start) * 1e3)
                if response.status_code != 404:
                    raise RuntimeError(f"{kind}: {response.status_code}, not a 404")
    return durations["other's"], durations["missing"]

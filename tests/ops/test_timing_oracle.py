"""No timing tells another key's study from a missing id (README, "Access control"), through a
real server: the answers are the same 404, and so is their duration, statistically.

The two kinds of request are sent interleaved, in a random order within each pair, on one
kept-alive connection, so that the machine's drift and noise fall on both alike. The test
asserts that a bootstrap 99 % confidence interval of the difference of their median durations
lies within :data:`TOLERANCE_MS`; before the owner was a condition of the query, another key's
study of 20,000 points answered about 11 ms slower, far outside it.
"""

import random
import time

import httpx
import numpy as np

from bench.server import loopback_server

OWNER, OTHER = "owner-3b7e1f9a0c2d4e58", "other-8c1d2e3f4a5b6c70"
POINTS = 20_000
PAIRS = 300
TOLERANCE_MS = 0.5
"""Half-width that the difference's interval must stay within, ms: above the noise of a loopback
request on a loaded two-core machine, far below what loading the study would cost."""


def large_study() -> dict:
    omega = np.geomspace(0.1, 100.0, POINTS)
    magnitude = (-20.0 * np.log10(omega)).round(6).tolist()
    phase = (-90.0 + 0.0 * omega).tolist()
    channel = {"magnitude_db": magnitude, "phase_deg": phase}
    measurement = {"kind": "frequency_response", "omega_rad_s": omega.tolist(),
                   "channels": {"r": channel}}  # fmt: skip
    return {"measurement": measurement, "model": {"aircraft": {"preset": "navion"}}}


def median_difference_interval(
    a: np.ndarray, b: np.ndarray, *, confidence: float = 0.99, resamples: int = 4000
) -> tuple[float, float, float]:
    """``median(a) - median(b)`` and its bootstrap percentile interval at ``confidence``."""
    rng = np.random.default_rng(13)
    medians_a = np.median(rng.choice(a, (resamples, a.size)), axis=1)
    medians_b = np.median(rng.choice(b, (resamples, b.size)), axis=1)
    tail = 100 * (1 - confidence) / 2
    low, high = np.percentile(medians_a - medians_b, [tail, 100 - tail])
    return float(np.median(a) - np.median(b)), float(low), float(high)


def test_another_keys_study_costs_what_a_missing_id_costs(tmp_path):
    environment = {"API_KEYS": f"{OWNER},{OTHER}", "ACCESS_LOG": "false"}
    log = tmp_path / "server.log"
    with (
        loopback_server(environment=environment, log=log) as server,
        httpx.Client(base_url=server.url, timeout=60) as client,
    ):
        owned = client.post("/v1/studies", json=large_study(), headers={"X-API-Key": OWNER})
        assert owned.status_code == 201, owned.text
        paths = {"other's": f"/v1/studies/{owned.json()['id']}",
                 "missing": f"/v1/studies/{'0' * 32}"}  # fmt: skip
        durations: dict[str, list[float]] = {kind: [] for kind in paths}
        headers = {"X-API-Key": OTHER}
        order = list(paths)
        for kind in order * 20:  # warm both paths up
            client.get(paths[kind], headers=headers)
        for _ in range(PAIRS):
            random.shuffle(order)
            for kind in order:
                start = time.perf_counter()
                response = client.get(paths[kind], headers=headers)
                durations[kind].append((time.perf_counter() - start) * 1e3)
                assert response.status_code == 404

    difference, low, high = median_difference_interval(
        np.array(durations["other's"]), np.array(durations["missing"])
    )
    print(f"median difference {difference:+.3f} ms, 99 % interval [{low:+.3f}, {high:+.3f}] ms")
    assert low > -TOLERANCE_MS and high < TOLERANCE_MS, (difference, low, high)

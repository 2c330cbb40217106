"""The core service's benchmarks (issue 2): the compute core in process, and the HTTP service.

The figure that counts in process is the ratio to python-control's ``frequency_response`` of
the steady model on the same grid, measured in the same run (the machine cancels out).
"""

import time
from concurrent.futures import ThreadPoolExecutor
from functools import partial

import control
import httpx
import numpy as np

from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.model import LateralModel
from harness.report import Row
from harness.server import loopback_server
from harness.timing import best_of, percentile_ms

GRID_SIZES = (1_000, 100_000)  # frequencies, log-spaced from 0.01 to 100 rad/s
SPEEDUP_GOAL = 20.0  # unsteady model at 100,000 frequencies vs python-control's steady model
AGREEMENT_GOAL = 1e-10  # relative, steady model vs python-control

# The seed's Navion with rudder derivatives (Nelson, Flight Stability and Automatic Control,
# 2nd ed., Table B.1: its Navion's Cy_dr, Cl_dr, Cn_dr), so that all 10 pairs are non-zero.
NAVION_WITH_RUDDER = NAVION.with_values(Cy_dr=0.144, Cl_dr=0.0107, Cn_dr=-0.072)

HTTP_REQUEST = {
    "aircraft": {"preset": "navion", "Cy_dr": 0.144, "Cl_dr": 0.0107, "Cn_dr": -0.072},
    "frequency": {"start": 0.01, "stop": 100.0, "points": 500, "spacing": "log"},
}  # both default models (steady, unsteady), 500 points
SEQUENTIAL_REQUESTS = 300
BURST_CLIENTS, BURST_REQUESTS = 8, 200
WARMUP_REQUESTS = 20
LATENCY_GOAL_MS = 10.0  # p50 of POST /v1/frequency-response
HEALTH_RATIO_GOAL = 4.0  # p50 of POST over p50 of GET /health


# -- in process -------------------------------------------------------------------------------
def in_process() -> list[Row]:
    """Best of several repeats (``time.perf_counter``) of ``LateralModel.frequency_response``
    (2 inputs x 5 outputs) for the seed's steady and unsteady Navion, with rudder derivatives,
    on log-spaced grids from 0.01 to 100 rad/s, beside python-control's MIMO
    ``frequency_response`` of the same steady state-space model (``A, B, C, D``) on the same
    grid; "python-control / model" is how many times faster the model is. A dense batched
    ``numpy.linalg.solve`` of the unsteady ``(s I - A(s)) x = B`` is shown for context."""
    steady = LateralModel(NAVION_WITH_RUDDER)
    unsteady = LateralModel(NAVION_WITH_RUDDER, tuple(CATALOG[name]() for name in SEED_UNSTEADY))
    reference = _python_control_system(steady)
    rows = []
    for n in GRID_SIZES:
        omega = np.logspace(-2, 2, n)
        control_s = best_of(partial(control.frequency_response, reference, omega), _repeats(n, 3e4))
        rows.append(Row(f"python-control frequency_response, steady MIMO, {n:,}", control_s * 1e3,
                        "ms"))  # fmt: skip
        timed = [
            ("steady model", partial(steady.frequency_response, omega)),
            ("unsteady model", partial(unsteady.frequency_response, omega)),
            ("unsteady, dense numpy.linalg.solve", partial(_dense_response, unsteady, omega)),
        ]
        for label, function in timed:
            seconds = best_of(function, _repeats(n, 1e6))
            rows.append(Row(f"{label}, {n:,}", seconds * 1e3, "ms"))
            rows.append(_speedup_row(label, n, control_s / seconds))
    rows.append(_agreement_row(steady, reference))
    return rows


def _repeats(n: int, budget: float) -> int:
    """Repeats for a grid of ``n`` points: about ``budget / n``, at least 3."""
    return max(3, int(budget // n))


def _python_control_system(model: LateralModel) -> control.StateSpace:
    A, B, C, D = model.state_space(np.array(0j))
    return control.ss(A.real, B.real, C.real, D.real)


def _dense_response(model: LateralModel, omega: np.ndarray) -> np.ndarray:
    s = 1j * omega
    A, B, C, D = model.state_space(s)
    return C @ np.linalg.solve(s[:, None, None] * np.eye(4) - A, B) + D


def _speedup_row(label: str, n: int, ratio: float) -> Row:
    name = f"python-control / {label}, {n:,}"
    if label == "unsteady model" and n == max(GRID_SIZES):
        return Row(name, ratio, "x", f">= {SPEEDUP_GOAL:g} x", ratio >= SPEEDUP_GOAL)
    return Row(name, ratio, "x")


def _agreement_row(model: LateralModel, reference: control.StateSpace) -> Row:
    omega = np.logspace(-2, 2, 1_000)
    expected = control.frequency_response(reference, omega).frdata
    error = float(np.max(np.abs(model.frequency_response(omega) / expected - 1.0)))
    return Row(
        "largest relative difference, steady MIMO model vs python-control, 1,000",
        error, "", f"< {AGREEMENT_GOAL:g}", error < AGREEMENT_GOAL,
    )  # fmt: skip


# -- HTTP -------------------------------------------------------------------------------------
def http() -> list[Row]:
    """A uvicorn server (one worker, ``app.main:app``) started on loopback at a free port as
    a subprocess. After a warm-up, ``POST /v1/frequency-response`` (the Navion with rudder
    derivatives, so both inputs: 10 input/output pairs, 500 log-spaced points, both default
    models) and ``GET /health`` are timed alternately, one keep-alive httpx
    client, one request at a time; then a burst of requests from concurrent clients, each with
    its own connection, gives the throughput under load (clients and server share the
    machine's CPUs)."""
    with (
        loopback_server(log_level="warning") as server,
        httpx.Client(base_url=server.url, timeout=30.0) as client,
    ):
        _check_frequency_response(client)
        for _ in range(WARMUP_REQUESTS):
            _timed(client, "POST")
            _timed(client, "GET")
        pairs = [
            (_timed(client, "POST"), _timed(client, "GET")) for _ in range(SEQUENTIAL_REQUESTS)
        ]
        post, health = (list(times) for times in zip(*pairs, strict=True))
        burst_s, burst = _burst(server.url)
    p50, health_p50 = percentile_ms(post, 50), percentile_ms(health, 50)
    return [
        Row("POST p50, sequential", p50, "ms", f"< {LATENCY_GOAL_MS:g} ms", p50 < LATENCY_GOAL_MS),
        Row("POST p99, sequential", percentile_ms(post, 99), "ms"),
        Row("GET /health p50, sequential", health_p50, "ms"),
        Row("GET /health p99, sequential", percentile_ms(health, 99), "ms"),
        Row("POST p50 / GET /health p50", p50 / health_p50, "x", f"< {HEALTH_RATIO_GOAL:g} x",
            p50 / health_p50 < HEALTH_RATIO_GOAL),
        Row(f"POST throughput, sequential ({SEQUENTIAL_REQUESTS} requests)",
            len(post) / sum(post), "req/s"),
        Row(f"POST throughput, {BURST_CLIENTS} concurrent clients ({BURST_REQUESTS} requests)",
            BURST_REQUESTS / burst_s, "req/s"),
        Row(f"POST p50, {BURST_CLIENTS} concurrent clients", percentile_ms(burst, 50), "ms"),
        Row(f"POST p99, {BURST_CLIENTS} concurrent clients", percentile_ms(burst, 99), "ms"),
    ]  # fmt: skip


def _timed(client: httpx.Client, method: str) -> float:
    """Duration of one request, s; raises unless it succeeded."""
    start = time.perf_counter()
    if method == "POST":
        response = client.post("/v1/frequency-response", json=HTTP_REQUEST)
    else:
        response = client.get("/health")
    seconds = time.perf_counter() - start
    if response.status_code != 200:
        raise RuntimeError(f"{method} answered {response.status_code}: {response.text[:500]}")
    return seconds


def _check_frequency_response(client: httpx.Client) -> None:
    """The timed request computes what it should: both models at every frequency, every
    input/output pair."""
    _timed(client, "POST")
    body = client.post("/v1/frequency-response", json=HTTP_REQUEST).json()
    points = HTTP_REQUEST["frequency"]["points"]
    if sorted(body["responses"]) != ["steady", "unsteady"] or len(body["omega_rad_s"]) != points:
        raise RuntimeError("POST /v1/frequency-response did not return two models at 500 points")
    if "ay/delta_r" not in body["responses"]["unsteady"]:
        raise RuntimeError("POST /v1/frequency-response did not return the rudder pairs")


def _burst(base_url: str) -> tuple[float, list[float]]:
    """``BURST_REQUESTS`` POSTs from ``BURST_CLIENTS`` threads: wall time (s), latencies (s)."""
    per_client = BURST_REQUESTS // BURST_CLIENTS

    def run_client(_: int) -> list[float]:
        with httpx.Client(base_url=base_url, timeout=30.0) as client:
            return [_timed(client, "POST") for _ in range(per_client)]

    start = time.perf_counter()
    with ThreadPoolExecutor(BURST_CLIENTS) as pool:
        latencies = [t for times in pool.map(run_client, range(BURST_CLIENTS)) for t in times]
    return time.perf_counter() - start, latencies

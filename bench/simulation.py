"""Simulation benchmark (issue 12): ``simulate`` of 100,000 samples of both inputs, steady and
unsteady Navion, beside python-control's ``forced_response`` of the steady state space."""

import control
import numpy as np

from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.model import LateralModel
from app.physics.simulation import simulate
from app.physics.state_space import realise
from bench.core import NAVION_WITH_RUDDER
from harness.report import Row
from harness.timing import best_of

SAMPLES, DT = 100_000, 0.02  # 2,000 s at 50 Hz
REPEATS = 3
UNSTEADY_GOAL_S = 0.2


def simulation_rows() -> list[Row]:
    """Both inputs random walks (seeded), 100,000 samples at 50 Hz, zero-order hold. The steady
    Navion (with rudder derivatives) goes by the exact method, the seed's unsteady one by the
    FFT method (the rest over its high-frequency state space, at 4 and 2 fine steps per
    sample); python-control's ``forced_response`` simulates the steady ``A, B, C, D`` on the
    same input. Best of 3."""
    rng = np.random.default_rng(12)
    u = np.cumsum(rng.normal(size=(2, SAMPLES)), axis=1) * 1e-3
    u -= u.mean(axis=1, keepdims=True)
    t = np.arange(SAMPLES) * DT
    steady = LateralModel(NAVION_WITH_RUDDER)
    unsteady = LateralModel(NAVION_WITH_RUDDER, tuple(CATALOG[n]() for n in SEED_UNSTEADY))
    system = realise(steady)
    ss = control.ss(system.A, system.B, system.C, system.D)
    reference = best_of(lambda: control.forced_response(ss, t, u), REPEATS)
    exact = best_of(lambda: simulate(steady, DT, u), REPEATS)
    fft = best_of(lambda: simulate(unsteady, DT, u), REPEATS)
    return [
        Row("python-control forced_response, steady", reference * 1e3, "ms"),
        Row("simulate, steady (exact)", exact * 1e3, "ms"),
        Row("forced_response / simulate steady", reference / exact, "x"),
        Row("simulate, unsteady (FFT)", fft * 1e3, "ms", f"< {UNSTEADY_GOAL_S * 1e3:g} ms",
            fft < UNSTEADY_GOAL_S),
        Row("forced_response steady / simulate unsteady", reference / fft, "x", "> 1 x",
            reference > fft),
    ]  # fmt: skip

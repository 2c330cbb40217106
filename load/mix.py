"""The three kinds of request the load test sends, and the share of each in the mix.

Each is what a dashboard sends: the Bode plots of the seed's two models, the comparison of a
model with a measurement, and a fit of four derivatives to it. The measurement is the steady
Navion's response with the random error of an H1 estimate (4 channels x 100 frequencies).
"""

from typing import Any

import numpy as np

from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.model import LateralModel
from app.schemas.measurement import measurement_data

OMEGA = np.logspace(-1, np.log10(20.0), 100)  # rad/s
MEASUREMENT = measurement_data(noisy_frequency_response(LateralModel(NAVION), OMEGA, 0.9, 20, 1))
START = {"aircraft": {"preset": "navion", "Cn_r": -0.12, "Cl_p": -0.40}}

REQUESTS: dict[str, tuple[str, dict[str, Any]]] = {
    "frequency-response": (
        "/v1/frequency-response",
        {
            "aircraft": {"preset": "navion"},
            "frequency": {"start": 0.01, "stop": 100.0, "points": 200, "spacing": "log"},
        },
    ),
    "compare": ("/v1/compare", {"model": START, "measurement": MEASUREMENT}),
    "fit": (
        "/v1/fit",
        {"model": START, "measurement": MEASUREMENT, "free": ["Cn_r", "Cl_p", "Cl_da", "Cn_da"]},
    ),
}
"""Kind -> (path, JSON body) of ``POST``."""

MIX = {"frequency-response": 0.6, "compare": 0.3, "fit": 0.1}
"""Share of each kind among the requests a client sends."""

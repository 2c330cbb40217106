"""Properties of ``POST /v1/frequency-response`` over random aircraft, models and grids.

Hypothesis draws aircraft inside physical ranges (light aircraft to airliners, sea level to
the stratosphere; derivatives of either sign where either occurs), models made of catalog
effects with parameters inside their declared bounds, and frequency grids of every form the
API takes. Two properties, both checked through the ASGI app:

- a 200 holds only finite numbers, and a 422 is one of the documented refusals (a frequency on
  a pole, a response without a finite magnitude, inputs that overflow);
- the seed's unsteady model tends to the steady one as omega -> 0 (seed eq. 14: ``Hs(s)`` and
  ``Hy(s)`` tend to their steady values), for any aircraft.
"""

import math
from typing import Any

import numpy as np
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from app.main import app
from app.physics.aircraft import GRAVITY
from app.physics.channels import OUTPUTS
from app.physics.effects import CATALOG

client = TestClient(app)
PROPERTY_SETTINGS = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
DOCUMENTED_REFUSALS = {"singular_frequency", "physics"}  # error types of app/api/errors.py


def log_uniform(low: float, high: float) -> st.SearchStrategy[float]:
    """Floats spread evenly in log between ``low`` and ``high`` (both positive)."""
    return st.floats(math.log(low), math.log(high)).map(math.exp)


@st.composite
def aircraft(draw: st.DrawFn) -> dict[str, Any]:
    """A complete imperial aircraft in the seed form (no preset) with consistent geometry and
    mass.

    Geometry from span and aspect ratio; mass from wing loading (10 to 150 lbf/ft^2); inertias
    from radii of gyration (fractions of the half span); flight from 80 to 900 ft/s between sea
    level and about 50,000 ft. Derivative ranges bracket light aircraft and transports.
    """
    span = draw(log_uniform(10.0, 250.0))  # ft
    chord = span / draw(st.floats(3.0, 12.0))  # aspect ratio
    wing_area = span * chord
    mass = draw(st.floats(10.0, 150.0)) * wing_area / GRAVITY["imperial"]  # slug
    half_span = span / 2.0
    geometry = {
        "mass": mass,
        "Ix": mass * (draw(st.floats(0.15, 0.45)) * half_span) ** 2,
        "Iz": mass * (draw(st.floats(0.25, 0.6)) * half_span) ** 2,
        "span": span,
        "wing_chord": chord,
        "tail_chord": chord * draw(st.floats(0.3, 1.2)),
        "wing_area": wing_area,
        "tail_area": wing_area * draw(st.floats(0.03, 0.35)),
        "lv": chord * draw(st.floats(1.2, 6.0)),
        "Zv": span * draw(st.floats(0.01, 0.2)),
        "V": draw(st.floats(80.0, 900.0)),
        "rho": draw(st.floats(0.0003, 0.0025)),
    }
    derivative_ranges = {
        "Cy_r": (-1.0, 6.0), "Cy_p": (-1.0, 5.0), "Cl_r": (-0.1, 0.4), "Cl_p": (-0.8, -0.2),
        "Cl_da": (0.02, 0.3), "Cn_r": (-0.4, -0.01), "Cn_p": (-0.15, 0.05),
        "Cn_da": (-0.05, 0.02), "Cl_beta_wf": (-0.2, 0.05), "Cn_beta_wf": (-0.3, 0.05),
        "Cy_beta_v": (-4.0, -0.5), "dsigma_dbeta": (-0.3, 0.3),
    }  # fmt: skip
    derivatives = {name: draw(st.floats(*bounds)) for name, bounds in derivative_ranges.items()}
    reference = draw(st.sampled_from(["mean_chord", "span"]))
    return {
        "preset": None, "tail": "seed", "tail_moment_reference": reference,
        **geometry, **derivatives,
    }  # fmt: skip


SETTING_FREE_EFFECTS = sorted(name for name, e in CATALOG.items() if not e.required_settings)


@st.composite
def effect(draw: st.DrawFn, name: str) -> dict[str, Any]:
    """Effect ``name`` with each parameter drawn inside its bounds (or left at its default)."""
    params = {
        p.name: draw(st.floats(p.lower, p.upper))
        for p in CATALOG[name].parameters
        if draw(st.booleans())
    }
    return {"name": name, "params": params}


models = st.dictionaries(
    st.sampled_from(["a", "b", "c"]),
    st.lists(st.sampled_from(SETTING_FREE_EFFECTS), unique=True, max_size=4).flatmap(
        lambda names: st.tuples(*(effect(name) for name in names)).map(
            lambda effects: {"effects": list(effects)}
        )
    ),
    min_size=1,
    max_size=3,
)


@st.composite
def frequency(draw: st.DrawFn) -> dict[str, Any]:
    """An explicit grid or a log/linear range, in rad/s or Hz, of at most 400 points."""
    unit = draw(st.sampled_from(["rad/s", "Hz"]))
    if draw(st.booleans()):
        values = draw(st.lists(log_uniform(1e-4, 1e3), min_size=1, max_size=50, unique=True))
        return {"omega": sorted(values), "unit": unit}
    start = draw(log_uniform(1e-4, 1e2))
    stop = start * draw(log_uniform(1.01, 1e5))
    spacing = draw(st.sampled_from(["log", "linear"]))
    points = draw(st.integers(2, 400))
    return {"start": start, "stop": stop, "points": points, "spacing": spacing, "unit": unit}


def inapplicable(error: dict[str, Any], aircraft: dict[str, Any]) -> bool:
    """Whether ``error`` is the refusal of the unsteady sidewash on an aircraft without the
    term it makes unsteady (``dsigma_dbeta = 0``, inside the drawn range): a model refuses an
    effect that cannot act on its aircraft, with the reason."""
    return (
        aircraft["dsigma_dbeta"] == 0
        and error["loc"][:2] == ["body", "models"]
        and error["loc"][-1] == "name"
        and error["input"] == "unsteady_sidewash"
        and "cannot act on this aircraft" in error["msg"]
    )


def numbers(value: Any) -> list[float]:
    """Every number in a JSON document."""
    if isinstance(value, dict):
        return [x for v in value.values() for x in numbers(v)]
    if isinstance(value, list):
        return [x for v in value for x in numbers(v)]
    return [float(value)] if isinstance(value, int | float) and not isinstance(value, bool) else []


@PROPERTY_SETTINGS
@given(aircraft=aircraft(), models=st.none() | models, frequency=frequency())
def test_a_200_holds_only_finite_numbers_and_a_422_a_documented_refusal(
    aircraft, models, frequency
):
    body = {"aircraft": aircraft, "frequency": frequency}
    if models is not None:
        body["models"] = models

    response = client.post("/v1/frequency-response", json=body)

    assert response.status_code in (200, 422), response.text
    if response.status_code == 422:
        errors = [e for e in response.json()["detail"] if not inapplicable(e, aircraft)]
        assert {e["type"] for e in errors} <= DOCUMENTED_REFUSALS, errors
        assert all(e["loc"][0] in ("frequency", "aircraft", "models") for e in errors), errors
        return
    data = response.json()
    assert all(math.isfinite(x) for x in numbers(data["responses"]))
    assert all(math.isfinite(x) for x in numbers(data["modes"]))
    assert all(math.isfinite(x) for x in data["omega_rad_s"])


LOW_OMEGA = [1e-3, 1e-5, 1e-7, 1e-9]  # rad/s, falling
LIMIT_TOLERANCE = 1e-3  # relative difference of every channel at the lowest frequency
ROUND_OFF = 1e-8
"""Relative differences below this are double-precision round-off of ``unsteady / steady - 1``,
whose order from one frequency to the next means nothing: a few ulps on the states, more on
``ay``, a sum of terms that nearly cancel at low frequency (hypothesis found 3.96e-12 after
3.88e-12, then on another aircraft 1.7e-10, 1.1e-10, 1.3e-10 and 3.7e-11 at the four
frequencies, and the same example passed on its replay: the order of multithreaded sums moves
the last bits, which the cancellation amplifies); 1e-8 leaves five orders of magnitude below
:data:`LIMIT_TOLERANCE`, which the limit itself must meet."""


def complex_response(channel: dict[str, list[float]]) -> np.ndarray:
    return np.asarray(channel["real"]) + 1j * np.asarray(channel["imag"])


def steady_poles_away_from_zero(aircraft: dict[str, Any], *, at_least: float) -> bool:
    """Whether every mode of the steady model lies farther than ``at_least`` (1/s) from 0."""
    body = {
        "aircraft": aircraft,
        "models": {"steady": {"effects": []}},
        "frequency": {"omega": [1]},
    }
    modes = client.post("/v1/frequency-response", json=body).json()["modes"]["steady"]
    return all(
        abs(complex(m["eigenvalue"]["real"], m["eigenvalue"]["imag"])) > at_least for m in modes
    )


@PROPERTY_SETTINGS
@given(aircraft=aircraft())
def test_unsteady_tends_to_steady_as_omega_falls(aircraft):
    # a steady pole within 1e-4 1/s of the origin makes the limit arbitrarily slow
    assume(steady_poles_away_from_zero(aircraft, at_least=1e-4))
    body = {"aircraft": aircraft, "frequency": {"omega": LOW_OMEGA[::-1]}}

    response = client.post("/v1/frequency-response", json=body)

    assert response.status_code == 200, response.text
    responses = response.json()["responses"]
    steady, unsteady = (
        np.array([complex_response(responses[m][c]) for c in OUTPUTS])[:, ::-1]
        for m in ("steady", "unsteady")
    )
    difference = np.abs(unsteady / steady - 1.0)  # (channel, falling omega)
    assert np.all(difference[:, -1] < LIMIT_TOLERANCE), difference
    assert np.all(difference[:, -1] <= np.maximum(difference[:, 0], ROUND_OFF)), difference

"""The contour (complex-parameter) derivatives of ln T against three independent references:
central finite differences, an exact Moebius fit, and a hand derivation (seed eq. 8)."""

import numpy as np
import pytest

from app.identification import jacobian
from app.identification.jacobian import log_response, log_response_derivatives
from app.physics.aircraft import NAVION
from app.physics.channels import OUTPUTS, PAIRS
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.model import LateralModel

OMEGA = np.logspace(-1, np.log10(20.0), 60)  # rad/s

SETTINGS = {
    "custom_transfer": {"target": "Cn_beta", "numerator": [0.2, 0.0], "denominator": [1.0, 6.0]},
    "tabulated_indicial": {
        "replaces_term": "sidewash",
        "time_s": [0.0, 0.05, 0.1, 0.2, 0.4, 0.8],
        "value": [-0.3, -0.25, -0.2, -0.15, -0.12, -0.1177],
    },
}
"""Example settings for the catalog effects that need some."""


AILERON = np.array([PAIRS.index(f"{output}/delta_a") for output in OUTPUTS])
"""The Navion's pairs (it has no rudder data): the aileron responses, in ``OUTPUTS`` order."""


def _model(*effects: str) -> LateralModel:
    return LateralModel(NAVION, tuple(CATALOG[e]({}, **SETTINGS.get(e, {})) for e in effects))


def _derivatives(model: LateralModel, names: list[str]) -> np.ndarray:
    theta = np.array([model.parameter_values()[n] for n in names])
    return log_response_derivatives(model, OMEGA, names, theta, AILERON)[1]


def _central_difference(model: LateralModel, name: str) -> np.ndarray:
    """``d ln T / d theta`` by central differences of ``T`` (step 1e-6 relative, to a
    parameter's value or, at zero, to a thousandth of its range: ``inertia_coupling.dIxz``
    starts at 0 in slug ft^2, where a step of 1e-8 is lost in rounding)."""
    value = model.parameter_values()[name]
    effect, _, param = name.rpartition(".")
    bounds = (
        [(p.lower, p.upper) for p in CATALOG[effect].parameters if p.name == param]
        if effect
        else []
    )
    scale = max([abs(value), 1e-2] + [1e-3 * (upper - lower) for lower, upper in bounds])
    h = 1e-6 * scale
    s = 1j * OMEGA
    # the aileron pairs only: the Navion's rudder responses are exactly 0
    up = model.response(s, {name: value + h})[:, 0]
    down = model.response(s, {name: value - h})[:, 0]
    return (up - down) / (2.0 * h) / model.response(s)[:, 0]


def _relative_error(estimate: np.ndarray, reference: np.ndarray) -> float:
    """Largest error relative to the largest reference value over channels and frequencies."""
    return float(np.max(np.abs(estimate - reference)) / np.max(np.abs(reference)))


@pytest.mark.parametrize("effect", sorted(CATALOG))
def test_derivatives_match_central_differences_for_every_catalog_effect(effect: str) -> None:
    model = _model(effect)
    names = [f"{effect}.{p.name}" for p in CATALOG[effect].parameters] + ["Cn_r", "Cy_beta_v"]
    derivatives = _derivatives(model, names)
    for k, name in enumerate(names):
        assert _relative_error(derivatives[k], _central_difference(model, name)) < 1e-6, name


def test_derivatives_match_central_differences_for_every_parameter_of_the_seed_model() -> None:
    model = _model(*SEED_UNSTEADY)
    # the rudder's derivatives do not act on the aileron responses (both sides are 0)
    names = [n for n in model.parameter_values() if not n.endswith("_dr")]
    derivatives = _derivatives(model, names)
    for k, name in enumerate(names):
        assert _relative_error(derivatives[k], _central_difference(model, name)) < 1e-6, name


@pytest.mark.parametrize("damping_cn_r", [-0.09, 0.0])
@pytest.mark.parametrize("name", ["Cl_p", "Cn_r", "Cy_beta_v", "Cn_beta_wf"])
def test_derivatives_are_exact_for_parameters_entering_one_column(
    name: str, damping_cn_r: float
) -> None:
    """A parameter that changes one column of ``s I - A`` makes each ``T`` a Moebius function
    ``f(x) = f0 + k x / (1 + m x)`` of it. From ``u = f(d) - f0`` and ``v = f0 - f(-d)``,
    ``1/u + 1/v = 2 / (k d)`` for any step ``d``: ``f'(0) = k = 2 u v / (d (u + v))`` exactly.
    ``Cn_r = 0`` lowers the Dutch-roll damping ratio to 0.05 (poles near the axis)."""
    model = LateralModel(NAVION.with_values(Cn_r=damping_cn_r))
    value, s = model.parameter_values()[name], 1j * OMEGA
    d = 0.3 * max(abs(value), 1e-2)
    T0 = model.response(s)[:, 0]
    u = model.response(s, {name: value + d})[:, 0] - T0
    v = T0 - model.response(s, {name: value - d})[:, 0]
    exact = 2.0 * u * v / (d * (u + v)) / T0
    assert _relative_error(_derivatives(model, [name])[0], exact) < 1e-10


def test_aileron_derivative_matches_hand_derivation() -> None:
    """Seed eq. 8: ``Cl_da`` enters only ``B``, as ``dB/dCl_da = [0, rho V^2 Sw bw / (2 Ix), 0,
    0]``, so ``dx/dCl_da = (s I - A)^-1 dB/dCl_da`` and ``d ln x = dx / x``."""
    model = LateralModel(NAVION)
    a = NAVION
    s = 1j * OMEGA
    A, B, C, _ = model.state_space(s)
    B = B[..., 0]  # the aileron column
    dB = np.array([0.0, a.rho * a.V**2 * a.wing_area * a.span / (2.0 * a.Ix), 0.0, 0.0])
    shifted = s[:, None, None] * np.eye(4) - A
    x = np.linalg.solve(shifted, B[..., None])[..., 0].T
    dx = np.linalg.solve(shifted, np.broadcast_to(dB, B.shape)[..., None])[..., 0].T
    states = slice(0, 4)  # ay has a direct feed-through of dB (none: Cy_da = 0, sensor at CG)
    derivative = _derivatives(model, ["Cl_da"])[0][states]
    assert _relative_error(derivative, dx / x) < 1e-11


def test_log_response_is_the_log_of_the_frequency_response() -> None:
    model = _model(*SEED_UNSTEADY)
    values = model.parameter_values()
    names = ["Cn_r", "unsteady_sidewash.F"]
    theta = np.array([values[n] for n in names])
    log_T, _ = log_response_derivatives(model, OMEGA, names, theta, AILERON)
    T = model.frequency_response(OMEGA)[:, 0]
    np.testing.assert_allclose(np.exp(log_T), T, rtol=1e-13)
    np.testing.assert_allclose(log_response(model, OMEGA, {}, AILERON), log_T, rtol=1e-13)


def test_long_grids_are_taken_in_chunks_with_the_same_result(monkeypatch) -> None:
    model = _model(*SEED_UNSTEADY)
    names = ["Cn_r", "Cl_p", "unsteady_sidewash.F"]
    whole = _derivatives(model, names)
    monkeypatch.setattr(jacobian, "BATCH_ELEMENTS", 3 * 8 * 7)  # 7 frequencies per call
    np.testing.assert_array_equal(_derivatives(model, names), whole)


@pytest.mark.parametrize("effect", [None, *CATALOG])
def test_every_effect_keeps_the_aircraft_derivatives_in_one_column(effect) -> None:
    """The two-point (Moebius) derivative of every aircraft derivative equals the contour
    derivative, with each catalog effect in the model, with Ixz coupling the moment rows, trim
    angles, an accelerometer ahead of the CG, both inputs and all 10 pairs, and with the Dutch
    roll at a damping ratio of 0.05 (Cn_r = 0): the one-column structure it relies on holds
    for every effect."""
    effects = [e for e in (effect, "inertia_coupling") if e]
    aircraft = NAVION.with_values(
        Cn_r=0.0, Ixz=-100.0, alpha0=0.05, theta0=0.08, sensor_x=4.0,
        Cy_dr=0.144, Cl_dr=0.0107, Cn_dr=-0.072,
    )  # fmt: skip
    model = LateralModel(
        aircraft, tuple(CATALOG[e]({}, **SETTINGS.get(e, {})) for e in dict.fromkeys(effects))
    )
    names = list(aircraft.derivative_names)
    theta = np.array([model.parameter_values()[n] for n in names])
    every = np.arange(len(PAIRS))
    moebius = log_response_derivatives(model, OMEGA, names, theta, every)[1]
    contour = log_response_derivatives(model, OMEGA, names, theta, every, one_column=())[1]
    for k, name in enumerate(names):  # a derivative the effect removes is 0 (to 1e-12)
        scale = max(float(np.max(np.abs(contour[k]))), 1.0)
        assert np.max(np.abs(moebius[k] - contour[k])) < 1e-9 * scale, name


@pytest.mark.parametrize("target", ["output:p", "input:delta_a"])
def test_gain_of_a_channel_transfer_has_the_exact_log_derivative(target: str) -> None:
    """On a channel ``T -> k N / D T``: ``d ln T / d k = 1 / k`` on the pairs of that channel,
    0 on the others; the Moebius derivatives of the aircraft are unchanged by it."""
    effect = CATALOG["custom_transfer"](
        {"k": 0.7}, target=target, numerator=[1.0], denominator=[0.03, 1.0], delay_s=0.01
    )
    model = LateralModel(NAVION, (effect,))
    (derivative,) = _derivatives(model, ["custom_transfer.k"])
    side, _, channel = target.partition(":")
    acted = np.array([channel in (OUTPUTS[i], "delta_a") for i in range(len(OUTPUTS))])
    np.testing.assert_allclose(derivative[acted], 1.0 / 0.7, rtol=1e-10)  # the contour: ~1e-12
    np.testing.assert_allclose(derivative[~acted], 0.0, atol=1e-10)

"""Every catalog effect: declared parameters, documentation, and an ``apply`` that is
holomorphic in its parameters and broadcasts batches of them (the contract of
``LateralModel.response(s, values)`` used by complex-step Jacobians and batched fits)."""

import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG, SEED_UNSTEADY, Effect
from app.physics.model import LateralModel

EXAMPLE_SETTINGS = {
    "custom_transfer": {"target": "Cn_beta", "numerator": [0.02, 0.1], "denominator": [1.0, 4.0],
                        "delay_s": 0.02},
    "tabulated_indicial": {"replaces_term": "tail_sideforce", "time_s": [0.0, 0.01, 0.03, 0.1],
                           "value": [-1.8, -1.95, -2.05, -2.08]},
}  # fmt: skip
"""Settings for the effects that need data; the other effects take none."""

REAL_S = np.array([0.3, 2.0, 9.0]) + 0j  # rad/s: the response is real here for real values
AXIS_S = 1j * np.array([0.5, 4.9, 20.0])  # rad/s
COMPLEX_STEP = 1e-30
STEP_TOLERANCE = 1e-5  # relative to the largest derivative of a channel


def _effect(name: str) -> Effect:
    return CATALOG[name](**EXAMPLE_SETTINGS.get(name, {}))


PARAMETERS = [(name, p.name) for name, cls in CATALOG.items() for p in cls.parameters]


def test_catalog_holds_the_issue_effects_by_name():
    assert set(CATALOG) == {
        "unsteady_sidewash", "unsteady_tail_sideforce", "wing_body_sideforce",
        "inertia_coupling", "actuator_lag", "time_delay", "sideslip_vane_lag",
        "aileron_sideforce", "sideslip_rate_derivatives", "custom_transfer",
        "tabulated_indicial",
    }  # fmt: skip
    assert all(cls.name == name for name, cls in CATALOG.items())


@pytest.mark.parametrize("name", sorted(set(CATALOG) - set(SEED_UNSTEADY)))
def test_effect_is_documented_with_units_and_bounds(name):
    cls = CATALOG[name]

    assert cls.description and "\n" not in cls.description and len(cls.description) <= 100
    assert all(section in (cls.__doc__ or "") for section in ("Notes", "References"))
    for p in cls.parameters:
        assert p.unit and p.description
        assert p.lower <= p.default <= p.upper and p.lower < p.upper


def _derivative_error(model: LateralModel, name: str, param: str, s, along_imaginary):
    """Largest gap between the derivative along ``value + i h`` and along ``value + h``, at the
    parameter's value in ``model``; ``h`` is a millionth of the parameter's physical range."""
    p = next(p for p in CATALOG[name].parameters if p.name == param)
    h = 1e-6 * (p.upper - p.lower)
    full = f"{name}.{param}"
    value = model.parameter_values()[full]
    real_step = model.response(s, {full: value + h}) - model.response(s, {full: value - h})
    real_step = real_step / (2 * h)
    if along_imaginary:
        imaginary = model.response(s, {full: value + COMPLEX_STEP * 1j}).imag / COMPLEX_STEP
        real_step = real_step.real
    else:
        up, down = (model.response(s, {full: value + k * h * 1j}) for k in (1, -1))
        imaginary = (up - down) / (2j * h)
    scale = np.max(np.abs(real_step), axis=-1, keepdims=True)
    return np.max(np.abs(imaginary - real_step) / np.where(scale > 0, scale, 1.0))


@pytest.mark.parametrize(("name", "param"), PARAMETERS)
def test_complex_step_matches_finite_difference_at_real_s(name, param):
    """At real ``s`` the response is real, so ``Im f(v + i h) / h`` is ``df/dv`` exactly when
    ``apply`` is holomorphic in the parameter (no abs, real part or float of it)."""
    model = LateralModel(NAVION, (_effect(name),))
    assert np.max(np.abs(model.response(REAL_S).imag)) < 1e-12

    assert _derivative_error(model, name, param, REAL_S, True) < STEP_TOLERANCE


@pytest.mark.parametrize(("name", "param"), PARAMETERS)
def test_imaginary_and_real_parameter_steps_agree_on_the_frequency_axis(name, param):
    """Cauchy-Riemann at ``s = j omega``: the derivative does not depend on the direction."""
    model = LateralModel(NAVION, (_effect(name),))

    assert _derivative_error(model, name, param, AXIS_S, False) < STEP_TOLERANCE


@pytest.mark.parametrize(("name", "param"), PARAMETERS)
def test_a_column_of_parameter_values_broadcasts_against_s(name, param):
    cls = CATALOG[name]
    p = next(p for p in cls.parameters if p.name == param)
    batch = np.array([[p.default], [0.5 * (p.default + p.upper)]])
    model = LateralModel(NAVION, (_effect(name),))
    full = f"{name}.{param}"

    got = model.response(AXIS_S, {full: batch})

    assert got.shape == (5, 2, 2, AXIS_S.size)
    for row, value in enumerate(batch[:, 0]):
        np.testing.assert_allclose(got[:, :, row], model.response(AXIS_S, {full: value}),
                                   rtol=1e-13)  # fmt: skip

"""The exact state space against the model's frequency response, through python-control."""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.channels import INPUTS, OUTPUTS
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.errors import NotRationalError
from app.physics.model import LateralModel
from app.physics.state_space import realise, split_filters

OMEGA = np.logspace(-2, 2, 200)  # rad/s
AIRCRAFT = NAVION.with_values(Cy_dr=0.1, Cl_dr=0.01, Cn_dr=-0.07)
CUSTOM_SENSOR = CATALOG["custom_transfer"](
    {"k": 2.0}, target="output:r", numerator=[1.0, 3.0], denominator=[1.0, 2.0, 5.0]
)
MODELS = {
    "steady": (),
    "constant effects": (
        CATALOG["wing_body_sideforce"](),
        CATALOG["inertia_coupling"]({"dIxz": 50.0}),
    ),
    "lags": (CATALOG["actuator_lag"](), CATALOG["sideslip_vane_lag"]()),
    "custom sensor": (CUSTOM_SENSOR, CATALOG["actuator_lag"]({"tau": 0.0})),
    "beta' derivatives": (CATALOG["sideslip_rate_derivatives"](), CATALOG["sideslip_vane_lag"]()),
}


def relative_error(response: np.ndarray, reference: np.ndarray) -> float:
    """Largest error over frequency of each pair, a fraction of the pair's largest magnitude."""
    scale = np.max(np.abs(reference), axis=-1, keepdims=True)
    return float(np.max(np.abs(response - reference) / np.where(scale > 0, scale, 1.0)))


@pytest.mark.parametrize("effects", list(MODELS.values()), ids=list(MODELS))
def test_python_control_reproduces_the_model_response(effects):
    model = LateralModel(AIRCRAFT, effects)
    system = realise(model)
    ss = control.ss(system.A, system.B, system.C, system.D)
    response = control.frequency_response(ss, OMEGA).frdata
    assert relative_error(response, model.frequency_response(OMEGA)) < 1e-9
    assert len(system.states) == system.A.shape[0]


def test_a_delay_is_kept_apart_per_input():
    model = LateralModel(
        AIRCRAFT, (CATALOG["time_delay"]({"tau": 0.04}), CATALOG["actuator_lag"]())
    )
    system = realise(model)
    assert system.input_delay_s == (0.04, 0.04)
    assert system.output_delay_s == (0.0,) * 5
    assert relative_error(system.response(1j * OMEGA), model.frequency_response(OMEGA)) < 1e-9


CHANNEL_EFFECTS = (
    CATALOG["actuator_lag"](), CATALOG["sideslip_vane_lag"](), CATALOG["time_delay"](),
    CUSTOM_SENSOR,
    CATALOG["custom_transfer"](target="input:delta_r", numerator=[4.0], denominator=[1.0, 4.0],
                               delay_s=0.02),
)  # fmt: skip


@pytest.mark.parametrize("effect", CHANNEL_EFFECTS, ids=lambda e: e.name)
def test_a_channel_filter_is_what_its_effect_multiplies_the_response_by(effect):
    s = 1j * OMEGA
    model = LateralModel(AIRCRAFT, (effect,))
    airframe, filters = split_filters(model)
    expected = airframe.response(s)
    for channel, terms in filters.items():
        side, _, name = channel.partition(":")
        for term in terms:
            gain = np.polyval(term.numerator, s) / np.polyval(term.denominator, s)
            gain = gain * np.exp(-s * term.delay_s)
            if side == "input":
                expected[:, INPUTS.index(name)] *= gain
            else:
                expected[OUTPUTS.index(name)] *= gain
    assert relative_error(model.response(s), expected) < 1e-12


@pytest.mark.parametrize("names", [SEED_UNSTEADY, ("unsteady_tail_sideforce",)])
def test_an_airframe_term_that_depends_on_frequency_has_no_exact_state_space(names):
    model = LateralModel(AIRCRAFT, (CATALOG["actuator_lag"](), *(CATALOG[n]() for n in names)))
    with pytest.raises(NotRationalError, match=f"effect '{names[0]}' makes the airframe") as err:
        realise(model)
    assert err.value.field == names[0]

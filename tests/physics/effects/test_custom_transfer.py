"""``custom_transfer`` against the steady aircraft augmented by a realisation of the term.

The term ``k N(s) / D(s)`` is realised by python-control (``ss(tf(k N, D))``) and wired into
the seed's steady matrices by hand: its input is the target's motion variable (``beta``,
``p bw / 2V``, ``r bw / 2V`` or ``delta_a``), its output a coefficient added to the target's
equation (seed eqs. 7-9). A delay is applied analytically.
"""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects.custom_transfer import CustomTransfer
from app.physics.errors import ParameterError
from app.physics.model import LateralModel

RELATIVE_TOLERANCE = 1e-10  # every channel and frequency
ROW = {"Cy": (0, "y"), "Cl": (1, "l"), "Cn": (2, "n")}  # equation and its scale
STATE = {"beta": 0, "p": 1, "r": 2}

CASES = [
    ("Cn_beta", 1.0, [0.5, 3.0], [1.0, 4.0, 20.0], True),
    ("Cl_p", -2.0, [2.0], [0.1, 1.0], True),
    ("Cy_r", 0.7, [1.0, 0.0, 3.0], [1.0, 2.0, 5.0, 4.0], True),
    ("Cl_beta", 1.5, [0.02, 0.0, 0.0, 0.0, 0.1], [1.0, 6.0, 17.0, 24.0, 16.0], True),
    ("Cn_da", 1.0, [0.01, 0.0], [1.0, 10.0], True),
    ("Cn_beta", 0.3, [0.2], [1.0, -2.0], False),
]


def _augmented(A, B, scales, target, k, numerator, denominator):
    """The steady ``(A, B)`` with the term's states appended; outputs the four states."""
    term = control.ss(control.tf(np.multiply(k, numerator), denominator))
    Ah, Bh, Ch, Dh = (np.atleast_2d(m) for m in (term.A, term.B, term.C, term.D))
    axis, variable = target.split("_")
    row, scale_name = ROW[axis]
    scale = scales[scale_name]
    n = Ah.shape[0]
    A_aug = np.zeros((4 + n, 4 + n))
    B_aug = np.zeros((4 + n, 1))
    A_aug[:4, :4], B_aug[:4, 0], A_aug[4:, 4:] = A, B, Ah
    A_aug[row, 4:] += scale * Ch[0]
    if variable == "da":
        B_aug[row, 0] += scale * Dh[0, 0]
        B_aug[4:, 0] = Bh[:, 0]
    else:
        column = STATE[variable]
        factor = 1.0 if variable == "beta" else scales["half_span_time"]
        A_aug[row, column] += scale * Dh[0, 0] * factor
        A_aug[4:, column] = Bh[:, 0] * factor
    outputs = np.hstack([np.eye(4), np.zeros((4, n))])
    return control.ss(A_aug, B_aug, outputs, np.zeros((4, 1)))


def _settings(target, numerator, denominator, stable=True, **more):
    return {"target": target, "numerator": numerator, "denominator": denominator,
            "stable": stable, **more}  # fmt: skip


@pytest.mark.parametrize(("target", "k", "numerator", "denominator", "stable"), CASES)
def test_custom_transfer_matches_the_augmented_state_space(
    target, k, numerator, denominator, stable, omega, navion_numbers, navion_steady_matrices,
    coefficient_scales, control_response, worst_relative_error,
):  # fmt: skip
    A, B = navion_steady_matrices
    system = _augmented(A, B, coefficient_scales(navion_numbers), target, k, numerator,
                        denominator)  # fmt: skip
    effect = CustomTransfer({"k": k}, **_settings(target, numerator, denominator, stable))

    got = LateralModel(NAVION, (effect,)).frequency_response(omega)[:4, 0]

    assert worst_relative_error(got, control_response(system, omega)) < RELATIVE_TOLERANCE


def test_delayed_control_term_adds_a_delayed_path(
    omega, navion_numbers, navion_steady_matrices, coefficient_scales, control_response,
    worst_relative_error,
):  # fmt: skip
    A, B = navion_steady_matrices
    scales = coefficient_scales(navion_numbers)
    delay, numerator, denominator = 0.08, [0.02], [0.05, 1.0]
    steady = control.ss(A, B[:, None], np.eye(4), np.zeros((4, 1)))
    into_yaw = control.ss(A, np.array([[0.0], [0.0], [scales["n"]], [0.0]]), np.eye(4), 0.0)
    path = into_yaw * control.tf(numerator, denominator)
    expected = control_response(steady, omega) + control_response(path, omega) * np.exp(
        -1j * omega * delay
    )
    effect = CustomTransfer(**_settings("Cn_da", numerator, denominator, delay_s=delay))

    got = LateralModel(NAVION, (effect,)).frequency_response(omega)[:4, 0]

    assert worst_relative_error(got, expected) < RELATIVE_TOLERANCE


def test_delayed_sideslip_term_matches_a_dense_solve(
    omega, navion_numbers, navion_steady_matrices, coefficient_scales, worst_relative_error
):
    A, B = navion_steady_matrices
    s = 1j * omega
    delay, numerator, denominator = 0.05, [0.3, 1.0], [1.0, 3.0, 9.0]
    term = np.polyval(numerator, s) / np.polyval(denominator, s) * np.exp(-s * delay)
    yaw_per_sideslip = np.zeros((4, 4))
    yaw_per_sideslip[2, 0] = coefficient_scales(navion_numbers)["n"]  # seed eq. 9, Cn_beta
    pairs = zip(s, term, strict=True)
    expected = np.stack(
        [np.linalg.solve(sk * np.eye(4) - A - tk * yaw_per_sideslip, B) for sk, tk in pairs], -1
    )
    effect = CustomTransfer(**_settings("Cn_beta", numerator, denominator, delay_s=delay))

    got = LateralModel(NAVION, (effect,)).frequency_response(omega)[:4, 0]

    assert worst_relative_error(got, expected) < RELATIVE_TOLERANCE


def test_settings_decide_rationality_and_dynamics():
    delayed = CustomTransfer(**_settings("Cl_beta", [1.0], [1.0, 2.0], delay_s=0.1))
    control_term = CustomTransfer(**_settings("Cl_da", [1.0], [1.0, 2.0]))

    assert (delayed.rational, delayed.changes_dynamics) == (False, True)
    assert (control_term.rational, control_term.changes_dynamics) == (True, False)
    assert (CustomTransfer.rational, CustomTransfer.changes_dynamics) == (True, True)


def test_with_values_keeps_the_settings():
    effect = CustomTransfer(**_settings("Cn_r", [1.0], [1.0, 2.0], delay_s=0.1))

    changed = effect.with_values({"k": 2.5})

    assert changed.values == {"k": 2.5}
    assert (changed.target, changed.delay_s) == ("Cn_r", 0.1)


def test_unstable_denominator_is_accepted_when_stability_is_not_required():
    effect = CustomTransfer(**_settings("Cn_beta", [1.0], [1.0, -3.0], stable=False))

    assert effect.denominator.tolist() == [1.0, -3.0]


BAD_SETTINGS = [
    ({"numerator": [1.0, 0.0, 0.0], "denominator": [1.0, 1.0]}, "numerator", "proper"),
    ({"denominator": [1.0, -1.0]}, "denominator", "right half-plane"),
    ({"denominator": [1.0, 0.0, 4.0], "stable": False}, "denominator", "imaginary axis"),
    ({"denominator": [1.0, 0.0]}, "denominator", "imaginary axis"),
    ({"denominator": [3.0]}, "denominator", "2 to 5"),
    ({"denominator": [1.0, 5.0, 10.0, 10.0, 5.0, 1.0]}, "denominator", "2 to 5"),
    ({"denominator": [0.0, 1.0, 2.0]}, "denominator", "leading"),
    ({"denominator": [1.0, float("inf")]}, "denominator", "finite"),
    ({"numerator": [float("nan")]}, "numerator", "finite"),
    ({"numerator": [0.0, 0.0]}, "numerator", "non-zero"),
    ({"numerator": ["one"]}, "numerator", "numbers"),
    ({"numerator": 1.0}, "numerator", "list"),
    ({"target": "Cn_q"}, "target", "Cn_beta"),
    ({"delay_s": -0.1}, "delay_s", r"\[0.0, 10.0\]"),
    ({"delay_s": float("nan")}, "delay_s", "must lie"),
    ({"delay_s": "soon"}, "delay_s", "number"),
    ({"stable": "yes"}, "stable", "true or false"),
    ({"gain": 2.0}, "gain", "unknown setting"),
]


@pytest.mark.parametrize(("change", "field", "message"), BAD_SETTINGS)
def test_bad_settings_raise_parameter_error_naming_the_field(change, field, message):
    settings = {**_settings("Cn_beta", [1.0], [1.0, 2.0]), **change}

    with pytest.raises(ParameterError, match=message) as error:
        CustomTransfer(**settings)

    assert error.value.field == f"custom_transfer.{field}"


@pytest.mark.parametrize("missing", ["target", "numerator", "denominator"])
def test_missing_setting_is_named(missing):
    settings = _settings("Cn_beta", [1.0], [1.0, 2.0])
    del settings[missing]

    with pytest.raises(ParameterError, match="required") as error:
        CustomTransfer(**settings)

    assert error.value.field == f"custom_transfer.{missing}"


def test_gain_outside_its_bounds_is_rejected():
    with pytest.raises(ParameterError, match="bounds") as error:
        CustomTransfer({"k": 1e3}, **_settings("Cn_beta", [1.0], [1.0, 2.0]))

    assert error.value.field == "custom_transfer.k"


# -- channel targets: a sensor (output) or an actuator (input) ---------------------------------

RUDDER = NAVION.with_values(Cy_dr=0.1, Cl_dr=0.01, Cn_dr=-0.07)
"""The Navion with rudder derivatives, so that every pair of the response is non-zero."""


def test_output_target_multiplies_that_output_and_leaves_the_others_unchanged(omega):
    tau = 0.03
    base = LateralModel(RUDDER).frequency_response(omega)
    effect = CustomTransfer(**_settings("output:p", [1.0], [tau, 1.0]))

    got = LateralModel(RUDDER, (effect,)).frequency_response(omega)

    lag = 1.0 / (tau * 1j * omega + 1.0)
    np.testing.assert_allclose(got[1], base[1] * lag, rtol=1e-13, atol=0.0)
    np.testing.assert_array_equal(np.delete(got, 1, axis=0), np.delete(base, 1, axis=0))


def test_input_target_multiplies_every_output_of_that_input_only(omega):
    k, delay = 0.8, 0.04
    base = LateralModel(RUDDER).frequency_response(omega)
    effect = CustomTransfer({"k": k}, **_settings("input:delta_a", [1.0], [1.0], delay_s=delay))

    got = LateralModel(RUDDER, (effect,)).frequency_response(omega)

    gain = k * np.exp(-1j * omega * delay)
    np.testing.assert_allclose(got[:, 0], base[:, 0] * gain, rtol=1e-13, atol=0.0)
    np.testing.assert_array_equal(got[:, 1], base[:, 1])


def test_channel_target_moves_no_mode_and_allows_a_constant_denominator():
    sensor = CustomTransfer(**_settings("output:ay", [2.0], [4.0]))
    lead_lag = CustomTransfer(**_settings("input:delta_r", [0.1, 1.0], [0.02, 1.0]))

    assert (sensor.rational, sensor.changes_dynamics) == (True, False)
    assert lead_lag.changes_dynamics is False
    assert sensor.denominator.tolist() == [4.0]


BAD_CHANNEL_SETTINGS = [
    ({"target": "output:q"}, "target", "output:p"),
    ({"target": "input:delta_e"}, "target", "input:delta_a"),
    ({"target": "p"}, "target", "output:p"),
    ({"numerator": [1.0, 0.0], "denominator": [1.0]}, "numerator", "proper"),
    ({"denominator": []}, "denominator", "1 to 5"),
    ({"denominator": [0.0]}, "denominator", "leading"),
    ({"denominator": [-0.03, 1.0]}, "denominator", "right half-plane"),
]


@pytest.mark.parametrize(("change", "field", "message"), BAD_CHANNEL_SETTINGS)
def test_bad_channel_settings_raise_parameter_error_naming_the_field(change, field, message):
    settings = {**_settings("output:p", [1.0], [0.03, 1.0]), **change}

    with pytest.raises(ParameterError, match=message) as error:
        CustomTransfer(**settings)

    assert error.value.field == f"custom_transfer.{field}"

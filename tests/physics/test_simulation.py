"""The time response against independent references: ``scipy.signal.lsim`` of state spaces
built by hand in the tests (the steady model, lags in series, the descriptor form of
``beta'`` derivatives), exact shifts for delays, and the zero-frequency response for the steady
state after a step."""

import numpy as np
import pytest
from scipy import signal

from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel
from app.physics.modes import fastest_growth, modes
from app.physics.simulation import (
    EXACT_ERROR,
    INTERPOLATION_TOLERANCE,
    OVERSAMPLING,
    exact_response,
    fft_responses,
    reference_state_space,
    simulate,
)

DT = 0.02  # s: 50 Hz, a common flight-test rate
T = np.arange(0.0, 30.0, DT)
AIRCRAFT = NAVION.with_values(Cy_dr=0.1, Cl_dr=0.01, Cn_dr=-0.07)  # the seed's has no rudder
FFT_BOUND = 1e-4
"""The FFT method's stated error on these signals, a fraction of each output's RMS (its error
against references is about 3e-6 on the seed's unsteady model at 50 Hz)."""


def three_two_one_one(t: np.ndarray, start: float = 1.0, unit: float = 0.5) -> np.ndarray:
    """A 3-2-1-1 of 0.05 rad: pulses of 3, 2, 1 and 1 ``unit`` seconds of alternating sign."""
    u = np.zeros_like(t)
    edge = start
    for length, sign in ((3, 1.0), (2, -1.0), (1, 1.0), (1, -1.0)):
        u[(t >= edge - 1e-9) & (t < edge + length * unit - 1e-9)] = 0.05 * sign
        edge += length * unit
    return u


def doublet(t: np.ndarray, start: float = 1.0, width: float = 1.0) -> np.ndarray:
    """A doublet of 0.05 rad, ``width`` seconds each way."""
    return 0.05 * (((t >= start) & (t < start + width)) * 1.0
                   - ((t >= start + width) & (t < start + 2 * width)))  # fmt: skip


def chirp(t: np.ndarray) -> np.ndarray:
    """A 0.03 rad chirp from 0.3 to 12 rad/s over 20 s, then trim."""
    return 0.03 * signal.chirp(t, 0.3 / (2 * np.pi), 20.0, 12 / (2 * np.pi), phi=-90) * (t < 20)


SIGNALS = {
    "3211": np.stack([three_two_one_one(T), doublet(T, start=8.0)]),
    "doublet": np.stack([doublet(T), doublet(T, start=5.0, width=0.5)]),
    "chirp": np.stack([chirp(T), 0.5 * chirp(T[::-1])]),
}


def relative(y: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """RMS error of each output, a fraction of the reference's RMS."""
    return np.sqrt(np.mean((y - reference) ** 2, axis=1) / np.mean(reference**2, axis=1))


def lsim(A, B, C, D, u: np.ndarray, hold: str = "zoh", t: np.ndarray = T) -> np.ndarray:
    """``scipy.signal.lsim`` from zero state, ``(outputs, n)``."""
    _, y, _ = signal.lsim((A, B, C, D), u.T, t, interp=hold == "foh")
    return y.T


def steady_matrices(model: LateralModel) -> tuple[np.ndarray, ...]:
    return tuple(np.real(m) for m in model.state_space(0.0))


def tail_lag_state_space() -> tuple[np.ndarray, ...]:
    """``(A, B, C, D)`` of the seed's eq. 14 tail written out with its one lag state:
    ``Cy_v = Cyv (1 - dsigma) [(1 - y) beta + y w]``, ``w = a / (s + a) beta``, ``a = 2 z V /
    cv`` (``y = 0.151``, ``z = 0.68``). The tail's share of the beta column of A and C is the
    steady model's less that of the aircraft without a tail side force."""
    y, z = 0.151, 0.68
    a = 2 * z * AIRCRAFT.V / AIRCRAFT.tail_chord
    A0, B0, C0, D0 = steady_matrices(LateralModel(AIRCRAFT))
    A_none, _, C_none, _ = steady_matrices(LateralModel(AIRCRAFT.with_values(Cy_beta_v=0.0)))
    tail_a, tail_c = A0[:, 0] - A_none[:, 0], C0[:, 0] - C_none[:, 0]
    A = np.zeros((5, 5))
    A[:4, :4] = A0
    A[:4, 0] -= y * tail_a
    A[:4, 4] = y * tail_a
    A[4, 0], A[4, 4] = a, -a
    C = np.hstack([C0, (y * tail_c)[:, None]])
    C[:, 0] -= y * tail_c
    return A, np.vstack([B0, np.zeros((1, 2))]), C, D0


@pytest.mark.parametrize("hold", ["zoh", "foh"])
@pytest.mark.parametrize("name", list(SIGNALS))
def test_steady_model_matches_lsim(name, hold):
    model = LateralModel(AIRCRAFT)
    result = simulate(model, DT, SIGNALS[name], hold=hold)
    assert result.method == "exact"
    reference = lsim(*steady_matrices(model), SIGNALS[name], hold)
    assert np.all(relative(result.outputs, reference) < EXACT_ERROR)


def test_the_navion_spiral_diverges_and_the_exact_method_follows_it():
    model = LateralModel(AIRCRAFT)
    A = steady_matrices(model)[0]
    assert np.max(np.linalg.eigvals(A).real) > 0  # the seed's Navion: a slow divergent spiral
    t = np.arange(0.0, 200.0, DT)
    u = np.stack([doublet(t), np.zeros_like(t)])
    result = simulate(model, DT, u)
    reference = lsim(*steady_matrices(model), u, t=t)
    assert abs(reference[3, -1]) > 5 * abs(reference[3, t.size // 2])  # e^(0.026 * 100 s)
    assert np.all(relative(result.outputs, reference) < EXACT_ERROR)


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_actuator_and_vane_lags_match_lsim_of_the_series_connection(hold):
    tau_a, tau_v = 0.08, 0.03
    model = LateralModel(AIRCRAFT, (CATALOG["actuator_lag"]({"tau": tau_a}),
                                    CATALOG["sideslip_vane_lag"]({"tau": tau_v})))  # fmt: skip
    A, B, C, D = steady_matrices(LateralModel(AIRCRAFT))
    # states [beta, p, r, phi, surface, vane]: surface' = (da - surface) / tau_a,
    # vane' = (beta - vane) / tau_v; the airframe sees the surface and the rudder.
    As = np.zeros((6, 6))
    As[:4, :4], As[:4, 4] = A, B[:, 0]
    As[4, 4] = -1 / tau_a
    As[5, 0], As[5, 5] = 1 / tau_v, -1 / tau_v
    Bs = np.zeros((6, 2))
    Bs[:4, 1], Bs[4, 0] = B[:, 1], 1 / tau_a
    Cs = np.zeros((5, 6))
    Cs[:, :4], Cs[:, 4] = C, D[:, 0]
    Cs[0] = 0.0
    Cs[0, 5] = 1.0
    Ds = np.zeros((5, 2))
    Ds[1:, 1] = D[1:, 1]
    u = SIGNALS["3211"]
    result = simulate(model, DT, u, hold=hold)
    assert result.method == "exact"
    assert np.all(relative(result.outputs, lsim(As, Bs, Cs, Ds, u, hold)) < EXACT_ERROR)


def test_a_delay_of_whole_samples_shifts_the_steady_response_exactly():
    delay = 7  # samples
    model = LateralModel(AIRCRAFT, (CATALOG["time_delay"]({"tau": delay * DT}),))
    u = SIGNALS["doublet"]
    result = simulate(model, DT, u)
    assert result.method == "exact"
    undelayed = simulate(LateralModel(AIRCRAFT), DT, u).outputs
    np.testing.assert_array_equal(result.outputs[:, :delay], 0.0)
    np.testing.assert_allclose(result.outputs[:, delay:], undelayed[:, :-delay], rtol=0, atol=0)


@pytest.mark.parametrize("hold", ["zoh", "foh"])
@pytest.mark.parametrize("name", list(SIGNALS))
def test_a_delay_of_a_fraction_of_a_sample_is_exact(name, hold):
    delay = 3.5 * DT  # an actuator delay of 3.5 samples: split steps
    model = LateralModel(AIRCRAFT, (CATALOG["time_delay"]({"tau": delay}),))
    u = SIGNALS[name]
    result = simulate(model, DT, u, hold=hold)
    assert result.method == "exact"
    # The undelayed response on a grid of half the step, which holds the input exactly (ZOH:
    # each sample twice; FOH: the midpoints on the lines), shifted by 7 half steps.
    fine_t = np.arange(2 * T.size - 1) * DT / 2
    if hold == "zoh":
        fine_u = np.repeat(u, 2, axis=1)[:, : fine_t.size]
    else:
        fine_u = np.stack([np.interp(fine_t, T, row) for row in u])
    reference = lsim(*steady_matrices(LateralModel(AIRCRAFT)), fine_u, hold, t=fine_t)
    shifted = np.concatenate([np.zeros((5, 7)), reference[:, :-7]], axis=1)[:, ::2]
    assert np.all(relative(result.outputs, shifted) < EXACT_ERROR)


def test_an_output_delay_acts_on_its_output_only():
    sensor = CATALOG["custom_transfer"](target="output:p", numerator=[1.0], denominator=[1.0],
                                        delay_s=0.3 * DT)  # fmt: skip
    model = LateralModel(AIRCRAFT, (sensor,))
    u = SIGNALS["3211"]
    delayed = simulate(model, DT, u).outputs
    plain = simulate(LateralModel(AIRCRAFT), DT, u).outputs
    np.testing.assert_array_equal(np.delete(delayed, 1, axis=0), np.delete(plain, 1, axis=0))
    assert 0 < relative(delayed[1:2], plain[1:2])[0] < 0.1


def test_beta_dot_derivatives_match_lsim_of_the_descriptor_form_exactly():
    model = LateralModel(AIRCRAFT, (CATALOG["sideslip_rate_derivatives"](),))
    # A(s) = A0 + s A1, C(s) = C0 + s C1: (I - A1) x' = A0 x + B u, y = C0 x + C1 x' + D u.
    A0, B, C0, D = steady_matrices(model)
    A1 = np.real(model.state_space(1.0)[0]) - A0
    C1 = np.real(model.state_space(1.0)[2]) - C0
    E = np.linalg.inv(np.eye(4) - A1)
    A, Bx = E @ A0, E @ B
    reference = lsim(A, Bx, C0 + C1 @ A, D + C1 @ Bx, SIGNALS["3211"])
    result = simulate(model, DT, SIGNALS["3211"])
    assert result.method == "exact"
    assert np.all(relative(result.outputs, reference) < EXACT_ERROR)


@pytest.mark.parametrize("hold", ["zoh", "foh"])
@pytest.mark.parametrize("name", list(SIGNALS))
def test_the_seed_tail_lag_by_fft_matches_lsim_of_its_lag_state(name, hold):
    model = LateralModel(AIRCRAFT, (CATALOG["unsteady_tail_sideforce"](),))
    reference = lsim(*tail_lag_state_space(), SIGNALS[name], hold)
    result = simulate(model, DT, SIGNALS[name], hold=hold)
    assert result.method == "fft"
    error = relative(result.outputs, reference)
    assert np.all(error < result.relative_error)
    assert np.all(result.relative_error < FFT_BOUND)


@pytest.mark.parametrize("hold", ["zoh", "foh"])
@pytest.mark.parametrize("name", list(SIGNALS))
def test_the_unsteady_fft_converges_to_within_its_stated_error(name, hold):
    model = LateralModel(AIRCRAFT, tuple(CATALOG[effect]() for effect in SEED_UNSTEADY))
    u = SIGNALS[name]
    result = simulate(model, DT, u, hold=hold)
    assert result.method == "fft"
    assert np.all(result.relative_error < FFT_BOUND)
    # Against the same convolution with four times finer oversampling (its error is a 64th,
    # or for ay a quarter: the seed's singular sidewash makes it fall as the fine step), its
    # spectrum evaluated at every frequency (no interpolation).
    reference, exact = reference_state_space(model, DT)
    assert not exact
    convolution = fft_responses(
        lambda s: model.response(s) - reference.response(s), DT, u, hold, (4 * OVERSAMPLING,),
        0.1, tolerance=0.0,
    )  # fmt: skip
    finer = exact_response(reference, DT, u, hold) + convolution.responses[0]
    error = relative(result.outputs, finer)
    assert np.all(error < result.relative_error)
    # The unsteady terms matter far more than that.
    steady = simulate(LateralModel(AIRCRAFT), DT, u).outputs
    assert np.all(relative(steady, finer) > 50 * result.relative_error)


def rms(y: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(y**2, axis=1))


def tail_table(t_end: float) -> object:
    """The seed's tail side force (eq. 2) as a table to ``t_end`` (61 samples), with a kink
    between samples: its transform oscillates in frequency with period ``2 pi / t``."""
    a = 2 * 0.68 * AIRCRAFT.V / AIRCRAFT.tail_chord
    t = np.linspace(0.0, t_end, 61)
    value = AIRCRAFT.Cy_beta_v * (1 - 0.151 * np.exp(-a * t) + 0.02 * (t > t_end / 3))
    return CATALOG["tabulated_indicial"](replaces_term="tail_sideforce", time_s=t, value=value)


INTERPOLATED_MODELS = {
    # the seed's sidewash and a tabulated tail, behind a 0.3 s delay of both inputs and a
    # 2.5 s delay of the roll-rate sensor (periods of 21 and 2.5 rad/s in frequency)
    "delays": (
        CATALOG["unsteady_sidewash"](),
        tail_table(0.3),
        CATALOG["time_delay"]({"tau": 0.3}),
        CATALOG["custom_transfer"](target="output:p", numerator=[1.0], denominator=[1.0],
                                   delay_s=2.5),
    ),
    # a tail table as long as most of the record: its transform oscillates every 2.4 bins of
    # the FFT, which no interpolation resolves (every frequency is evaluated)
    "long table": (CATALOG["unsteady_sidewash"](), tail_table(25.0)),
}  # fmt: skip


@pytest.mark.parametrize("hold", ["zoh", "foh"])
@pytest.mark.parametrize("effects", list(INTERPOLATED_MODELS))
def test_the_interpolated_spectrum_is_within_its_estimated_error(effects, hold):
    model = LateralModel(AIRCRAFT, INTERPOLATED_MODELS[effects])
    u = SIGNALS["chirp"] + SIGNALS["3211"]
    reference, exact = reference_state_space(model, DT)
    assert not exact and reference.delayed == (effects == "delays")
    growth = fastest_growth(model) + 0.1
    arguments = (lambda s: model.response(s) - reference.response(s), DT, u, hold)
    delays = (reference.output_delay_s, reference.input_delay_s)
    (evaluated,) = fft_responses(*arguments, (OVERSAMPLING,), growth, tolerance=0.0).responses
    scale = rms(exact_response(reference, DT, u, hold) + evaluated)
    # Against every frequency evaluated (the delays kept in), the interpolation's error is
    # within twice its estimate (the bound simulate states: the estimate is about the error
    # where the stride misses a feature), at the default tolerance and at a loose one.
    for tolerance, largest in ((INTERPOLATION_TOLERANCE, 3e-9), (1e-5, 1e-3)):
        convolution = fft_responses(
            *arguments, (OVERSAMPLING,), growth, delays=delays, tolerance=tolerance
        )
        error = rms(convolution.responses[0] - evaluated) / scale
        estimate = rms(convolution.interpolation_error) / scale
        assert np.all(estimate < largest)
        assert np.all(error <= 2 * estimate)
    # The simulation's stated error covers its error against four times the oversampling,
    # every frequency evaluated.
    result = simulate(model, DT, u, hold=hold)
    assert result.method == "fft"
    (finer,) = fft_responses(*arguments, (4 * OVERSAMPLING,), growth, tolerance=0.0).responses
    error = relative(result.outputs, exact_response(reference, DT, u, hold) + finer)
    assert np.all(error < result.relative_error)
    assert np.all(result.relative_error < FFT_BOUND)


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_a_first_sample_off_trim_is_a_step_there_for_the_fft(hold):
    # As test_the_seed_tail_lag_by_fft_matches_lsim_of_its_lag_state, with inputs that start
    # away from trim: the FOH's line starts at the first sample (nothing before it).
    model = LateralModel(AIRCRAFT, (CATALOG["unsteady_tail_sideforce"](),))
    u = np.stack([0.05 * np.cos(T), 0.02 * (1 + np.sin(3 * T))])
    result = simulate(model, DT, u, hold=hold)
    assert result.method == "fft"
    error = relative(result.outputs, lsim(*tail_lag_state_space(), u, hold))
    assert np.all(error < result.relative_error)
    assert np.all(result.relative_error < FFT_BOUND)


@pytest.mark.parametrize("effects", [(), SEED_UNSTEADY])
def test_the_steady_state_after_a_step_is_the_zero_frequency_response(effects):
    # More dihedral and yaw damping: a convergent spiral (time constant 36 s).
    aircraft = AIRCRAFT.with_values(Cl_beta_wf=-0.2, Cn_r=-0.2)
    model = LateralModel(aircraft, tuple(CATALOG[name]() for name in effects))
    t = np.arange(0.0, 600.0, 0.05)
    u = np.stack([np.ones_like(t) * 0.01, np.ones_like(t) * -0.02])
    result = simulate(model, 0.05, u)
    static = model.response(np.array([1e-10]))[..., 0].real @ u[:, -1]
    # The seed's singular sidewash term (eq. 1) dies out only as 2 F cw / (V t): 2.5e-5 of the
    # sidewash at 600 s, which leaves the unsteady model's response 1e-4 to 1e-3 from static.
    rtol = 1e-3 if effects else 1e-6
    atol = rtol * np.max(np.abs(static))  # p tends to 0
    np.testing.assert_allclose(result.outputs[:, -1], static, rtol=rtol, atol=atol)


def test_simulate_refuses_inputs_of_the_wrong_shape_and_an_unknown_hold():
    model = LateralModel(AIRCRAFT)
    with pytest.raises(PhysicsError, match=r"shape \(2, n\)"):
        simulate(model, DT, np.zeros((3, 10)))
    with pytest.raises(PhysicsError, match="hold='cubic' must be one of"):
        simulate(model, DT, np.zeros((2, 10)), hold="cubic")


def test_a_divergence_the_modes_miss_sets_the_damping_of_the_fft():
    # A tabulated sidewash that reaches the sideslip (1 rad/rad) leaves the tail no directional
    # stability: a divergence at +3.196/s that no mode refined from the steady aircraft finds.
    sidewash = CATALOG["tabulated_indicial"](
        replaces_term="sidewash", time_s=[0.0, 0.05, 0.1, 0.3, 1.0],
        value=[0.3, 0.6, 0.8, 0.95, 1.0],
    )  # fmt: skip
    model = LateralModel(NAVION, (sidewash,))
    assert max(m.eigenvalue.real for m in modes(model)) < 0.1
    assert fastest_growth(model) == pytest.approx(3.1959, abs=2e-3)
    t = np.arange(0.0, 6.0, DT)
    u = np.stack([doublet(t, start=0.5, width=0.5), np.zeros_like(t)])
    result = simulate(model, DT, u)
    assert result.method == "fft"
    growth = np.diff(np.log(np.abs(result.outputs[0, -50:]))) / DT
    np.testing.assert_allclose(growth, 3.1959, rtol=1e-3)
    assert np.all(result.relative_error < FFT_BOUND)


def test_a_response_that_overflows_is_refused():
    sidewash = CATALOG["tabulated_indicial"](
        replaces_term="sidewash", time_s=[0.0, 0.05, 0.1, 0.3, 1.0],
        value=[0.3, 0.6, 0.8, 0.95, 1.0],
    )  # fmt: skip
    t = np.arange(0.0, 400.0, 0.1)  # e^(3.2 x 400) overflows
    u = np.stack([doublet(t), np.zeros_like(t)])
    with pytest.raises(PhysicsError, match="the response overflows .* diverges too fast") as err:
        simulate(LateralModel(NAVION, (sidewash,)), 0.1, u)
    assert err.value.field == "model"

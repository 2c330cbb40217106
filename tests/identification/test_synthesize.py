"""Synthetic data against independent references: python-control time simulation of the seed's
steady state space (typed here from seed eqs. 5-13), MODEL.md's unsteady reference table, and
the H1 random-error formula evaluated by hand."""

import control
import numpy as np
import pytest
from scipy import linalg
from scipy import signal as scipy_signal

from app.identification import signals, synthesize
from app.physics.aircraft import NAVION
from app.physics.channels import OUTPUTS, STATES
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.model import LateralModel

STEADY = LateralModel(NAVION)
UNSTEADY = LateralModel(NAVION, tuple(CATALOG[name]() for name in SEED_UNSTEADY))


def seed_steady_state_space() -> control.StateSpace:
    """Seed eqs. 5-13 with MODEL.md's Navion numbers, state and output ``[beta, p, r, phi]``."""
    m, Ix, Iz, b, cw, Sw, Sv, lv, Zv = 91.55, 1284.08, 3234.72, 33.38, 5.7, 184.0, 12.5, 17.13, 2.0
    V, rho, g = 240.0, 0.00205, 32.174
    qS = 0.5 * rho * V**2 * Sw  # lb
    rate = b / (2 * V)  # s: rates non-dimensional by bw / 2V
    cy_v = -2.08 * (1 + 0.1177)  # (Cy)_v per rad of sideslip: Cy_beta_v (1 - dsigma/dbeta)
    # d[Cy, Cl, Cn] / d[beta, p, r]
    dC = np.array([
        [Sv / Sw * cy_v, 4.7 * rate, 5.24 * rate],
        [-0.029 + Sv * Zv / (Sw * cw) * cy_v, -0.49 * rate, 0.11 * rate],
        [-0.229 - Sv * lv / (Sw * cw) * cy_v, -0.04 * rate, -0.09 * rate],
    ])  # fmt: skip
    scale = np.array([qS / (m * V), qS * b / Ix, qS * b / Iz])
    A = np.zeros((4, 4))
    A[:3, :3] = scale[:, None] * dC
    A[0, 2] -= 1.0
    A[0, 3] = g / V
    A[3, 1] = 1.0
    B = np.array([[0.0], [scale[1] * 0.154], [scale[2] * -0.004], [0.0]])
    return control.ss(A, B, np.eye(4), np.zeros((4, 1)))


def test_the_reference_state_space_has_the_seed_eigenvalues():
    eig = np.sort_complex(np.linalg.eigvals(seed_steady_state_space().A))
    expected = np.sort_complex([-9.2381, -0.5951 + 4.8559j, -0.5951 - 4.8559j, 0.0259])
    np.testing.assert_allclose(eig, expected, atol=1e-4)


def periodic_forced_response(
    sys: control.StateSpace, u: np.ndarray, sample_rate: float, upsample: int
) -> np.ndarray:
    """The second of two periods simulated by ``control.forced_response``, at the samples.

    The input between samples is the band-limited interpolant (``scipy.signal.resample``), on a
    grid ``upsample`` times finer so that forced_response's linear interpolation is accurate.
    The spiral mode is unstable, so no transient dies out: the simulation starts from the
    periodic initial state ``x0 = (I - expm(A P))^-1 x_P``, ``x_P`` the state after one period
    from rest.
    """
    n = u.size
    fine = scipy_signal.resample(u, n * upsample)
    dt = 1.0 / (sample_rate * upsample)
    period = n / sample_rate
    one = np.append(fine, fine[0])
    x_P = control.forced_response(sys, T=np.arange(one.size) * dt, U=one, X0=np.zeros(4)).states
    x0 = np.linalg.solve(np.eye(4) - linalg.expm(sys.A * period), x_P[:, -1])
    two = np.concatenate([fine, fine, fine[:1]])
    y = control.forced_response(sys, T=np.arange(two.size) * dt, U=two, X0=x0).outputs
    return y[:, n * upsample :: upsample][:, :n]


@pytest.mark.parametrize("kind", ["multisine", "chirp"])
def test_periodic_response_of_the_steady_model_matches_a_time_simulation(kind):
    make = signals.multisine if kind == "multisine" else signals.chirp
    u = make(0.02, (0.7, 8.0), 10.0, 20.0)
    x = synthesize.periodic_response(STEADY, u, 20.0)
    reference = periodic_forced_response(seed_steady_state_space(), u, 20.0, upsample=250)
    for name, got, want in zip(STATES, x[: len(STATES)], reference, strict=True):
        rms = np.sqrt(np.mean(want**2))
        assert np.max(np.abs(got - want)) < 1e-6 * rms, name


def test_periodic_response_of_the_unsteady_model_has_the_reference_frequency_response():
    """A 2 pi s period puts the harmonics at 1, 2, ... rad/s: MODEL.md's table frequencies."""
    n = 1000
    sample_rate = n / (2 * np.pi)
    u = signals.multisine(0.02, (1.0, 10.0), 2 * np.pi, sample_rate)
    x = synthesize.periodic_response(UNSTEADY, u, sample_rate)
    ratio = np.fft.rfft(x, axis=-1)[:, 1:11] / np.fft.rfft(u)[1:11]
    np.testing.assert_allclose(
        ratio, UNSTEADY.frequency_response(np.arange(1.0, 11.0))[:, 0], rtol=1e-9, atol=0
    )
    table = {  # omega rad/s, channel: unsteady dB, deg (MODEL.md)
        (1, "beta"): (-18.502, -2.37), (4, "beta"): (-7.605, 2.81), (5, "beta"): (0.147, -70.22),
        (10, "beta"): (-22.473, -150.96), (1, "p"): (12.808, -8.63), (5, "p"): (9.085, 10.32),
        (10, "p"): (10.239, -44.25), (1, "r"): (1.728, -53.43), (4, "r"): (8.163, -77.56),
        (5, "r"): (15.058, -159.35), (7, "r"): (-0.438, 116.21), (10, "r"): (-9.888, 93.02),
        (1, "phi"): (12.808, -98.63), (5, "phi"): (-4.894, -79.68),
    }  # fmt: skip
    for (omega, name), (db, deg) in table.items():
        value = ratio[OUTPUTS.index(name), omega - 1]
        assert 20 * np.log10(abs(value)) == pytest.approx(db, abs=1e-3), (omega, name)
        assert np.degrees(np.angle(value)) == pytest.approx(deg, abs=1e-2), (omega, name)


def test_periodic_response_to_a_chirp_carries_the_unsteady_response_at_every_excited_bin():
    u = signals.chirp(0.02, (0.5, 12.0), 30.0, 40.0)
    x = synthesize.periodic_response(UNSTEADY, u, 40.0)
    U = np.fft.rfft(u)
    excited = np.flatnonzero(np.abs(U) > 1e-3 * np.abs(U).max())
    omega = 2 * np.pi * excited / 30.0
    ratio = np.fft.rfft(x, axis=-1)[:, excited] / U[excited]
    np.testing.assert_allclose(ratio, UNSTEADY.frequency_response(omega)[:, 0], rtol=1e-9, atol=0)


def test_periodic_response_rejects_an_input_with_a_mean():
    with pytest.raises(synthesize.SignalError, match="zero mean"):
        synthesize.periodic_response(STEADY, signals.multisine(0.02, (1, 8), 10, 20) + 0.01, 20)


def test_h1_scatter_of_synthesized_frequency_responses_matches_the_random_error_formula():
    """eps = sqrt(1 - g2) / (sqrt(g2) sqrt(2 n_d)), by hand; 2000 seeds: std of a std 1.6 %."""
    omega = np.array([0.5, 2.0, 5.0])
    coherence = np.array([0.95, 0.8, 0.5])
    eps = np.array([0.0512989, 0.1118034, 0.2236068])  # with n_d = 10
    samples = np.array(
        [
            synthesize.noisy_frequency_response(
                UNSTEADY, omega, coherence, 10, seed, channels=["r"]
            )
            .channels["r"]
            .response
            for seed in range(2000)
        ]
    )
    error = np.log(samples / UNSTEADY.frequency_response(omega)[:, 0][2])
    np.testing.assert_allclose(error.real.std(axis=0), eps, rtol=0.05)  # ln|T|
    np.testing.assert_allclose(error.imag.std(axis=0), eps, rtol=0.05)  # phase, rad
    np.testing.assert_allclose(error.mean(axis=0), 0, atol=4 * eps.max() / np.sqrt(2000))
    assert abs(np.corrcoef(error.real.ravel(), error.imag.ravel())[0, 1]) < 0.05


def test_frequency_response_with_coherence_one_is_the_truth_and_keeps_its_metadata():
    omega = np.geomspace(0.3, 20, 25)
    measured = synthesize.noisy_frequency_response(
        UNSTEADY, omega, {"beta": 1.0, "phi": np.full(25, 0.9)}, 4, 7, channels=["phi", "beta"]
    )
    assert list(measured.channels) == ["beta", "phi"]
    assert measured.averages == 4
    exact = UNSTEADY.frequency_response(omega)[:, 0]
    np.testing.assert_array_equal(measured.channels["beta"].response, exact[0])
    np.testing.assert_array_equal(measured.channels["phi"].coherence, 0.9)


def test_output_noise_coherence_is_peak_at_the_peak_and_falls_with_the_magnitude():
    """Peak 0.99: k^2 = max^2 / 99, so gamma^2 = 1 / (1 + 100/99) at max/10, 4 / (4 + 100/99)
    at max/5, by hand."""
    response = np.array([1.0, 10.0j, -2.0, 1e-9])
    gamma2 = synthesize.output_noise_coherence(response, 0.99)
    np.testing.assert_allclose(gamma2[:3], [0.4974874, 0.99, 0.7983871], rtol=1e-6)
    assert gamma2[3] == synthesize.MIN_MODEL_COHERENCE
    with pytest.raises(synthesize.SignalError, match="one peak value"):
        synthesize.output_noise_coherence(response, np.array([0.9, 0.8, 0.9, 0.9]))


def test_output_noise_coherence_is_what_welch_finds_for_white_input_and_output_noise():
    """scipy.signal.coherence of white aileron noise and the response plus white sensor noise.

    Each estimate has random error sqrt(2) (1 - g2) sqrt(g2) / sqrt(n_d) (Bendat and Piersol,
    Random Data, eq. 9.82); 0.01 more allows for the Hann window's leakage bias.
    """
    rng = np.random.default_rng(0)
    sample_rate, n, nperseg, noise = 20.0, 80_000, 1600, 0.2
    u = rng.standard_normal(n)
    u -= u.mean()
    x = synthesize.periodic_response(UNSTEADY, u, sample_rate)
    for k, name in enumerate(OUTPUTS):
        y = x[k] + noise * rng.standard_normal(n)
        f, estimated = scipy_signal.coherence(u, y, fs=sample_rate, nperseg=nperseg)
        band = (2 * np.pi * f > 0.5) & (2 * np.pi * f < 25)
        T = UNSTEADY.frequency_response(2 * np.pi * f[band])[:, 0][k]
        top = np.max(np.abs(T)) ** 2
        gamma2 = synthesize.output_noise_coherence(T, top / (top + noise**2))  # G_nn/G_xx
        std = np.sqrt(2) * (1 - gamma2) * np.sqrt(gamma2) / np.sqrt(2 * n / nperseg - 1)
        inside = np.abs(estimated[band] - gamma2) <= 3 * std + 0.01
        assert np.mean(inside) >= 0.95, name


def test_same_seed_same_data_and_another_seed_other_data():
    omega = np.geomspace(0.3, 20, 25)

    def frequency(seed):
        return synthesize.noisy_frequency_response(STEADY, omega, 0.8, 5, seed).channels["p"]

    def time(seed):
        u = signals.multisine(0.02, (0.7, 8.0), 10.0, 20.0)
        return synthesize.noisy_time_histories(STEADY, u, 20.0, {"r": 1e-3}, seed, records=2)

    np.testing.assert_array_equal(frequency(3).response, frequency(3).response)
    assert not np.any(frequency(3).response == frequency(4).response)
    same, other = time(3), time(4)
    for a, b in zip(same, time(3), strict=True):
        np.testing.assert_array_equal(a.outputs["r"], b.outputs["r"])
    assert not np.any(same[0].outputs["r"] == other[0].outputs["r"])
    assert not np.any(same[0].outputs["r"] == same[1].outputs["r"])  # new noise per record


def test_time_histories_add_the_requested_sensor_noise_to_the_periodic_response():
    u = signals.chirp(0.02, (0.5, 10.0), 100.0, 50.0)
    noise = {"beta": 1e-4, "p": 2e-3, "r": 5e-4}
    (record,) = synthesize.noisy_time_histories(UNSTEADY, u, 50.0, noise, 11)
    exact = synthesize.periodic_response(UNSTEADY, u, 50.0)
    np.testing.assert_allclose(record.t, np.arange(5000) / 50.0)
    np.testing.assert_array_equal(record.delta_a, u)
    assert list(record.outputs) == list(STATES)  # the default channels
    for i, name in enumerate(STATES):
        std = np.std(record.outputs[name] - exact[i])
        assert std == pytest.approx(noise.get(name, 0.0), rel=0.05), name


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"coherence": 0.0}, "coherence"),
        ({"coherence": 1.2}, "coherence"),
        ({"coherence": np.ones(3)}, "coherence"),
        ({"coherence": {"beta": 0.5}}, "coherence"),
        ({"coherence": {"beta": 0.5, "p": -1}}, "coherence.p"),
        ({"averages": 0.5}, "averages"),
        ({"channels": ["beta", "yaw"]}, "channels"),
        ({"channels": ["beta", "beta"]}, "channels"),
        ({"channels": []}, "channels"),
    ],
)
def test_noisy_frequency_response_rejects_bad_input_naming_the_field(kwargs, field):
    args = {"coherence": 0.9, "averages": 10, "channels": ["beta", "p"], **kwargs}
    with pytest.raises(synthesize.SignalError) as raised:
        synthesize.noisy_frequency_response(STEADY, np.geomspace(1, 10, 5), seed=0, **args)
    assert raised.value.field == field


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"noise_std": {"p": -1e-3}}, "noise.p"),
        ({"noise_std": {"yaw": 1e-3}}, "noise.yaw"),
        ({"noise_std": {"r": float("inf")}}, "noise.r"),
        ({"records": 0}, "records"),
    ],
)
def test_noisy_time_histories_reject_bad_input_naming_the_field(kwargs, field):
    u = signals.multisine(0.02, (0.7, 8.0), 10.0, 20.0)
    args = {"noise_std": {}, "records": 1, **kwargs}
    with pytest.raises(synthesize.SignalError) as raised:
        synthesize.noisy_time_histories(STEADY, u, 20.0, seed=0, **args)
    assert raised.value.field == field

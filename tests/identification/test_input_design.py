"""The designed manoeuvre (issue 22, item 8): orthogonal inputs, a low relative peak factor, a
Fisher information that the time-domain sensitivities confirm, predicted bounds that fits to
noisy records realise, smaller than a linear chirp's, and amplitudes kept within the limits."""

import numpy as np
import pytest

from app.identification.input_design import design_inputs, information
from app.identification.orthogonal_multisine import (
    interleaved_harmonics,
    relative_peak_factor,
    schroeder_phases,
    synthesise,
)
from app.identification.signals import SignalError
from app.identification.synthesize import periodic_response
from app.physics.channels import INPUTS, OUTPUTS
from app.physics.errors import ParameterError
from app.physics.model import LateralModel
from app.physics.simulation import simulate
from app.physics.state_space import realise
from app.schemas.presets import T37
from bench.input_design import AMPLITUDE, BAND, FREE, LIMITS, NOISE, realised_std, t37_design

RPF_GOAL = 1.1  # Morelli (2003): 1.0-1.1 for optimised multisines


@pytest.fixture(scope="module")
def t37():
    return t37_design()


def test_inputs_are_orthogonal_over_the_record(t37) -> None:
    _, design = t37
    u = design.design.inputs
    assert not set(design.harmonics["delta_a"]) & set(design.harmonics["delta_r"])
    cosine = u[0] @ u[1] / np.sqrt((u[0] @ u[0]) * (u[1] @ u[1]))
    assert abs(cosine) < 1e-12
    assert np.allclose(u.mean(axis=1), 0.0, atol=1e-15)


def test_inputs_start_and_end_at_trim_and_keep_their_peak(t37) -> None:
    _, design = t37
    u = design.design.inputs / design.design.scale
    for i, surface in enumerate(INPUTS):
        assert abs(u[i, 0]) < 1e-10
        assert np.max(np.abs(u[i])) == pytest.approx(AMPLITUDE[surface], rel=1e-12)


def test_relative_peak_factor_beats_schroeder_and_the_stated_figure(t37) -> None:
    _, design = t37
    for surface in INPUTS:
        assert design.relative_peak_factor[surface] < RPF_GOAL
        assert design.relative_peak_factor[surface] < 0.75 * design.schroeder_peak_factor[surface]


def test_schroeder_phases_of_a_flat_spectrum_are_schroeders_formula() -> None:
    k = np.arange(1, 21)
    assert np.allclose(schroeder_phases(np.ones(20)), -np.pi * k * (k - 1) / 20)


def test_relative_peak_factor_of_a_sinusoid_is_one() -> None:
    t = np.arange(1000) / 1000
    assert relative_peak_factor(np.cos(2 * np.pi * 7 * t + 0.3)) == pytest.approx(1.0, abs=1e-4)


def test_information_matches_the_time_domain_sensitivities(t37) -> None:
    """Parseval: the DFT-domain information equals sum_t dy/dtheta dy/dtheta^T / sigma^2 of the
    periodic steady state, its sensitivities by central differences of the simulated outputs."""
    model, design = t37
    names = ["Cl_p", "Cn_r", "Cn_dr"]
    u = design.design.inputs
    theta = np.array([model.parameter_values()[n] for n in names])
    channels = list(NOISE)
    M = information(model, names, theta, u, design.sample_rate, NOISE, channels)
    rows = [OUTPUTS.index(c) for c in channels]
    sigma = np.array([NOISE[c] for c in channels])[:, None]

    def outputs(values):
        m = model.with_values(values)
        y = sum(periodic_response(m, u[i], design.sample_rate, surface=s)
                for i, s in enumerate(INPUTS))  # fmt: skip
        return y[rows] / sigma

    sensitivities = []
    for name, value in zip(names, theta, strict=True):
        h = 1e-5 * abs(value)
        up, down = outputs({name: value + h}), outputs({name: value - h})
        sensitivities.append(((up - down) / (2 * h)).ravel())
    S = np.array(sensitivities)
    assert np.allclose(M, S @ S.T, rtol=1e-6)


def test_predicted_bounds_are_realised_by_fits_to_noisy_records(t37) -> None:
    """60 maximum-likelihood fits to records of the design with new noise: their scatter
    within a factor 1.5 of the predicted bound for every parameter."""
    model, design = t37
    realised = realised_std(model, FREE, design.design, design.sample_rate, NOISE, 60, 5)
    for name in FREE:
        ratio = realised[name] / design.design.std[name]
        assert 1 / 1.5 < ratio < 1.5, (name, ratio)


def test_design_resolves_every_targeted_parameter_better_than_a_chirp(t37) -> None:
    _, design = t37
    for name in FREE:
        assert design.design.std[name] < design.chirp.std[name], name


def test_after_the_lead_in_the_slowest_modes_transient_is_down_to_5_percent(t37) -> None:
    """The record flown after the lead-in against the same input flown twice as long (whose
    last period keeps exp(-6) of it): what is left of the first period's transient in bank
    angle, where the T-37's 318 s spiral shows."""
    model, design = t37
    assert design.lead_in.mode == "spiral" and design.lead_in.periods > 1
    u, n, L = design.design.inputs, design.design.inputs.shape[1], design.lead_in.periods
    long = simulate(model, 1 / design.sample_rate, np.tile(u, 2 * L + 1)).outputs
    phi = OUTPUTS.index("phi")
    left = long[phi, L * n : (L + 1) * n] - long[phi, 2 * L * n :]
    initial = long[phi, :n] - long[phi, 2 * L * n :]
    ratio = np.max(np.abs(left)) / np.max(np.abs(initial))
    assert ratio <= np.exp(-3.0)


def test_excursions_are_kept_within_the_limits(t37) -> None:
    model, design = t37
    periods = design.lead_in.periods + 1
    flown = simulate(model, 1 / design.sample_rate, np.tile(design.design.inputs, periods)).outputs
    peaks = {c: np.max(np.abs(flown[OUTPUTS.index(c)])) for c in LIMITS}
    assert design.design.limited_by is not None  # this case needs scaling
    assert peaks[design.design.limited_by] == pytest.approx(LIMITS[design.design.limited_by])
    for channel, limit in LIMITS.items():
        assert peaks[channel] <= limit * (1 + 1e-9)
        assert design.design.peaks[channel] == pytest.approx(peaks[channel], rel=1e-9)


def test_power_goes_where_the_information_is() -> None:
    """One parameter, Cn_r on the yaw rate alone: the power gathers near the Dutch roll, and
    the bound beats that of a flat (Schroeder-phased) multisine of the same harmonics and peak."""
    model = LateralModel(T37)
    noise = {"r": 0.001}
    design = design_inputs(
        model, ["Cn_r"], ["delta_r"], duration=40.0, sample_rate=20.0,
        amplitude={"delta_r": 0.01}, band=BAND, limits={}, noise_std=noise,
    )  # fmt: skip
    omega, power = design.omega("delta_r"), design.power["delta_r"]
    dutch_roll = max(np.linalg.eigvals(realise(model).A), key=lambda root: root.imag)
    assert abs(omega[np.argmax(power)] - abs(dutch_roll)) < 0.2 * abs(dutch_roll)
    bins = design.harmonics["delta_r"]
    n = design.design.inputs.shape[1]
    flat = synthesise(n, bins, np.ones(bins.size), schroeder_phases(np.ones(bins.size)))
    u = np.zeros((2, n))
    u[1] = flat * (0.01 / np.max(np.abs(flat)))
    theta = np.array([model.parameter_values()["Cn_r"]])
    M = information(model, ["Cn_r"], theta, u, 20.0, noise, ["r"])
    assert design.design.std["Cn_r"] < 0.7 / np.sqrt(M[0, 0])


def test_a_parameter_the_inputs_cannot_reach_is_refused() -> None:
    with pytest.raises(ParameterError, match=r"\['Cn_dr'\] are not determined") as caught:
        design_inputs(
            LateralModel(T37), ["Cl_p", "Cn_dr"], ["delta_a"], duration=30.0,
            sample_rate=20.0, amplitude={"delta_a": 0.01}, band=BAND, limits={}, noise_std=NOISE,
        )  # fmt: skip
    assert caught.value.field == "free"


def test_too_few_harmonics_for_the_inputs_is_refused() -> None:
    with pytest.raises(SignalError, match="2 inputs need at least 6") as caught:
        interleaved_harmonics((1.0, 2.0), 200, 20.0, 2)
    assert caught.value.field == "band_rad_s"

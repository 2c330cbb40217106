"""The comparison against hand-computed costs, exact responses and data with known errors.

Measured data here are a model's exact response times the random error of an H1 estimate,
``T exp(eps (a + j b))`` with ``a, b`` standard normal and ``eps`` from the coherence and the
number of averages (Bendat and Piersol eq. 9.90): the noise the comparison's test assumes.
"""

from dataclasses import replace

import numpy as np
import pytest

from app.identification.compare import (
    FailingBand,
    compare,
    cost,
    describe,
    residuals,
)
from app.identification.errors import MeasurementError
from app.identification.measurement import (
    COHERENCE_THRESHOLD,
    ChannelMeasurement,
    FrequencyMeasurement,
    check_usable,
    h1_relative_error,
)
from app.physics.aircraft import NAVION
from app.physics.channels import OUTPUTS
from app.physics.model import LateralModel
from app.physics.modes import modes

OMEGA = np.geomspace(0.3, 30.0, 200)
STEADY = LateralModel(NAVION)
DUTCH_ROLL_RAD_S = 4.8922  # MODEL.md


def exact(model: LateralModel, omega: np.ndarray = OMEGA) -> dict[str, np.ndarray]:
    return dict(zip(OUTPUTS, model.frequency_response(omega)[:, 0], strict=True))


def measured(
    model: LateralModel,
    *,
    coherence: float = 0.9,
    averages: float | None = 30.0,
    seed: int = 0,
    noise_averages: float = 30.0,
) -> FrequencyMeasurement:
    """``model``'s response with H1 scatter of ``noise_averages`` averages; ``averages`` is what
    the measurement states (None: unknown)."""
    rng = np.random.default_rng(seed)
    gamma2 = np.full(OMEGA.size, coherence)
    eps = h1_relative_error(gamma2, noise_averages)
    channels = {
        name: ChannelMeasurement(
            response
            * np.exp(
                eps * (rng.standard_normal(OMEGA.size) + 1j * rng.standard_normal(OMEGA.size))
            ),
            gamma2,
        )
        for name, response in exact(model).items()
    }
    return FrequencyMeasurement(OMEGA, channels, averages=averages)


def test_a_model_against_its_own_exact_response_has_zero_cost_and_no_band():
    for averages in (30.0, None):
        truth = measured(STEADY, averages=averages, noise_averages=np.inf)
        result = compare(exact(STEADY), truth, modes(STEADY))
        assert abs(result.J) < 1e-20
        assert all(abs(c.J) < 1e-20 for c in result.channels.values())
        assert result.failing_bands == []
        assert "within its noise" in result.verdict


def test_cost_matches_the_formula_evaluated_by_hand():
    # The measurement is the model 1 dB higher and 10 deg later at every point, coherence 1:
    # each point costs W(1) (1 + 0.01745 * 100), W(1) = (1.58 (1 - e^-1))^2 = 0.997826...
    model = exact(STEADY)
    shift = 10 ** (1 / 20) * np.exp(-1j * np.radians(10.0))
    meas = FrequencyMeasurement(
        OMEGA, {"r": ChannelMeasurement(model["r"] * shift, np.ones(OMEGA.size))}, averages=10.0
    )
    result = compare(model, meas)
    w = (1.58 * (1 - np.exp(-1.0))) ** 2
    expected = 20 * w * (1 + 0.01745 * 100)
    assert np.isclose(result.J, expected, rtol=1e-12, atol=0)
    assert cost(model, meas) == pytest.approx(result.J, rel=1e-12)
    r = result.channels["r"]
    np.testing.assert_allclose(r.magnitude_db, -1.0, atol=1e-12)  # model minus measurement
    np.testing.assert_allclose(r.phase_deg, 10.0, atol=1e-10)
    assert r.rms_magnitude_db == pytest.approx(1.0)
    assert r.rms_phase_deg == pytest.approx(10.0)


def test_overall_cost_is_the_mean_of_the_channel_costs():
    result = compare(exact(STEADY), measured(LateralModel(NAVION.with_values(Cn_r=-0.12))))
    mean = np.mean([c.J for c in result.channels.values()])
    assert np.isclose(result.J, mean, rtol=1e-12, atol=0)


def test_points_of_low_coherence_are_left_out_and_counted():
    model = exact(STEADY)
    coherence = np.where(np.arange(OMEGA.size) % 4 == 0, 0.5, 1.0)
    wrong = np.where(coherence < COHERENCE_THRESHOLD, 10.0, 1.0) * model["p"]  # +20 dB
    meas = FrequencyMeasurement(OMEGA, {"p": ChannelMeasurement(wrong, coherence)}, averages=10)
    result = compare(model, meas)
    assert abs(result.J) < 1e-20
    assert result.dropped_points == {"p": 50}
    assert result.channels["p"].magnitude_db[0] == pytest.approx(-20.0)  # still reported


@pytest.mark.parametrize("model_deg, measured_deg, expected", [
    (179.0, -179.0, -2.0), (-179.0, 179.0, 2.0), (10.0, 10.0 + 360.0, 0.0),
    (10.0, 10.0 - 720.0, 0.0), (0.0, 180.0, -180.0), (90.0, -90.0, -180.0),
])  # fmt: skip
def test_phase_residual_is_wrapped_into_minus_180_to_180(model_deg, measured_deg, expected):
    _, phase = residuals(np.exp(1j * np.radians(model_deg)), np.exp(1j * np.radians(measured_deg)))
    assert phase == pytest.approx(expected, abs=1e-9)


def test_phase_given_on_other_branches_gives_the_same_cost():
    meas = measured(LateralModel(NAVION.with_values(Cn_r=-0.12)))
    branches = np.random.default_rng(1).integers(-3, 4, OMEGA.size)
    shifted = FrequencyMeasurement(
        OMEGA,
        {  # the same complex value written with its phase offset by k * 360 deg
            n: ChannelMeasurement(
                np.abs(c.response) * np.exp(1j * (np.angle(c.response) + 2 * np.pi * branches)),
                c.coherence,
            )
            for n, c in meas.channels.items()
        },
        averages=meas.averages,
    )
    expected = compare(exact(STEADY), meas).J
    assert np.isclose(compare(exact(STEADY), shifted).J, expected, rtol=1e-12, atol=0)


def test_data_of_the_true_model_show_no_failing_band():
    changed = LateralModel(NAVION.with_values(Cn_r=-0.12))
    for seed in range(5):
        result = compare(exact(changed), measured(changed, seed=seed), modes(changed))
        assert result.failing_bands == [], result.verdict


def test_false_alarm_rate_is_as_stated():
    # A run of 3 points each beyond the 99 % quantile: about N 0.01^3 = 0.08 % per comparison.
    alarms = sum(
        bool(compare(exact(STEADY), measured(STEADY, seed=seed)).failing_bands)
        for seed in range(300)
    )
    assert alarms <= 3  # 1 % of comparisons (P(> 3 | 0.08 %) < 1e-4)


def test_a_changed_yaw_damping_fails_around_the_dutch_roll_in_r_and_beta():
    # Cn_r (yaw damping) sets the Dutch-roll damping; the data come from Cn_r = -0.12.
    data = measured(LateralModel(NAVION.with_values(Cn_r=-0.12)))
    result = compare(exact(STEADY), data, modes(STEADY))
    dutch_roll = [b for b in result.failing_bands if b.start <= DUTCH_ROLL_RAD_S <= b.stop]
    assert {b.channel for b in dutch_roll} >= {"r", "beta"}
    assert all(b.mode == "dutch_roll" for b in dutch_roll)
    r = next(b for b in dutch_roll if b.channel == "r")
    assert r.magnitude_error_db > 0  # less yaw damping in the model: a higher resonance
    assert (
        "r/delta_a: magnitude" in r.description
        and "Dutch-roll frequency (4.9 rad/s)" in r.description
    )
    assert "beyond its noise" in result.verdict


def test_every_failing_band_lies_where_the_changed_derivative_acts():
    # "Acts" judged independently of the comparison: the exact difference between the two
    # models, standardised by the noise, exceeds 1 (one sigma) at every point of every band.
    changed = LateralModel(NAVION.with_values(Cn_r=-0.12))
    data = measured(changed)
    result = compare(exact(STEADY), data)
    eps = h1_relative_error(0.9, 30.0)
    assert result.failing_bands
    for band in result.failing_bands:
        inside = (band.start <= OMEGA) & (band.stop >= OMEGA)
        db, deg = residuals(exact(STEADY)[band.channel], exact(changed)[band.channel])
        z2 = (db / (8.686 * eps)) ** 2 + (np.radians(deg) / eps) ** 2
        assert np.all(z2[inside] > 1.0), band.description


def test_with_averages_unknown_the_noise_scale_comes_from_the_residuals():
    changed = LateralModel(NAVION.with_values(Cn_r=-0.12))
    truth = compare(exact(changed), measured(changed, averages=None))
    assert truth.noise_source == "residuals"
    assert truth.failing_bands == []
    assert "estimated from the residuals" in truth.verdict
    # the estimated scale recovers the true one: sigma_dB = 8.686 eps of 30 averages
    sigma = truth.channels["r"].sigma_magnitude_db
    np.testing.assert_allclose(sigma, 8.686 * h1_relative_error(0.9, 30.0), rtol=0.15)
    wrong = compare(exact(STEADY), measured(changed, averages=None), modes(STEADY))
    assert any(
        b.channel == "r" and b.start <= DUTCH_ROLL_RAD_S <= b.stop for b in wrong.failing_bands
    )


def test_given_standard_deviations_override_the_coherence():
    model = exact(STEADY)
    ones = np.ones(OMEGA.size)
    meas = FrequencyMeasurement(
        OMEGA,  # 1 dB too high everywhere: beyond a 0.1 dB noise, within a 2 dB one
        {"p": ChannelMeasurement(model["p"] * 10 ** (1 / 20), ones, 0.1 * ones, 1.0 * ones)},
    )
    assert compare(model, meas).noise_source == "given"
    assert len(compare(model, meas).failing_bands) == 1
    loose = FrequencyMeasurement(
        OMEGA, {"p": ChannelMeasurement(meas.channels["p"].response, ones, 2 * ones, ones)}
    )
    assert compare(model, loose).failing_bands == []


def test_failing_band_shares_add_up_to_at_most_one_and_are_ranked():
    result = compare(exact(STEADY), measured(LateralModel(NAVION.with_values(Cn_r=-0.15))))
    shares = [b.share_of_J for b in result.failing_bands]
    assert shares == sorted(shares, reverse=True)
    assert 0 < sum(shares) <= 1 + 1e-12


def test_description_reads_like_the_issue():
    band = FailingBand(
        channel="r", start=3.2, stop=7.5, share_of_J=0.4, magnitude_error_db=0.1,
        phase_error_deg=-8.0, magnitude_peak_db=0.3, phase_peak_deg=-11.0,
        magnitude_significant=False, phase_significant=True,
        mode="dutch_roll", mode_frequency=4.9, description="",
    )  # fmt: skip
    assert describe(band) == (
        "r/delta_a: phase 8 deg too low between 3.2 and 7.5 rad/s, around the Dutch-roll "
        "frequency (4.9 rad/s); magnitude within noise"
    )
    both = replace(band, magnitude_significant=True, magnitude_peak_db=-2.0, mode=None)
    assert describe(both) == (
        "r/delta_a: magnitude off by up to 2 dB (changing sign) and phase 8 deg too low between "
        "3.2 and 7.5 rad/s"
    )


def test_a_channel_with_fewer_than_three_usable_points_is_refused():
    coherence = np.full(OMEGA.size, 0.5)
    coherence[:2] = 0.9
    meas = FrequencyMeasurement(OMEGA, {"phi": ChannelMeasurement(exact(STEADY)["phi"], coherence)})
    with pytest.raises(MeasurementError, match="'phi' has 2 of 200 points") as err:
        check_usable(meas)
    assert err.value.field == "channels.phi.coherence"
    with pytest.raises(MeasurementError):
        compare(exact(STEADY), meas)

"""Mode standard deviations by the delta method against Monte-Carlo draws from the fit's
covariance, their coverage of the true modes over many noisy fits, and the honest nulls."""

import numpy as np
import pytest
from scipy import stats

from app.identification.fit import DEFAULT_FREE_DERIVATIVES, fit
from app.identification.mode_uncertainty import fitted_modes, mode_uncertainty
from app.identification.synthesize import noisy_frequency_response
from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG
from app.physics.model import LateralModel
from app.physics.modes import modes

OMEGA = np.logspace(-1, np.log10(20.0), 100)  # rad/s: 4 channels x 100 frequencies
STEADY = LateralModel(NAVION)
UNSTEADY = LateralModel(NAVION, (CATALOG["unsteady_sidewash"](),))
ELEVEN = (*DEFAULT_FREE_DERIVATIVES, "Cy_beta_v")
QUANTITIES = {
    "dutch_roll": ("natural_frequency_rad_s", "damping_ratio"),
    "roll": ("time_constant_s",),
    "spiral": ("time_constant_s",),
}
STD = {
    "natural_frequency_rad_s": "natural_frequency_std_rad_s",
    "damping_ratio": "damping_ratio_std",
    "time_constant_s": "time_constant_std_s",
}


def _fit(truth: LateralModel, free: tuple[str, ...], seed: int):
    return fit(truth, noisy_frequency_response(truth, OMEGA, 0.9, 20, seed), free)


def _monte_carlo_std(result, draws: int, seed: int) -> dict[tuple[str, str], float]:
    """Sample standard deviation of each mode quantity over ``draws`` parameter vectors from
    ``N(theta, C)``, each model's modes found afresh by :func:`modes`."""
    names = list(result.estimates)
    theta = np.array([result.estimates[n].value for n in names])
    samples = np.random.default_rng(seed).multivariate_normal(theta, result.covariance, draws)
    values: dict[tuple[str, str], list[float]] = {}
    for sample in samples:
        for mode in modes(result.model.with_values(dict(zip(names, sample, strict=True)))):
            for q in QUANTITIES.get(mode.name, ()):
                values.setdefault((mode.name, q), []).append(getattr(mode, q))
    assert all(len(v) == draws for v in values.values())
    return {key: float(np.std(v, ddof=1)) for key, v in values.items()}


def _delta_std(result) -> dict[tuple[str, str], float]:
    found = {u.mode.name: u for u in fitted_modes(result)}
    return {(name, q): getattr(found[name], STD[q]) for name, qs in QUANTITIES.items() for q in qs}


def test_delta_method_sigma_matches_2000_monte_carlo_draws_on_the_steady_fit() -> None:
    """A sample standard deviation of N = 2000 normal draws has a relative standard error of
    1 / sqrt(2 (N - 1)) = 1.6 %; 8 % is 5 of those, leaving room for the second-order terms
    the delta method drops (the one-sigma check bounds them at 20 %; here they are < 1 %)."""
    result = _fit(STEADY, ELEVEN, seed=1)
    assert result.status == "converged"
    delta, sampled = _delta_std(result), _monte_carlo_std(result, 2000, seed=7)
    for key, sigma in delta.items():
        assert sigma is not None and sigma > 0, key
        assert abs(sigma / sampled[key] - 1.0) < 0.08, (key, sigma, sampled[key])
    assert all(u.std_note is None for u in fitted_modes(result))


def test_delta_method_sigma_matches_monte_carlo_for_the_unsteady_dutch_roll_root() -> None:
    """The Dutch roll of the unsteady sidewash is a root of det(s I - A(s)) (non-rational):
    500 draws, relative standard error 3.2 %, tolerance 15 % (4.7 of those)."""
    free = (*DEFAULT_FREE_DERIVATIVES, "unsteady_sidewash.F")
    result = _fit(UNSTEADY, free, seed=2)
    assert result.status == "converged"
    delta, sampled = _delta_std(result), _monte_carlo_std(result, 500, seed=8)
    for key, sigma in delta.items():
        assert abs(sigma / sampled[key] - 1.0) < 0.15, (key, sigma, sampled[key])
    steady_root = next(m for m in modes(STEADY) if m.name == "dutch_roll").eigenvalue
    fitted_root = next(u for u in fitted_modes(result) if u.mode.name == "dutch_roll").mode
    assert abs(fitted_root.eigenvalue - steady_root) > 0.1  # the unsteady root, not A(0)'s


def test_true_modes_lie_within_two_sigma_in_at_least_89_of_100_noisy_fits() -> None:
    """Were the sigma right and the estimates normal, each quantity would cover the truth
    within 2 sigma with probability p = 0.954, and the count over 100 fits is binomial(100, p):
    P(count <= 88) = 0.2 %, so a count under 89 says the sigma are too small; sigma 1.5 times
    too small (p = 0.818) would pass with probability 3.5 % only (40 fits, at 34 of 40, would
    let it pass with probability 39 %). The mean of z^2 = ((fitted - true) / sigma)^2 is then
    chi2(100) / 100, within [0.60, 1.53] with probability 99.9 %."""
    assert stats.binom.cdf(88, 100, 0.9545) < 0.0025
    assert stats.binom.sf(88, 100, 2 * stats.norm.cdf(2 / 1.5) - 1) < 0.04
    truth = {m.name: m for m in modes(STEADY)}
    z: dict[tuple[str, str], list[float]] = {key: [] for key in _delta_std_keys()}
    for seed in range(300, 400):
        result = _fit(STEADY, ELEVEN, seed)
        assert result.status == "converged"
        fitted = {m.name: m for m in modes(result.model)}
        for (name, q), sigma in _delta_std(result).items():
            z[name, q].append((getattr(fitted[name], q) - getattr(truth[name], q)) / sigma)
    for key, values in z.items():
        assert np.sum(np.abs(values) <= 2.0) >= 89, key
        assert 0.60 < np.mean(np.square(values)) < 1.53, key


def _delta_std_keys() -> list[tuple[str, str]]:
    return [(name, q) for name, qs in QUANTITIES.items() for q in qs]


def test_a_mode_that_depends_on_an_undetermined_parameter_has_no_sigma() -> None:
    """``dsigma_dbeta`` enters only through ``Cy_beta_v (1 - dsigma_dbeta)``: freed with
    ``Cy_beta_v`` neither is determined, and every mode moves with both."""
    result = _fit(STEADY, (*ELEVEN, "dsigma_dbeta"), seed=3)
    assert result.estimates["Cy_beta_v"].std is None
    dutch_roll = next(u for u in fitted_modes(result) if u.mode.name == "dutch_roll")
    assert dutch_roll.natural_frequency_std_rad_s is None
    assert dutch_roll.damping_ratio_std is None
    assert "which the data do not determine" in (dutch_roll.std_note or "")


def test_a_spiral_root_within_two_sigma_of_zero_has_no_time_constant_sigma() -> None:
    """The Navion's spiral root is +0.026 1/s; a stated Cl_r sigma of 0.05 per rad moves it by
    more than twice that, so its time constant may be infinite within one sigma."""
    found = mode_uncertainty(STEADY, ("Cl_r",), np.array([[0.05**2]]))
    spiral = next(u for u in found if u.mode.name == "spiral")
    roll = next(u for u in found if u.mode.name == "roll")
    assert spiral.time_constant_std_s is None
    assert "within 2 standard deviations of 0" in (spiral.std_note or "")
    assert roll.time_constant_std_s is not None and roll.time_constant_std_s > 0


def test_poorly_determined_effect_parameters_make_the_sigma_indicative() -> None:
    """All three sidewash parameters free: each is known to about 100-250 %, the one-sigma
    ellipsoid leaves the bound H > 0, and the answer says the sigma is only indicative."""
    result = _fit(UNSTEADY, (*DEFAULT_FREE_DERIVATIVES, *_sidewash()), seed=1)
    notes = [u.std_note or "" for u in fitted_modes(result)]
    assert all("only indicative" in note for note in notes), notes


def _sidewash() -> tuple[str, ...]:
    return tuple(f"unsteady_sidewash.{p}" for p in ("F", "G", "H"))


@pytest.mark.parametrize("free", [(), ("Cl_da",)])
def test_modes_that_depend_on_no_free_parameter_have_zero_sigma(free) -> None:
    found = mode_uncertainty(STEADY, free, np.eye(len(free)) * 1e-4)
    assert all(u.time_constant_std_s == 0.0 or u.natural_frequency_std_rad_s == 0.0 for u in found)

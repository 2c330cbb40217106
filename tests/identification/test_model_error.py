"""The halves' model-error variance against what it claims: ``E[max(d^2 - v, 0) / 4]`` is the
whole record's bias variance ``s^2 / 2`` when the halves' biases vary with variance ``s^2``
well above the noise, and a small fraction of the noise variance when there is no bias."""

import numpy as np
import pytest

from app.identification.model_error import halves_model_error_variance


def test_formula() -> None:
    got = halves_model_error_variance(
        np.array([1.0, 1.0, 2.0]), np.array([0.1, 0.1, np.nan]),
        np.array([0.6, 1.05, 2.0]), np.array([0.1, 0.1, 0.1]),
    )  # fmt: skip
    assert got[0] == pytest.approx((0.4**2 - 0.02) / 4)
    assert got[1] == 0.0  # within the noise: no model error
    assert np.isnan(got[2])  # a half that does not determine it


def test_mean_is_the_bias_variance_of_the_mean_of_the_halves() -> None:
    """100000 draws: halves' biases ``N(0, s^2)`` with ``s = 10 sigma``, noise ``N(0, sigma^2)``
    each. The estimate's mean is ``(2 s^2 + 2 sigma^2 - v) / 4 = s^2 / 2`` (the clip at 0 is
    negligible here) within 4 of its Monte-Carlo standard errors; without bias its mean is
    ``v E[(z^2 - 1)^+] / 4`` for ``z ~ N(0, 1)`` (``2 phi(1) = 0.484`` analytically; here by
    quadrature), within 4 standard errors too."""
    rng = np.random.default_rng(5)
    n, sigma, s = 100_000, 1.0, 10.0
    std = np.full(n, sigma)
    first = s * rng.standard_normal(n) + sigma * rng.standard_normal(n)
    second = s * rng.standard_normal(n) + sigma * rng.standard_normal(n)
    got = halves_model_error_variance(first, std, second, std)
    assert abs(got.mean() - s**2 / 2) < 4 * got.std() / np.sqrt(n)
    first, second = sigma * rng.standard_normal(n), sigma * rng.standard_normal(n)
    got = halves_model_error_variance(first, std, second, std)
    z = np.linspace(-12, 12, 240001)
    density = np.exp(-(z**2) / 2) / np.sqrt(2 * np.pi)
    positive_part = np.trapezoid(np.maximum(z**2 - 1, 0) * density, z)
    expected = 2 * sigma**2 * positive_part / 4
    assert abs(got.mean() - expected) < 4 * got.std() / np.sqrt(n)

"""Adaptive interpolation on a grid of bins against the function evaluated at every bin."""

import numpy as np
import pytest

from app.physics.interpolation import interpolate_adaptively, lagrange_weights

SIZE = 20_001


def function(k: np.ndarray) -> np.ndarray:
    """``(len(k), 2, 2)``: a pole 4 bins from the grid at bin 3000, a slow oscillation, and a
    group a million times smaller (its own tolerance)."""
    k = np.asarray(k, dtype=float)
    pole = 1.0 / (k - 3000.0 - 4.0j) + np.exp(2j * np.pi * k / 5000.0)
    smooth = 1.0 / (k + 100.0 + 50.0j)
    return np.stack([np.stack([pole, smooth], -1), 1e-6 * np.stack([smooth, pole], -1)], 1)


def dense(samples) -> tuple[np.ndarray, np.ndarray]:
    """``(size, groups, channels)`` each: the values and the differences, channel by channel."""
    channels = samples.nodes.shape[3]
    each = [samples.contract(np.ones((SIZE, 1)) * np.eye(channels)[c]) for c in range(channels)]
    return tuple(np.stack([pair[i].T for pair in each], -1) for i in (0, 1))


def test_lagrange_weights_reproduce_polynomials_of_their_degree():
    x = np.linspace(0.0, 16.0, 97)
    nodes = np.arange(17.0)
    for degree in range(8):
        np.testing.assert_allclose(lagrange_weights(17, x) @ nodes**degree, x**degree, rtol=1e-9,
                                   atol=1e-9 * 16.0**degree)  # fmt: skip


def test_a_zero_tolerance_evaluates_every_bin():
    samples = interpolate_adaptively(function, SIZE, 0.0)
    np.testing.assert_array_equal(dense(samples)[0], function(np.arange(SIZE)))
    assert samples.evaluations >= SIZE


@pytest.mark.parametrize("tolerance", [1e-11, 1e-6])
def test_the_interpolation_is_within_its_difference_and_evaluates_few_bins(tolerance):
    samples = interpolate_adaptively(function, SIZE, tolerance)
    exact = function(np.arange(SIZE))
    values, difference = dense(samples)
    error = np.sqrt(np.mean(np.abs(values - exact) ** 2, axis=(0, 2)))
    estimate = np.sqrt(np.mean(np.abs(difference) ** 2, axis=(0, 2)))
    scale = np.abs(exact).max(axis=(0, 2))
    assert np.all(error < estimate)  # resolved between its nodes: far above the error
    assert np.all(error < 10 * tolerance * scale)
    assert samples.evaluations < SIZE / 4


def test_contract_sums_the_channels_with_their_weights():
    samples = interpolate_adaptively(function, SIZE, 1e-11)
    weights = np.stack([np.linspace(1.0, 2.0, SIZE), 1j * np.ones(SIZE)], -1)
    values, _ = samples.contract(weights)
    np.testing.assert_allclose(values, np.einsum("kgc,kc->gk", dense(samples)[0], weights))


def test_round_off_below_the_scale_floor_is_not_refined():
    noise = np.random.default_rng(1).normal(size=(2 * SIZE, 1, 1)) * 1e-17

    def rough(k):
        return noise[k] + 0j

    alone = interpolate_adaptively(rough, SIZE, 1e-10)
    beside = interpolate_adaptively(rough, SIZE, 1e-10, size_of_values=np.ones(1))
    assert alone.evaluations >= SIZE  # its own size: every bin refined
    assert beside.evaluations < SIZE / 50  # beside a function of size 1: none

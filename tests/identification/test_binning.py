"""The noise of a whole record's transform, measured across a bin's lines
(:func:`app.identification.binning.smooth` with ``noise_from_bins``): about a response linear in
frequency, so that a steep response is not counted as noise.

The lines are synthetic and the truth is known: ``Y = H X + N`` at 2,000 lines 0.01 rad/s apart
(1-21 rad/s), one transform (one segment), ``H = (3 + 2j) omega`` (its magnitude changes by 6 %
across a bin of the 50-point grid), ``X`` complex standard normal, ``N`` complex normal of
variance ``sigma^2`` per line. With the noise known, a point's H1 random error in ``ln H`` is
``sqrt(sigma^2 / (2 |H|^2 sum |X|^2))`` over the bin's lines (Bendat and Piersol, *Random
Data*, 4th ed., eq. 9.90, with ``n_d gamma^2 / (1 - gamma^2) = |H|^2 sum |X|^2 / sigma^2``).
"""

import numpy as np

from app.identification.binning import LineSpectra, smooth

OMEGA = 1.0 + 0.01 * np.arange(2000)  # rad/s
BAND, POINTS = (1.0, 21.0), 50


def lines(sigma: float, seed: int = 0) -> tuple[LineSpectra, np.ndarray]:
    """The line spectra of one synthetic transform, and each line's input ``X``."""
    rng = np.random.default_rng(seed)
    size = OMEGA.size
    x = (rng.standard_normal(size) + 1j * rng.standard_normal(size)) / np.sqrt(2.0)
    n = sigma * (rng.standard_normal(size) + 1j * rng.standard_normal(size)) / np.sqrt(2.0)
    y = (3.0 + 2.0j) * OMEGA * x + n
    spectra = LineSpectra(
        omega=OMEGA,
        gxx=(np.abs(x) ** 2)[None, None].astype(complex),
        gxy=(x.conj() * y)[None, None],
        gyy=(np.abs(y) ** 2)[None],
        resolution=0.01,
        window=np.ones(64),
        segments=1,
        segment_averages=1.0,
        noise_from_bins=True,
    )
    return spectra, x


def test_a_steep_noise_free_response_is_not_counted_as_noise():
    smoothed = smooth(lines(sigma=0.0)[0], BAND, POINTS)
    assert np.max(smoothed.random) < 1e-6  # about the bin's mean: 5.8e-3


def test_the_noise_across_the_lines_gives_the_h1_random_error():
    sigma = 0.5
    spectra, x = lines(sigma, seed=3)
    smoothed = smooth(spectra, BAND, POINTS)
    edges = np.geomspace(*BAND, POINTS + 1)
    bin_of_line = np.searchsorted(edges, OMEGA, side="right") - 1
    power = np.array([np.sum(np.abs(x[bin_of_line == b]) ** 2) for b in smoothed.bins])
    expected = sigma / np.sqrt(2.0 * np.abs(3.0 + 2.0j) ** 2 * smoothed.omega**2 * power)
    ratio = np.sqrt(np.mean(smoothed.random[0] ** 2) / np.mean(expected**2))
    # 3,800 degrees of freedom of noise over the band: the ratio's own error is about 2.3 %
    assert abs(ratio - 1.0) < 0.07, ratio

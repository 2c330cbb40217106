"""Estimates of several window lengths combined into one per frequency (composite windowing).

A long window resolves a lightly damped mode and reaches low frequencies but averages few
segments, so its random error is large; a short window averages many segments but smooths the
response over a wide main lobe and holds too few periods of a low frequency. As CIFER's
COMPOSITE does (Tischler and Remple, *Aircraft and Rotorcraft System Identification*, 2nd ed.,
AIAA 2012, ch. 8), the estimates of every window length on one log grid are combined per point
and pair, each weighted by its inverse random-error variance. Here:

- the weights are the random errors' own; the 1 % floor of a stated error (a calibration
  tolerance, :data:`~app.identification.measurement.RELATIVE_ERROR_FLOOR`) applies to the
  combination, and to the tests of a window's bias, not to the weights: floored alike, a
  window of coherence 0.77 would weigh as much as one of 0.998;
- the points are the bins that hold lines of the longest window: between its lines, at low
  frequency, a shorter window's estimate only smooths more. That is the whole record,
  transformed once with no window and end-matched, where it is one of them (exact for a
  manoeuvre whose state settles at its ends, at rest or in a slow drift: no segment then cuts
  off a response), else the longest Hann window;
- a window counts at a point only where its remaining smoothing bias is at most its random error
  (:data:`BIAS_LIMIT`) and the two inputs can be separated there (:data:`INSEPARABLE_COHERENCE`);
  where no window qualifies, the one of smallest total error (random and bias in quadrature)
  stands alone;
- the combination is made in ``ln H`` (log magnitude and phase), relative to the heaviest
  window, so that phases never wrap;
- the windows share the data, so their random errors are correlated, and the combination's
  variance is ``sum_jk w_j w_k rho_jk s_j s_k / (sum w)^2``, not the ``1 / sum w`` of
  independent ones. Two windows' estimates at a point average the same noise over nested bands
  ``B_j <= B_k`` (each point's equivalent independent lines times the line spacing) and over
  the record with different weights in time (``c(t)``, the sum of a window's squared segments):
  ``rho_jk = sqrt(B_j / B_k) * <c_j c_k> / sqrt(<c_j^2> <c_k^2>)``;
- each point's frequency is the longest window's centroid; every other window's estimate, at
  the centroid of its own lines, is moved there along the slope of ``ln H`` of its first
  estimate, and counts only where that move is at most its random error (a lightly damped
  mode may bend in between); where no window is that near, the move counts as bias;
- each window's bias (its smoothing bias, and the disagreement of the two longest windows
  beyond the noise, read as a ``1 / T`` bias: :func:`_length_bias`) is averaged with the same
  weights and added to the random error in quadrature.
"""

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from app.identification.binning import Smoothed
from app.identification.measurement import RELATIVE_ERROR_FLOOR

BIAS_LIMIT = 1.0
"""A window counts at a point where its estimated bias is at most this many random errors:
beyond, an inverse-random-variance weight would favour a smooth but biased short window."""

NOISE_FREE = 1e-6
"""Smallest random error a weight is computed from: only keeps a noise-free record's weights
finite (the stated errors are floored far above it, at ``RELATIVE_ERROR_FLOOR``)."""

INSEPARABLE_COHERENCE = 0.9
"""Above this coherence between the two inputs, their responses are not separated: the
conditioned estimate's variance grows by ``1 / (1 - gamma^2)``, 10 here, the variance
inflation that regression practice takes as the mark of collinear regressors. Two tests:

- the inputs are separable at a window's point when their coherence over the neighbouring
  bins that hold at least :data:`~app.identification.binning.SEPARABILITY_AVERAGES` averages
  ``n_d`` (:attr:`~app.identification.binning.Smoothed.separability`) is below this by two
  standard deviations of a coherence estimate there, ``sqrt(2) (1 - gamma^2) |gamma| /
  sqrt(n_d)`` (Bendat and Piersol eq. 9.82, as an absolute error): a one-sided test, at 2.3 %,
  near 0.84 for 20 averages, 17 times the noise floor ``1 / n_d`` of that estimate;
- the point's own estimate solves with its own input matrix, whose sample coherence must be
  at most this too (its realised variance inflation at most 10): a point of one line of one
  segment (coherence 1 whatever the inputs) gives no separated estimate, but says nothing of
  the inputs either."""


@dataclass(frozen=True)
class Composite:
    """The combined points, on the bins of the longest window where at least one window holds a
    separable estimate.

    Attributes
    ----------
    omega : rad/s, ``(B,)``; response, coherence, std_log : per pair ``(P, B)`` as in
    :class:`~app.identification.binning.Smoothed`; multiple_coherence ``(C, B)``;
    input_coherence ``(B,)`` or None; averages ``(B,)``: the largest of the windows used;
    windows : number of windows combined at each point and pair, ``(P, B)``;
    inseparable_omega : frequencies of the bins left out because no window present there could
    separate the inputs (too correlated, or too few lines for a window's own input matrix to be
    regular), rad/s
    """

    omega: np.ndarray
    response: np.ndarray
    coherence: np.ndarray
    std_log: np.ndarray
    multiple_coherence: np.ndarray
    input_coherence: np.ndarray | None
    averages: np.ndarray
    windows: np.ndarray
    inseparable_omega: np.ndarray


def combine(
    estimates: Sequence[Smoothed],
    lengths_s: Sequence[float],
    time_correlation: np.ndarray,
    veto: tuple[np.ndarray, np.ndarray] | None = None,
) -> Composite:
    """Combine the estimates of several windows on one grid (see the module docstring);
    ``lengths_s``: the windows' lengths, s, longest first; ``time_correlation[j, k]`` is
    ``<c_j c_k> / sqrt(<c_j^2> <c_k^2>)`` of windows ``j, k``. The points are window 0's bins.
    ``veto``: the bins of a longer window and its input coherence and averages there
    (:func:`~app.identification.binning.line_separability`, ``(2, B)``): every window's bin
    where that window finds the inputs inseparable is left out."""
    bins = np.unique(np.concatenate([e.bins for e in estimates]))
    stack = _Stack.of(estimates, bins)
    separable = stack.separable
    if veto is not None and stack.separability is not None:
        separable &= ~_inseparable(veto, bins)
    longest = stack.present[0, 0]  # the grid: the bins of the longest window's lines
    present = stack.present & separable[:, None, :] & longest
    kept = present.any(axis=(0, 1))
    omega = np.nan_to_num(stack.omega[0], nan=1.0)
    moved = stack.slope * np.nan_to_num(omega - stack.omega)[:, None, :]  # to the point's omega
    stack = replace(stack, response=stack.response * np.exp(moved))
    rho = _correlation(stack, time_correlation)
    stated = np.maximum(stack.random, RELATIVE_ERROR_FLOOR)  # (K, P, B)
    bias = np.hypot(stack.bias, _length_bias(stack, stated, present, np.asarray(lengths_s), rho))
    far = np.abs(moved) > BIAS_LIMIT * stated  # the mode may bend in between
    stranded = ~(present & ~far).any(axis=0)  # no window near enough: the far ones, stated so
    present &= ~far | stranded
    bias = np.where(far, np.hypot(bias, np.abs(moved)), bias)
    valid = present & (bias <= BIAS_LIMIT * stated)
    total = np.where(present, np.hypot(stated, bias), np.inf)
    alone = ~valid.any(axis=0) & present.any(axis=0)
    valid |= alone & (total == total.min(axis=0))
    weight = np.where(valid, np.maximum(stack.random, NOISE_FREE) ** -2.0, 0.0)  # (K, P, B)
    total_weight = np.where(kept, weight.sum(axis=0), 1.0)
    reference = np.take_along_axis(stack.response, weight.argmax(axis=0)[None], axis=0)[0]
    log_ratio = np.log(np.where(valid, stack.response, 1.0) / reference)
    response = reference * np.exp(np.sum(weight * log_ratio, axis=0) / total_weight)
    scaled = weight * np.where(valid, stack.random, 0.0)  # (K, P, B)
    random = np.sqrt(np.einsum("jpb,jkb,kpb->pb", scaled, rho, scaled))
    combined_bias = np.sum(weight * np.where(valid, bias, 0.0), axis=0)
    random = np.maximum(random / total_weight, RELATIVE_ERROR_FLOOR)
    std_log = np.hypot(random, combined_bias / total_weight)
    coherence = np.sum(weight * np.nan_to_num(stack.coherence), axis=0) / total_weight
    used = valid.any(axis=1)  # (K, B): windows used by any pair
    averages = np.max(np.where(used, stack.averages, 0.0), axis=0)
    return Composite(
        omega=omega[kept],
        response=response[:, kept],
        coherence=coherence[:, kept],
        std_log=std_log[:, kept],
        multiple_coherence=_by_averages(stack.multiple_coherence, used, stack)[:, kept],
        input_coherence=None
        if stack.input_coherence is None
        else _by_averages(stack.input_coherence[:, None], used, stack)[0, kept],
        averages=averages[kept],
        windows=valid.sum(axis=0)[:, kept],
        inseparable_omega=stack.omega[0, ~kept & longest],
    )  # fmt: skip


@dataclass(frozen=True)
class _Stack:
    """The windows' estimates on the union of their bins, ``(K, ..., B)``; NaN where absent."""

    present: np.ndarray  # (K, P, B)
    omega: np.ndarray  # (K, B)
    response: np.ndarray
    coherence: np.ndarray
    random: np.ndarray
    bias: np.ndarray
    slope: np.ndarray
    averages: np.ndarray  # (K, B)
    bandwidth: np.ndarray  # (K, B), rad/s
    multiple_coherence: np.ndarray  # (K, C, B)
    input_coherence: np.ndarray | None  # (K, B)
    separability: np.ndarray | None  # (K, 2, B): pooled input coherence and its averages

    @classmethod
    def of(cls, estimates: Sequence[Smoothed], bins: np.ndarray) -> "_Stack":
        position = [np.searchsorted(bins, e.bins) for e in estimates]

        def spread(name: str, fill: complex | float = np.nan) -> np.ndarray:
            first = getattr(estimates[0], name)
            out = np.full((len(estimates), *first.shape[:-1], bins.size), fill, first.dtype)
            for k, e in enumerate(estimates):
                out[k][..., position[k]] = getattr(e, name)
            return out

        omega = spread("omega")
        pairs = estimates[0].response.shape[0]
        present = np.broadcast_to(np.isfinite(omega)[:, None, :], (omega.shape[0], pairs,
                                                                   bins.size)).copy()  # fmt: skip
        return cls(
            present=present,
            omega=omega,
            response=spread("response", 1.0 + 0j),
            coherence=spread("coherence"),
            random=np.nan_to_num(spread("random"), nan=np.inf),
            bias=np.nan_to_num(spread("bias"), nan=np.inf),
            slope=spread("slope", 0j),
            averages=np.nan_to_num(spread("averages")),
            bandwidth=np.nan_to_num(spread("bandwidth")),
            multiple_coherence=spread("multiple_coherence"),
            input_coherence=None
            if estimates[0].input_coherence is None
            else spread("input_coherence"),
            separability=None if estimates[0].separability is None else spread("separability"),
        )

    @property
    def separable(self) -> np.ndarray:
        """``(K, B)``: the window's bin exists, the inputs are separable there by the pooled
        test and by the bin's own input matrix (:data:`INSEPARABLE_COHERENCE`), and no longer
        window present there finds them inseparable by the pooled test: a shorter window's
        wider main lobe only mixes in input power from beside a band where the inputs move
        together (a rudder that follows the aileron except outside 3-6 rad/s: a 10.8 s window
        saw them at coherence 0.85 where the 25.6 s and 60 s ones saw 0.987 and 0.999, and its
        estimate was 5.6 dB off). A bin whose own matrix is singular (too few lines) vetoes
        nothing."""
        present = self.present[:, 0, :]
        if self.separability is None or self.input_coherence is None:
            return present  # one input, or single-input ratios: nothing to separate
        apart = present & _apart(self.separability[:, 0], self.separability[:, 1])
        own = apart & (np.nan_to_num(self.input_coherence, nan=1.0) <= INSEPARABLE_COHERENCE)
        vetoed = np.cumsum(present & ~apart, axis=0) > 0  # windows are longest first
        return np.asarray(own & ~vetoed)


def _apart(pooled: np.ndarray, averages: np.ndarray) -> np.ndarray:
    """Where a pooled input coherence of ``averages`` equivalent averages is below
    :data:`INSEPARABLE_COHERENCE` by two standard deviations of its estimate."""
    limit = INSEPARABLE_COHERENCE
    error = np.sqrt(2.0) * (1.0 - limit) * np.sqrt(limit / np.maximum(averages, 1.0))
    return np.asarray(np.nan_to_num(pooled, nan=1.0) <= limit - 2.0 * error)


def _inseparable(veto: tuple[np.ndarray, np.ndarray], bins: np.ndarray) -> np.ndarray:
    """``(B,)`` over ``bins``: True where the veto window finds the inputs not apart at the bin,
    or, at a bin between two of its lines, at either bin it holds beside it.

    The veto window's lines are further apart than the log bins at low frequency (an 80 s
    window's every 0.079 rad/s, the bins of 100 over 0.39-12.8 rad/s 0.045 rad/s wide at
    1.3 rad/s), and the whole record's bins fall between them. Its pooled coherence at a held
    bin spans the neighbouring bins (:data:`~app.identification.binning.SEPARABILITY_AVERAGES`
    of them), so the verdicts of the held bins on either side cover the bins between: a bin
    that neither decided escaped the veto, and two sweeps flown at once, up and down, crossing
    at 1.1 rad/s next to a Dutch roll at 1.5 rad/s, kept points there 5 dB off at a stated
    0.4 dB."""
    held, separability = veto
    if held.size == 0:
        return np.zeros(bins.size, dtype=bool)
    together = ~_apart(*separability)
    above = np.minimum(np.searchsorted(held, bins), held.size - 1)  # first held >= the bin
    below = np.maximum(np.searchsorted(held, bins, side="right") - 1, 0)  # last held <= it
    inside = (bins >= held[0]) & (bins <= held[-1])  # beyond its lines the window says nothing
    return np.asarray(inside & (together[above] | together[below]))


def _correlation(stack: "_Stack", time_correlation: np.ndarray) -> np.ndarray:
    """``rho_jk`` of the windows' random errors at each point, ``(K, K, B)``."""
    band = np.maximum(stack.bandwidth, 1e-300)  # (K, B)
    nested = np.sqrt(np.minimum(band[:, None], band[None]) / np.maximum(band[:, None], band[None]))
    return np.asarray(nested * time_correlation[:, :, None])


def _length_bias(
    stack: "_Stack", stated: np.ndarray, present: np.ndarray, lengths: np.ndarray, rho: np.ndarray
) -> np.ndarray:
    """Each window's bias, from the disagreement of the two longest windows at the point,
    ``(K, P, B)``.

    A Hann-windowed estimate's leading bias falls with the window's length ``T``: the response
    that outlasts a segment (a lightly damped mode ringing after a sweep has passed it) is lost
    to the cross spectrum in proportion to ``1 / T``, the smoothing over the main lobe as
    ``1 / T^2``. Taking the slower, first-order law, ``g_k = g + c / T_k``, the two longest
    windows ``1, 2`` present at the point give ``|c| = |g_1 - g_2| / (1 / T_2 - 1 / T_1)``
    (Richardson's extrapolation), and window ``k``'s bias is ``|c| / T_k``. The difference
    counts beyond three of its standard deviations only, ``max(0, d^2 - 9 v)`` per component
    (log magnitude, phase; the extrapolation multiplies it by up to 2.5, noise and all),
    ``v`` the variance of the difference of the two correlated estimates, the larger component
    taken. With one window present there is no evidence, and no bias is stated."""
    count = lengths.size
    rank = np.cumsum(present, axis=0)  # 1 at the longest present window, 2 at the next
    first = np.argmax(rank == 1, axis=0)  # (P, B)
    second = np.argmax(rank == 2, axis=0)
    two = (rank[-1] >= 2) if count > 1 else np.zeros(first.shape, dtype=bool)

    def take(a: np.ndarray, k: np.ndarray) -> np.ndarray:
        return np.asarray(np.take_along_axis(a, k[None], axis=0)[0])

    g1, g2 = np.log(take(stack.response, first)), np.log(take(stack.response, second))
    s1 = np.where(two, take(stated, first), 0.0)
    s2 = np.where(two, take(stated, second), 0.0)
    r12 = rho[first, second, np.arange(first.shape[-1])[None, :]]
    v = s1**2 + s2**2 - 2.0 * r12 * s1 * s2
    d = np.where(two, g1 - g2, 0.0)
    excess = np.maximum(np.maximum(d.real**2, d.imag**2) - 9.0 * v, 0.0)
    spacing = np.abs(1.0 / lengths[second] - 1.0 / lengths[first])
    c = np.where(two, np.sqrt(excess) / np.where(two, spacing, 1.0), 0.0)
    return np.asarray(c[None] / lengths[:, None, None])


def _by_averages(values: np.ndarray, used: np.ndarray, stack: _Stack) -> np.ndarray:
    """``(K, X, B)`` values averaged over the windows used, weighted by their averages."""
    weight = np.where(used, stack.averages, 0.0)[:, None, :]
    total = weight.sum(axis=0)
    return np.asarray(
        np.sum(weight * np.nan_to_num(values), axis=0) / np.where(total > 0, total, 1.0)
    )

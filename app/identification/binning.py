"""Line spectra merged onto a log-spaced grid, with a standard deviation that covers the merge.

The spectral matrices of the lines inside one log bin are summed (frequency-domain smoothing,
as in Bendat and Piersol, *Random Data*, 4th ed., sec. 11.5.2), each point's estimate is the
conditioned ``H = G_xx^-1 G_xy`` of the ``q`` inputs (ch. 7; H1 for one input), and the point's
standard deviations account for the three errors the smoothing brings:

- **Random error.** The noise power at each line is measured from the scatter of the line's
  segments about its own estimate, ``G_nn = G_yy - G_xy^H G_xx^-1 G_xy``, which is unbiased once
  divided by ``K (1 - q/K_e)`` (``K`` segments, ``K_e`` of them independent). The error of a
  pair is that of H1 with the pair's partial coherence in place of the coherence (the input's
  power not explained by the other input, ``1 / [G_xx^-1]_ii``, in place of ``G_xx``). It is
  pooled over neighbouring bins to ``NOISE_DOF`` degrees of freedom, so that a standard
  deviation estimated from few segments does not give a heavy-tailed residual (with ``n``
  averages and the coherence of the same ``n``, the squared residual over the stated variance
  has mean ``n/(n-1) * (2n-2)/(2n-4)``: 2 for four records, instead of 1). The coherence is the
  fraction of the output power that the input explains with that noise power,
  ``gamma^2 = |H|^2 G_xx / (|H|^2 G_xx + G_nn)``, so that the stated error is the H1 random
  error ``sqrt((1 - gamma^2) / (2 n_d gamma^2))`` of each point's equivalent averages ``n_d``.
- **Smoothing bias.** A point averages the response over its lines (and each line over the
  segment window's main lobe), weighted by the input power. At the weighted centroid the
  first-order term cancels and the bias is ``(1/2) (g'' + g'^2) V`` in ``g = ln H``, ``V`` the
  variance of the frequencies averaged (the lines' spread plus ``v_w`` line spacings squared
  for the window: 1/3 for a Hann window, 0 for the exact DFT of whole periods). A lightly
  damped mode, ``|g''| ~ 1 / (zeta omega_n)^2``, makes it large. The curvature is taken from a
  first estimate on the grid (a quadratic through five neighbouring points, less its expected
  noise), and each bin keeps only its central lines, as many as hold the bias to
  ``BIAS_FRACTION`` of the stated random error.
- What bias remains (the window's share, which no narrowing removes, or a curvature the grid
  cannot resolve) is added in quadrature to the stated standard deviation.
- **Merging error.** With two inputs, the variation of one input's response across a point's
  lines leaks into the other's estimate through their sample cross-spectrum; its first-order
  term is computed from the lines and subtracted (:func:`_merge_error`).
"""

from dataclasses import dataclass
from functools import cached_property
from typing import cast

import numpy as np

from app.identification.measurement import RELATIVE_ERROR_FLOOR, h1_relative_error

NOISE_DOF = 100.0
"""Degrees of freedom of each point's noise power, pooled over neighbouring bins: the squared
residual over the stated variance then has mean ``100/98``, against 1 for a known noise."""

CURVATURE_POINTS = 5
"""Points of the first estimate a curvature is fitted to (a quadratic in frequency)."""

SEPARABILITY_AVERAGES = 20.0
"""Fewest equivalent independent averages ``n_d`` behind the input coherence that decides
whether two inputs can be separated at a point (:attr:`Smoothed.separability`): pooled over
neighbouring bins until they hold as many. With ``n_d`` averages the coherence estimate of two
independent inputs is ``Beta(1, n_d - 1)`` distributed, of mean ``1 / n_d`` (its noise floor,
0.05 here) and ``P(g^2 > x) = (1 - x)^(n_d - 1)``: 1e-15 beyond the decision threshold near
0.84 (:data:`~app.identification.composite.INSEPARABLE_COHERENCE`), while a coherence of 0.9
is biased by ``(1 - g^2)^2 / n_d`` = 5e-4 only (Bendat and Piersol, *Random Data*, 4th ed.,
sec. 9.2.3). A bin of one line of one segment has ``n_d = 1`` and a coherence of exactly 1
whatever the inputs: it tells nothing."""

BIAS_FRACTION = 0.25
"""Largest smoothing bias a bin may keep, as a fraction of its random error (it adds 3 % to the
variance, and is stated in the standard deviation)."""


@dataclass(frozen=True)
class LineSpectra:
    """Spectra at the spectral lines of an estimate with ``q`` inputs, summed over every segment.

    Attributes
    ----------
    omega : frequencies of the lines, rad/s, increasing, shape ``(L,)``
    gxx : input cross-spectral matrix ``G_ij = sum X_i^* X_j``, ``(q, q, L)``, Hermitian
    gxy : input-output cross spectra ``G_ic = sum X_i^* Y_c``, ``(q, C, L)`` for ``C`` outputs
    gyy : output auto-spectra, ``(C, L)``
    resolution : spacing of the spectral lines of one segment, rad/s (``2 pi / T_segment``)
    window : the segment window (its samples), for the correlation of neighbouring lines
    segments : number of segments summed (all records)
    segment_averages : independent segments they are equivalent to (overlap corrected)
    conditioned : True: each pair conditioned on the other input (``H = G_xx^-1 G_xy``);
        False: the single-input ratio ``G_iy / G_ii`` of each input alone, as if the other did
        not move (biased when both move: for comparison only)
    noise_from_bins : True when each line holds too few segments to measure the noise (one
        transform of each whole record): the noise is then the scatter of a bin's lines about
        a response linear in frequency across the bin (:func:`_local_linear_noise`), which
        the rectangular window leaves independent

    The spectra share one arbitrary scale, which cancels in every ratio.
    """

    omega: np.ndarray
    gxx: np.ndarray
    gxy: np.ndarray
    gyy: np.ndarray
    resolution: float
    window: np.ndarray
    segments: int
    segment_averages: float
    conditioned: bool = True
    noise_from_bins: bool = False

    @property
    def inputs(self) -> int:
        return int(self.gxx.shape[0])

    @property
    def regressors(self) -> np.ndarray:
        """The input matrix each pair's estimate solves with: ``G_xx``, or its diagonal."""
        return self.gxx if self.conditioned else _diagonal(self.gxx)

    @cached_property
    def window_variance(self) -> float:
        """Variance of the window's spectral kernel ``|W|^2`` on the line grid, in lines
        squared: 1/3 for Hann, 0 for a rectangular window (the exact DFT of whole periods)."""
        power = np.abs(np.fft.fft(self.window)) ** 2
        k = np.fft.fftfreq(self.window.size, 1.0 / self.window.size)
        return float(np.sum(k**2 * power) / np.sum(power))

    @cached_property
    def line_correlation(self) -> np.ndarray:
        """``rho_j``, the correlation of the spectra of one segment's lines ``j = 1, 2, ...``
        apart (up to half the window's lines), up to the last above 1e-12 (Hann: two; none for
        a rectangular window)."""
        leakage = np.abs(np.fft.fft(self.window**2)) ** 2
        rho = leakage[1 : self.window.size // 2 + 1] / leakage[0]
        return np.asarray(rho[: np.flatnonzero(rho > 1e-12).max(initial=-1) + 1])


@dataclass(frozen=True)
class Smoothed:
    """The points of an estimate on the log grid; ``P = C q`` pairs, output-major (the pairs of
    output ``c`` are rows ``c q`` to ``c q + q - 1``).

    Attributes
    ----------
    bins : index of each point's log bin among the ``points`` of the grid, ``(B,)``
    omega : centroid of each point's lines, weighted by input power, rad/s, ``(B,)``
    response : conditioned estimate ``H = G_xx^-1 G_xy`` (H1 for one input), ``(P, B)``
    coherence : partial coherence of each pair (the ordinary coherence for one input):
        ``|H|^2 G_ii.x / (|H|^2 G_ii.x + G_nn)`` with ``G_ii.x = 1 / [G_xx^-1]_ii`` the input's
        power not explained by the other input and ``G_nn`` the pooled noise power, ``(P, B)``
    multiple_coherence : fraction of each output's power the inputs explain, ``(C, B)``
    input_coherence : coherence between the two inputs, ``(B,)``; None for one input
    separability : the input coherence over the neighbouring bins around each point that
        hold :data:`SEPARABILITY_AVERAGES` (all bins when fewer), and its averages ``n_d``,
        ``(2, B)``; None for one input or the single-input ratios (no separation is made)
    random : random error of ``ln|H|`` and of the phase (rad), ``(P, B)`` (not floored: the
        composite weighs windows by it)
    bias : the remaining smoothing bias of ``ln H``, ``(P, B)``
    slope : ``d ln H / d omega`` of the first estimate at the point (complex), s/rad, ``(P, B)``
    averages : equivalent independent averages of each point, ``(B,)``
    bandwidth : the band each point averages over, its equivalent independent lines times the
        line spacing, rad/s, ``(B,)``
    """

    bins: np.ndarray
    omega: np.ndarray
    response: np.ndarray
    coherence: np.ndarray
    multiple_coherence: np.ndarray
    input_coherence: np.ndarray | None
    random: np.ndarray
    bias: np.ndarray
    slope: np.ndarray
    averages: np.ndarray
    bandwidth: np.ndarray
    separability: np.ndarray | None = None

    @property
    def std_log(self) -> np.ndarray:
        """The stated standard deviation: random error (floored at
        :data:`~app.identification.measurement.RELATIVE_ERROR_FLOOR`) and bias in quadrature,
        ``(P, B)``."""
        return np.asarray(np.hypot(np.maximum(self.random, RELATIVE_ERROR_FLOOR), self.bias))


@dataclass(frozen=True)
class _Sums:
    """Bin sums of some of the lines, and the quantities derived from them."""

    omega: np.ndarray
    gxx: np.ndarray  # (q, q, B)
    regressors: np.ndarray  # G_xx or its diagonal, (q, q, B)
    gxy: np.ndarray  # (q, C, B)
    noise: np.ndarray  # noise power expected in the bin, (q, C, B)
    averages: np.ndarray
    variance: np.ndarray  # weighted variance of the frequencies averaged, rad^2/s^2

    @property
    def conditioned(self) -> np.ndarray:
        """``H = G_xx^-1 G_xy``, ``(q, C, B)``."""
        return solve(self.regressors, self.gxy)

    @property
    def response(self) -> np.ndarray:
        return _pairs(self.conditioned)

    @property
    def coherence(self) -> np.ndarray:
        """Partial coherence per pair, ``(P, B)``."""
        inverse_diagonal = np.real(np.diagonal(inverse(self.regressors), axis1=0, axis2=1)).T
        explained = np.abs(self.conditioned) ** 2 / inverse_diagonal[:, None, :]
        return _pairs(explained / (explained + self.noise))

    @property
    def multiple_coherence(self) -> np.ndarray:
        """Fraction of each output's power the inputs explain, ``(C, B)``."""
        explained = np.real(np.sum(self.gxy.conj() * self.conditioned, axis=0))
        explained = np.maximum(explained, 0.0)
        return np.asarray(explained / (explained + self.noise[0]))

    @property
    def input_coherence(self) -> np.ndarray | None:
        if self.gxx.shape[0] == 1:
            return None
        g = self.gxx
        return np.asarray(np.abs(g[0, 1]) ** 2 / np.real(g[0, 0] * g[1, 1]))

    @property
    def random_error(self) -> np.ndarray:
        return np.asarray(h1_relative_error(self.coherence, None) / np.sqrt(self.averages))


def _diagonal(gxx: np.ndarray) -> np.ndarray:
    """``G_xx`` with its off-diagonal terms set to zero."""
    return np.asarray(gxx * np.eye(gxx.shape[0])[(...,) + (None,) * (gxx.ndim - 2)])


def _pairs(per_input: np.ndarray) -> np.ndarray:
    """``(q, C, B)`` -> ``(C q, B)``, output-major."""
    q, c, b = per_input.shape
    return np.swapaxes(per_input, 0, 1).reshape(c * q, b)


def inverse(gxx: np.ndarray) -> np.ndarray:
    """``G_xx^-1`` of ``(q, q, ...)`` matrices, in closed form for ``q`` = 1 or 2."""
    if gxx.shape[0] == 1:
        return np.asarray(1.0 / gxx)
    det = np.real(gxx[0, 0] * gxx[1, 1]) - np.abs(gxx[0, 1]) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):  # collinear inputs: left out later
        return np.asarray(np.array([[gxx[1, 1], -gxx[0, 1]], [-gxx[1, 0], gxx[0, 0]]]) / det)


def solve(gxx: np.ndarray, gxy: np.ndarray) -> np.ndarray:
    """``G_xx^-1 G_xy``: ``(q, q, ...)`` by ``(q, C, ...)`` -> ``(q, C, ...)``."""
    return np.asarray(np.einsum("ij...,jc...->ic...", inverse(gxx), gxy))


def line_noise(lines: LineSpectra) -> np.ndarray:
    """Each line's scatter about its own estimate, ``(q, C, L)``: conditioned, the output power
    no input explains, ``G_yy - G_xy^H G_xx^-1 G_xy``, the same for every input; single-input,
    ``G_yy - |G_iy|^2 / G_ii`` per input. At least 0."""
    terms = np.real(lines.gxy.conj() * solve(lines.regressors, lines.gxy))  # (q, C, L)
    explained = np.sum(terms, axis=0, keepdims=True) if lines.conditioned else terms
    return np.asarray(np.maximum(lines.gyy - explained, 0.0) * np.ones((lines.inputs, 1, 1)))


def smooth(lines: LineSpectra, band: tuple[float, float], points: int) -> Smoothed:
    """Merge ``lines`` into ``points`` log-spaced bins over ``band`` (rad/s); bins that hold no
    line are left out. See the module docstring for the method."""
    bins, index = _bin_index(lines.omega, band, points)
    scatter = line_noise(lines)
    pilot = _sums(lines, scatter, index, np.ones(index.size, dtype=bool))
    curvature, slope = _curvature(pilot)
    kept = _central_lines(index, _allowed_lines(lines, index, pilot, curvature))
    final = _sums(lines, scatter, index, kept)
    response = final.response
    if lines.conditioned and lines.inputs > 1:
        response = response - _merge_error(lines, index, kept, final, slope)
    return Smoothed(
        bins=bins,
        omega=final.omega,
        response=response,
        coherence=final.coherence,
        multiple_coherence=final.multiple_coherence,
        input_coherence=final.input_coherence,
        random=final.random_error,
        bias=0.5 * curvature * final.variance,
        slope=slope,
        averages=final.averages,
        bandwidth=final.averages / lines.segment_averages * lines.resolution,
        separability=_separability(pilot) if lines.conditioned and lines.inputs > 1 else None,
    )


def _separability(pilot: _Sums) -> np.ndarray:
    """The input coherence ``|G_12|^2 / (G_11 G_22)`` of the input matrices summed over the
    bins around each bin that hold :data:`SEPARABILITY_AVERAGES` of ``pilot`` (every line of
    each bin), and the averages summed, ``(2, B)``: frequency smoothing of the input spectra
    over adjacent bins (Bendat and Piersol sec. 11.5.2), so that the coherence has a meaning."""
    first, stop = _neighbourhoods(pilot.averages, SEPARABILITY_AVERAGES)
    terms = np.stack([pilot.gxx[0, 0].real, pilot.gxx[1, 1].real, pilot.gxx[0, 1].real,
                      pilot.gxx[0, 1].imag, pilot.averages])  # fmt: skip
    total = np.concatenate([np.zeros((terms.shape[0], 1)), np.cumsum(terms, axis=-1)], axis=-1)
    g11, g22, re12, im12, averages = total[:, stop] - total[:, first]
    return np.stack([(re12**2 + im12**2) / (g11 * g22), averages])


def line_separability(
    lines: LineSpectra, band: tuple[float, float], points: int
) -> tuple[np.ndarray, np.ndarray]:
    """The bins of ``lines`` on the grid of ``points`` over ``band`` (rad/s), and at each the
    input coherence conditioned line by line, pooled over the neighbouring bins that hold
    :data:`SEPARABILITY_AVERAGES`, with those averages, ``(2, B)``.

    Each line's residual of one input given the other, ``G_11.2 = G_11 - |G_12|^2 / G_22``
    (the power the other input does not predict at that line, estimated from the line's
    ``K_e`` equivalent segments, low by ``1 - 1/K_e`` on average), is summed over the pooled
    lines; the coherence is ``1 - sum G_11.2 / ((1 - 1/K_e) sum G_11)``, the larger of the two
    inputs' ways round. Unlike the coherence of the summed matrices
    (:func:`_separability`), this allows the relation between the inputs to vary across the
    pooled band: an aileron that a wings-leveller drives through the Dutch roll follows the
    rudder with a phase that turns by 180 degrees across a band the pooling spans."""
    bins, index = _bin_index(lines.omega, band, points)
    starts = np.flatnonzero(np.diff(index, prepend=-1))
    count = np.diff(starts, append=index.size).astype(float)
    g11, g22 = lines.gxx[0, 0].real, lines.gxx[1, 1].real
    cross = np.abs(lines.gxx[0, 1]) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        residual = np.stack([g11 - cross / g22, g22 - cross / g11])  # (2, L)
    residual = np.nan_to_num(np.maximum(residual, 0.0))
    averages = lines.segment_averages * _line_averages(lines, count)
    first, stop = _neighbourhoods(averages, SEPARABILITY_AVERAGES)
    terms = np.concatenate([_bin_sums(starts, np.stack([g11, g22])),
                            _bin_sums(starts, residual), averages[None]])  # fmt: skip
    total = np.concatenate([np.zeros((terms.shape[0], 1)), np.cumsum(terms, axis=-1)], axis=-1)
    power, left, summed = np.split(total[:, stop] - total[:, first], [2, 4])
    unbiased = 1.0 - 1.0 / max(lines.segment_averages, 1.0 + 1e-9)
    with np.errstate(divide="ignore", invalid="ignore"):
        coherence = np.max(1.0 - left / (unbiased * power), axis=0)
    return bins, np.stack([np.nan_to_num(coherence, nan=1.0), summed[0]])


def _bin_index(
    omega: np.ndarray, band: tuple[float, float], points: int
) -> tuple[np.ndarray, np.ndarray]:
    """The log-spaced bins that hold a line (their indices among ``points``), and each line's
    position among them."""
    edges = np.geomspace(band[0], band[1], points + 1)
    index = np.clip(np.searchsorted(edges, omega, side="right") - 1, 0, points - 1)
    bins, position = np.unique(index, return_inverse=True)
    return bins, position


def _sums(lines: LineSpectra, scatter: np.ndarray, bins: np.ndarray, kept: np.ndarray) -> _Sums:
    """Bin sums over the ``kept`` lines, with the noise power pooled over neighbouring bins."""
    bins, omega = bins[kept], lines.omega[kept]
    gxx, gxy, scatter = lines.gxx[..., kept], lines.gxy[..., kept], scatter[..., kept]
    starts = np.flatnonzero(np.diff(bins, prepend=-1))  # every bin keeps a line
    count = np.diff(starts, append=bins.size).astype(float)
    power = np.real(np.diagonal(gxx)).T  # (q, L): each input's auto-spectrum
    weight = np.sum(power / np.sum(power, axis=-1, keepdims=True), axis=0)  # inputs alike
    summed_weight, centroid, spread = _bin_sums(starts, np.stack([weight, weight * omega,
                                                                  weight * omega**2]))  # fmt: skip
    centroid = centroid / summed_weight
    spread = spread / summed_weight - centroid**2
    fitted = lines.inputs if lines.conditioned else 1  # responses fitted at each line
    averages = lines.segment_averages * _line_averages(lines, count)
    summed_gxx, summed_gxy = _bin_sums(starts, gxx), _bin_sums(starts, gxy)
    if lines.noise_from_bins:
        residual, weight = _local_linear_noise(lines, kept, starts, count, fitted)
        dof = 2.0 * weight
    else:
        independent = 1.0 - fitted / lines.segment_averages  # E[scatter] / (K sigma^2)
        residual = _bin_sums(starts, scatter)
        weight, dof = count * lines.segments * independent, 2.0 * averages * independent
    noise_per_line = _pooled(residual.reshape(-1, residual.shape[-1]), weight=weight, dof=dof)
    noise_per_line = noise_per_line.reshape(*scatter.shape[:2], -1)
    return _Sums(
        omega=centroid,
        gxx=summed_gxx,
        regressors=summed_gxx if lines.conditioned else _diagonal(summed_gxx),
        gxy=summed_gxy,
        noise=noise_per_line * count * lines.segments,
        averages=averages,
        variance=np.maximum(spread, 0.0) + lines.window_variance * lines.resolution**2,
    )


def _local_linear_noise(
    lines: LineSpectra, kept: np.ndarray, starts: np.ndarray, count: np.ndarray, fitted: int
) -> tuple[np.ndarray, np.ndarray]:
    """Each bin's noise power from its lines' scatter about a response linear in frequency
    across the bin, ``(q, C, B)``, and the residual's degrees of freedom per bin ``(B,)``: the
    local polynomial method (Pintelon et al., *Automatica* 46(1), 2010) at degree 1.

    One transform of a whole record has one segment per line, so the noise is measured across a
    bin's ``K`` lines. About the bin's single estimate, the scatter would also count how much the
    response itself changes across the bin (its slope), and state the noise too high where the
    response is steep; about a line fitted to ``H(omega)`` it counts the noise alone, with
    ``K - 2 q`` of ``K`` degrees of freedom left. A bin of one line has no slope to fit: its
    scatter is about its single estimate, ``K - q`` left."""
    omega, gxx, gxy = lines.omega[kept], lines.gxx[..., kept], lines.gxy[..., kept]
    gyy = _bin_sums(starts, lines.gyy[:, kept])
    mean = _bin_sums(starts, omega) / count
    d = (omega - np.repeat(mean, count.astype(int))) / lines.resolution  # lines from the middle
    q = lines.inputs
    top = np.concatenate([gxx, gxx * d], axis=1)
    gzz = _bin_sums(starts, np.concatenate([top, top * d]))  # (2q, 2q, B): [X, X d] regressors
    gzy = _bin_sums(starts, np.concatenate([gxy, gxy * d]))  # (2q, C, B)
    sloped = (count > 1) & (count * lines.segments > 2 * fitted)
    gzz[q:, :, ~sloped] = gzz[:, q:, ~sloped] = gzy[q:, :, ~sloped] = 0.0  # no slope fitted
    groups = [np.arange(q)] if lines.conditioned else [np.array([i]) for i in range(q)]
    residual = np.empty((len(groups), gyy.shape[0], count.size))
    for i, inputs in enumerate(groups):  # conditioned: one group, the same for every input
        both = np.concatenate([inputs, inputs + q])
        a = np.moveaxis(gzz[np.ix_(both, both)], -1, 0)  # (B, 2n, 2n)
        b = np.moveaxis(gzy[both], -1, 0)  # (B, 2n, C)
        terms = np.linalg.pinv(a, hermitian=True) @ b  # pinv: zero or rank-deficient slopes
        residual[i] = np.maximum(gyy - np.real(np.sum(b.conj() * terms, axis=1)).T, 0.0)
    weight = np.maximum(count * lines.segments - np.where(sloped, 2, 1) * fitted, 0.0)
    return residual * np.ones((q, 1, 1)), weight


def _bin_sums(starts: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Sums of ``values[..., line]`` over the lines of each bin, ``(..., B)``: the lines are in
    order of their bins, and bin ``b``'s start at ``starts[b]``."""
    return np.add.reduceat(values, starts, axis=-1)


def _pooled(noise: np.ndarray, weight: np.ndarray, dof: np.ndarray) -> np.ndarray:
    """``sum noise / sum weight`` over the consecutive bins around each bin that hold
    ``NOISE_DOF`` degrees of freedom ``dof`` (all of them when there are fewer)."""
    first, stop = _neighbourhoods(dof, NOISE_DOF)
    total_noise = np.concatenate([np.zeros((noise.shape[0], 1)), np.cumsum(noise, axis=-1)], -1)
    total_weight = np.concatenate([[0.0], np.cumsum(weight)])
    pooled = total_noise[:, stop] - total_noise[:, first]
    return np.asarray(pooled / (total_weight[stop] - total_weight[first]))


def _neighbourhoods(amount: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """Per bin, the first and one-past-the-last of the consecutive bins around it (itself
    included) whose ``amount`` sums to ``width`` (all bins when they hold less), centred on it
    where the ends allow."""
    edges = np.concatenate([[0.0], np.cumsum(amount)])
    width = min(width, edges[-1])
    low = np.clip(0.5 * (edges[:-1] + edges[1:]) - 0.5 * width, 0.0, edges[-1] - width)
    index = np.arange(amount.size)
    first = np.minimum(np.searchsorted(edges, low, side="right") - 1, index)
    stop = np.maximum(np.searchsorted(edges, low + width, side="left") - 1, index) + 1
    return first, stop


# -- the smoothing bias --------------------------------------------------------------------------
def _curvature(pilot: _Sums) -> tuple[np.ndarray, np.ndarray]:
    """``|g'' + g'^2|`` of ``g = ln H`` at each point, 1/(rad/s)^2, ``(C, B)``: from a quadratic
    fitted to the ``CURVATURE_POINTS`` nearest points of the first estimate (weighted by their
    random error, floored at 1 %; each phase taken relative to the point's, within pi), less
    twice its own noise in quadrature (zero when it is not detected)."""
    size = min(CURVATURE_POINTS, pilot.omega.size)
    if size < 3:
        zeros = np.zeros(pilot.response.shape)
        return zeros, zeros
    first = np.clip(np.arange(pilot.omega.size) - size // 2, 0, pilot.omega.size - size)
    near = first[:, None] + np.arange(size)  # (B, size)
    g = np.log(pilot.response[:, near] / pilot.response[..., None])  # each phase within pi
    x = pilot.omega[near] - pilot.omega[:, None]
    design = np.stack([np.ones_like(x), x, x**2], axis=-1)  # (B, size, 3)
    weight = np.maximum(pilot.random_error, RELATIVE_ERROR_FLOOR)[:, near] ** -2  # (C, B, size)
    normal = np.einsum("bki,cbk,bkj->cbij", design, weight, design)
    covariance = np.linalg.inv(normal)
    coef = np.einsum("cbij,bkj,cbk,cbk->cbi", covariance, design, weight, g)
    slope, second = coef[..., 1], 2.0 * coef[..., 2]
    curvature = second + slope**2
    noise2 = 2.0 * (4.0 * covariance[..., 2, 2] + 4.0 * np.abs(slope) ** 2 * covariance[..., 1, 1])
    return np.sqrt(np.maximum(np.abs(curvature) ** 2 - 4.0 * noise2, 0.0)), slope


def _merge_error(
    lines: LineSpectra, index: np.ndarray, kept: np.ndarray, sums: _Sums, slope: np.ndarray
) -> np.ndarray:
    """The first-order error of solving one ``H`` for all of a point's lines, ``(P, B)``:
    ``(sum_l G_l)^-1 sum_l (omega_l - omega_c) G_l H'``, with ``G_l`` the input matrix of each
    kept line, ``omega_c`` the point's centroid and ``H' = H g'`` the slope of the first
    estimate (``slope``: ``g' = d ln H / d omega``, ``(P, B)``).

    Each line holds ``G_l H(omega_l)``, and ``H`` varies across the lines by ``H' (omega_l -
    omega_c)``. The centroid cancels that in a pair's own term on average, but not through the
    inputs' sample cross-spectra, random even for independent inputs: they carry one input's
    slope into the other's estimate. A strong pair spoils a weak pair of the same output (the
    Navion's roll to rudder, 20 dB below its roll to aileron: 0.3 dB of error where its random
    error said 0.1). The realised term is computed from the lines themselves and subtracted.
    """
    q, outputs, _ = sums.gxy.shape
    bins = index[kept]
    starts = np.flatnonzero(np.diff(bins, prepend=-1))
    offset = lines.omega[kept] - sums.omega[bins]  # rad/s
    moment = _bin_sums(starts, lines.gxx[..., kept] * offset)  # (q, q, B)
    derivative = sums.conditioned * np.swapaxes(slope.reshape(outputs, q, -1), 0, 1)
    return _pairs(solve(sums.regressors, np.einsum("ijb,jcb->icb", moment, derivative)))


def _allowed_lines(
    lines: LineSpectra, bins: np.ndarray, pilot: _Sums, curvature: np.ndarray
) -> np.ndarray:
    """The most central lines each bin may keep: bias ``curvature V / 2`` at most
    ``BIAS_FRACTION`` of the random error, in every channel (at least one line)."""
    starts = np.flatnonzero(np.diff(bins, prepend=-1))
    candidates = np.arange(bins.size) - starts[bins] + 1  # 1 to the bin's count, per bin
    step = np.median(np.diff(lines.omega)) if lines.omega.size > 1 else 0.0  # excited lines
    variance = (step**2 * (candidates**2 - 1) / 12.0) + (
        lines.window_variance * lines.resolution**2
    )
    averages = lines.segment_averages * _line_averages(lines, candidates)
    error = pilot.random_error[:, bins] * np.sqrt(pilot.averages[bins] / averages)
    error = np.maximum(error, RELATIVE_ERROR_FLOOR)  # as stated: the floor is part of it
    fits = np.all(0.5 * curvature[:, bins] * variance <= BIAS_FRACTION * error, axis=0)
    return np.maximum.reduceat(np.where(fits, candidates, 1), starts)


def _central_lines(bins: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    """Mask of the ``allowed[b]`` most central lines of each bin ``b`` (lines sorted)."""
    count = np.bincount(bins)
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    first = start + (count - allowed) // 2
    index = np.arange(bins.size)
    return np.asarray((index >= first[bins]) & (index < first[bins] + allowed[bins]))


# -- equivalent number of averages ---------------------------------------------------------------
def equivalent_averages(count: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """``K / (1 + 2 sum_j (1 - j/K) rho_j)``: independent averages equivalent to ``K``
    correlated ones whose lag-``j`` correlation of spectra is ``rho_j`` (Welch 1967)."""
    count = np.asarray(count, dtype=float)
    j = np.arange(1, rho.size + 1)
    weights = np.clip(1.0 - j / count[..., None], 0.0, None)
    # cast, not np.asarray: a scalar count (segment_averages) gives a numpy scalar, kept so
    return cast(np.ndarray, count / (1.0 + 2.0 * np.sum(weights * rho, axis=-1)))


def segment_averages(window: np.ndarray, noverlap: int, segments: tuple[int, ...]) -> float:
    """Equivalent independent segments, summed over records (records are independent)."""
    step = window.size - noverlap
    lags = range(1, int(np.ceil(window.size / step)))
    power = np.sum(window**2)
    rho = np.array([(np.sum(window[j * step :] * window[: -j * step]) / power) ** 2 for j in lags])
    return float(sum(equivalent_averages(np.array(k), rho) for k in segments))


def _line_averages(lines: LineSpectra, count: np.ndarray) -> np.ndarray:
    """Equivalent independent lines in bins of ``count`` adjacent lines of one segment."""
    return equivalent_averages(count, lines.line_correlation)

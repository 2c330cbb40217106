"""A smooth function on a uniform grid of bins, evaluated exactly only where interpolating it is
shown, at held-out bins, to be within a tolerance.

The bins ``0, 1, ...`` are cut into blocks of :data:`BLOCK` intervals of a stride (at first
:data:`COARSEST_STRIDE` bins). Each block's nodes are evaluated, and the Lagrange interpolant
of degree ``STENCIL - 1`` through every other node is compared with the nodes between them. A
block where it is within the tolerance is interpolated through all its nodes; any other is
halved, its new nodes evaluated, and so on down to a stride of one bin, where every bin is
evaluated. The difference between the interpolants through all and through every other node
is kept as the estimate of the interpolation's error: it is about the coarser one's error,
which the finer one's (the values given) is some ``2**STENCIL`` times below where the function
is resolved between the nodes; where it is not (a feature finer than the stride, too small for
the tolerance to have the block halved), the two errors are about alike.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np

STENCIL = 8
"""Nodes of each interpolating polynomial: its error falls as the stride to this power."""

BLOCK = 16
"""Intervals (strides) per block: the check interpolates ``BLOCK // 2`` held-out nodes from the
``BLOCK // 2 + 1`` others, with one-sided stencils at the block's ends."""

COARSEST_STRIDE = 64
"""Bins between the nodes first evaluated."""

CHUNK_BINS = 8192
"""Bins interpolated at once by :meth:`Samples.contract`."""

SCALE_FLOOR = 1e-6
"""The tolerance is relative to the block's largest value, but to no less than this fraction
of the function's size (:attr:`Samples.size_of_values`): where the function is that small its
round-off would refine the block for nothing."""


@dataclass(frozen=True)
class Samples:
    """A function at the bins ``0 .. size - 1``: exact at its blocks' nodes, interpolated
    between (every bin is a node where the stride is 1).

    The *difference* at a bin is the value there less the interpolant through every other node
    of its block (zero where the stride is 1): an estimate of the interpolation's error, some
    ``2**STENCIL`` times it where the function is resolved between the nodes, about as large
    where it is not (see the module's notes).
    """

    size: int
    starts: np.ndarray
    """``(blocks,)``: each block's first bin, increasing; the blocks tile the bins."""
    strides: np.ndarray
    """``(blocks,)``: the bins between a block's nodes."""
    nodes: np.ndarray
    """``(blocks, BLOCK + 1, groups, channels)``: the values at a block's nodes."""
    evaluations: int
    """The number of bins evaluated (some beyond ``size``, up to a block's end)."""
    size_of_values: np.ndarray
    """``(groups,)``: the size of the function to which :data:`SCALE_FLOOR` applies."""

    def contract(self, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(groups, size)`` each: the values, and the differences, summed over the channels
        with ``weights`` ``(size, channels)``, bin by bin; a run of blocks of one stride at a
        time, in chunks of about :data:`CHUNK_BINS` bins, so that the interpolated values are
        used as they are made."""
        extent = int(self.starts[-1] + BLOCK * self.strides[-1])
        groups = self.nodes.shape[2]
        values = np.empty((extent, groups), dtype=complex)
        difference = np.empty_like(values)
        padded = np.concatenate([weights, np.zeros((extent - self.size, weights.shape[1]))])
        runs = np.flatnonzero(np.diff(self.strides, prepend=0, append=0))
        for first, end in zip(runs[:-1], runs[1:], strict=True):
            stride = int(self.strides[first])
            width = BLOCK * stride
            step = max(1, CHUNK_BINS // width)  # blocks at once
            for chunk in range(first, end, step):
                count = min(step, end - chunk)
                bins = slice(int(self.starts[chunk]), int(self.starts[chunk]) + count * width)
                w = padded[bins].reshape(count, width, -1)
                out = values[bins].reshape(count, width, groups)
                nodes = self.nodes[chunk : chunk + count]
                if stride == 1:
                    np.einsum("bkgc,bkc->bkg", nodes[:, :-1], w, out=out)
                    difference[bins] = 0.0
                    continue
                np.einsum("bkgc,bkc->bkg", _apply(_weights(stride), nodes), w, out=out)
                rough = _apply(_difference_weights(stride), nodes)
                np.einsum("bkgc,bkc->bkg", rough, w, out=difference[bins].reshape(out.shape))
        return values[: self.size].T, difference[: self.size].T


def interpolate_adaptively(
    evaluate: Callable[[np.ndarray], np.ndarray],
    size: int,
    tolerance: float,
    size_of_values: np.ndarray | None = None,
) -> Samples:
    """The function ``evaluate`` (bin indices ``(m,)`` to complex values ``(m, groups,
    channels)``) at bins ``0 .. size - 1``, evaluated where interpolation fails.

    A block passes when, in every group, the largest error of the coarser interpolant at the
    held-out nodes is within ``tolerance`` times the block's largest value (over its nodes and
    the group's channels), or times :data:`SCALE_FLOOR` of ``size_of_values`` (per group;
    default the largest first evaluated) if that is larger. ``tolerance = 0`` evaluates every
    bin. ``evaluate`` is called once per halving, with bins up to ``size - 1 + BLOCK *
    COARSEST_STRIDE``.
    """
    stride = _first_stride(size)
    count = -(-size // (BLOCK * stride))
    grid = np.arange(count * BLOCK + 1) * stride
    first = evaluate(grid)
    evaluations = grid.size
    nodes = first[np.arange(count)[:, None] * BLOCK + np.arange(BLOCK + 1)]
    if size_of_values is None:
        size_of_values = np.abs(first).max(axis=(0, 2))
    starts = np.arange(count) * BLOCK * stride
    done: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # starts, strides, nodes
    while stride > 1 and starts.size:
        passed = _passes(nodes, tolerance, SCALE_FLOOR * size_of_values)
        done.append((starts[passed], np.full(passed.sum(), stride), nodes[passed]))
        starts, nodes = _halves(starts[~passed], nodes[~passed], stride)
        stride //= 2
        new = (starts[:, None] + stride * np.arange(1, BLOCK, 2)).ravel()
        if new.size:
            nodes[:, 1::2] = evaluate(new).reshape(starts.size, BLOCK // 2, *nodes.shape[2:])
            evaluations += new.size
    done.append((starts, np.full(starts.size, stride), nodes))
    starts, strides, nodes = (np.concatenate([level[i] for level in done]) for i in range(3))
    order = np.argsort(starts)
    return Samples(size, starts[order], strides[order], nodes[order], evaluations, size_of_values)


def _first_stride(size: int) -> int:
    """The largest power of two up to :data:`COARSEST_STRIDE` whose block spans no more than
    ``size - 1`` bins (1 when even a block of unit stride does)."""
    stride = 1
    while 2 * stride <= COARSEST_STRIDE and 2 * stride * BLOCK <= size - 1:
        stride *= 2
    return stride


def _passes(nodes: np.ndarray, tolerance: float, floor: np.ndarray) -> np.ndarray:
    """Which blocks (``nodes`` ``(blocks, BLOCK + 1, groups, channels)``) the interpolant
    through their even nodes fits at their odd nodes, within ``tolerance`` in every group."""
    predicted = _apply(_check_weights(), nodes[:, ::2])
    error = np.abs(predicted - nodes[:, 1::2]).max(axis=(1, 3))
    scale = np.maximum(np.abs(nodes).max(axis=(1, 3)), floor)
    return np.asarray(np.all(error <= tolerance * scale, axis=1))


def _halves(starts: np.ndarray, nodes: np.ndarray, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """The two halves of each block, their nodes at half the stride: the even ones the
    block's, the odd ones not yet evaluated (zero)."""
    half = BLOCK // 2
    halves = np.zeros((2 * starts.size, *nodes.shape[1:]), dtype=nodes.dtype)
    halves[: starts.size, ::2] = nodes[:, : half + 1]
    halves[starts.size :, ::2] = nodes[:, half:]
    return np.concatenate([starts, starts + half * stride]), halves


def _apply(weights: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """``weights`` (real, ``(bins, nodes)``) times each block's ``nodes`` (complex, ``(blocks,
    nodes, ...)``): ``(blocks, bins, ...)``, real and imaginary parts by one real product."""
    shape = nodes.shape
    flat = np.ascontiguousarray(nodes).reshape(*shape[:2], math.prod(shape[2:])).view(float)
    return np.asarray(
        (weights @ flat).view(complex).reshape(shape[0], weights.shape[0], *shape[2:])
    )


@cache
def _weights(stride: int) -> np.ndarray:
    """``(BLOCK * stride, BLOCK + 1)``: the interpolant at a block's bins through its nodes."""
    return lagrange_weights(BLOCK + 1, np.arange(BLOCK * stride) / stride)


@cache
def _difference_weights(stride: int) -> np.ndarray:
    """Those of :func:`_weights` less those of the interpolant through the even nodes."""
    coarser = np.zeros((BLOCK * stride, BLOCK + 1))
    coarser[:, ::2] = lagrange_weights(BLOCK // 2 + 1, np.arange(BLOCK * stride) / (2 * stride))
    return np.asarray(_weights(stride) - coarser)


@cache
def _check_weights() -> np.ndarray:
    """The interpolant through a block's even nodes at its odd ones."""
    return lagrange_weights(BLOCK // 2 + 1, np.arange(BLOCK // 2) + 0.5)


def lagrange_weights(count: int, x: np.ndarray) -> np.ndarray:
    """``(len(x), count)``: Lagrange interpolation on the nodes ``0 .. count - 1`` at positions
    ``x``, each through the :data:`STENCIL` nodes around it (nearest the end near an end)."""
    first = np.clip(np.floor(x).astype(int) - (STENCIL // 2 - 1), 0, count - STENCIL)
    local = x - first
    weights = np.zeros((x.size, count))
    for q in range(STENCIL):
        basis = np.prod([(local - r) / (q - r) for r in range(STENCIL) if r != q], axis=0)
        weights[np.arange(x.size), first + q] = basis
    return weights

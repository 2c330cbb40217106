"""The scatter of least-squares sensitivities with residuals correlated along time: the middle
of the sandwich covariance of an estimate from time histories whose residuals are coloured
(Morelli and Klein 1997; SIDPAC's ``m_colores``)."""

from collections.abc import Sequence

import numpy as np
import scipy.fft


def coloured_scatter(jacobian: np.ndarray, residuals: np.ndarray, runs: Sequence[int],
                     channels: Sequence[int]) -> np.ndarray:  # fmt: skip
    """``sum_i sum_j S_i^T R_vv(j - i) S_j`` over every lag, ``(P, P)``, of weighted
    sensitivities ``jacobian`` ``(size, P)`` and weighted residuals ``(size,)``.

    The residuals are laid out in blocks of ``runs`` samples, one output after another, and
    ``channels`` gives how many consecutive blocks make one record (blocks of one record share
    its time axis and are cross-correlated; records are independent). ``R_vv(k)`` is the biased
    correlation ``(1 / n) sum_t v_t v_(t+k)^T``. By Parseval over an FFT of at least ``2 n``
    points (no wrap-around), the double sum is ``sum_f |Z(f)|^2 / (n N_fft)`` with
    ``Z_p(f) = sum_c S_cp(f) conj(V_c(f))`` (Morelli and Klein 1997, eq. 31, evaluated in the
    frequency domain).
    """
    scatter = np.zeros((jacobian.shape[1],) * 2)
    edges = np.cumsum([0, *runs])
    block = 0
    for count in channels:
        n = runs[block]
        size = scipy.fft.next_fast_len(2 * n, real=True)
        z = np.zeros((size // 2 + 1, jacobian.shape[1]), dtype=complex)
        for b in range(block, block + count):
            piece = slice(edges[b], edges[b + 1])
            s = scipy.fft.rfft(jacobian[piece], size, axis=0)
            v = scipy.fft.rfft(residuals[piece], size)
            z += s * np.conj(v)[:, None]
        weight = np.full(z.shape[0], 2.0)
        weight[0] = 1.0
        if size % 2 == 0:
            weight[-1] = 1.0
        scatter += ((np.conj(z) * weight[:, None]).T @ z).real / (n * size)
        block += count
    return scatter

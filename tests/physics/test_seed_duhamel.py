"""The unsteady simulation against the seed's own time-domain model: Duhamel's integrals of its
indicial sidewash (eq. 1) and tail side force (eq. 2), marched in time by direct numerical
convolution over the whole history. Nothing here calls the app's model: the numbers are
tests/reference.py's, the equations seed eqs. 1-10 typed again.
"""

import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.model import LateralModel
from app.physics.simulation import simulate
from tests.reference import G_IMPERIAL, NAVION_NUMBERS

SEED_UNSTEADY_PARAMETERS = {"F": 0.318, "G": 3.04, "H": 1.33, "y": 0.151, "z": 0.68}
DT = 0.004  # s: the service's sample interval
DURATION = 5.0  # s
STEP = 0.0004  # s: the march's step, and half of it for Richardson's extrapolation; T0 (95 ms)
# falls between samples of both, as the principal value needs
BOUND = 1e-3
"""Largest difference between the service and the extrapolated march, a fraction of each
output's RMS. Measured: at most 2.8e-4 (beta, doublet), while the march at the finer step is
up to 2.2e-3 from its extrapolation; the service's own stated error is below 3e-5, so what is
left is mostly the march's. The unsteady-minus-steady difference is 6e-4 (phi, step) to 0.16
(beta, doublet) of the RMS."""


def duhamel(delta_a, step: float) -> np.ndarray:
    """``beta, p, r, phi, ay`` at multiples of ``step`` up to ``DURATION``, for the aileron
    ``delta_a(t)`` (rad), by explicit Euler with the tail terms from the whole history.

    Seed eq. 1: ``dsigma(t) = ds {1 - F / [lv/cw - 1 - V t / (2 cw)] - G exp(-H V t / cw)}``,
    so ``sigma(t) = int_0^t dsigma(t - tau) beta'(tau) dtau``, its ``1 / (T0 - t)`` term (with
    ``T0 = 2 (lv - cw) / V``) a principal value. Seed eq. 2: ``Cy_v(t) = Cyv [1 - y exp(-z V t
    / (cv / 2))]``, so ``(Cy)_v(t) = Cyv (1 - y) alpha(t) + int_0^t Cyv y a exp(-a (t - tau))
    alpha(tau) dtau`` with ``a = 2 z V / cv`` and the tail's angle ``alpha = beta - sigma``.
    The tail enters the side force by ``Sv / Sw``, the rolling moment by ``Sv Zv / (Sw cw)``,
    the yawing moment by ``-Sv lv / (Sw cw)`` (seed eqs. 5-6, cw as printed).
    """
    n, q = NAVION_NUMBERS, SEED_UNSTEADY_PARAMETERS
    V, cw, ds, cyv = n["V"], n["wing_chord"], n["dsigma_dbeta"], n["Cy_beta_v"]
    hb = n["span"] / (2 * V)
    k_y = n["rho"] * V * n["wing_area"] / (2 * n["mass"])
    k_l = n["rho"] * V**2 * n["wing_area"] * n["span"] / (2 * n["Ix"])
    k_n = n["rho"] * V**2 * n["wing_area"] * n["span"] / (2 * n["Iz"])
    ratio = n["tail_area"] / n["wing_area"]
    T0 = 2 * (n["lv"] - cw) / V
    singular = ds * q["F"] * 2 * cw / V  # the 1 / (T0 - t) term's factor, s
    lag = q["H"] * V / cw  # 1/s
    a = 2 * q["z"] * V / n["tail_chord"]  # 1/s
    steps = round(DURATION / step) + 1
    t = np.arange(steps) * step
    beta_rate, alpha = np.zeros(steps), np.zeros(steps)
    out = np.zeros((5, steps))
    x = np.zeros(4)
    for k in range(steps):
        out[:4, k] = x
        rates = beta_rate[:k]  # beta' before this step; the current one from the last
        lags = t[k] - t[:k]
        if k:
            sigma = ds * x[0] - ds * q["G"] * _trapezoid(np.exp(-lag * lags) * rates, step)
            sigma -= singular * _principal_value(rates, lags, T0, step)
        else:
            sigma = 0.0
        alpha[k] = x[0] - sigma
        tail = cyv * (1 - q["y"]) * alpha[k]
        if k:
            tail += cyv * q["y"] * a * _trapezoid(np.exp(-a * lags) * alpha[:k], step)
        beta_dot = (k_y * (ratio * tail + n["Cy_p"] * hb * x[1] + n["Cy_r"] * hb * x[2])
                    - x[2] + G_IMPERIAL / V * x[3])  # fmt: skip
        p_dot = k_l * (n["Cl_beta_wf"] * x[0] + n["Cl_p"] * hb * x[1] + n["Cl_r"] * hb * x[2]
                       + n["Cl_da"] * delta_a(t[k]) + ratio * n["Zv"] / cw * tail)  # fmt: skip
        r_dot = k_n * (n["Cn_beta_wf"] * x[0] + n["Cn_p"] * hb * x[1] + n["Cn_r"] * hb * x[2]
                       + n["Cn_da"] * delta_a(t[k]) - ratio * n["lv"] / cw * tail)  # fmt: skip
        beta_rate[k] = beta_dot
        out[4, k] = V * (beta_dot + x[2] - G_IMPERIAL / V * x[3])  # ay at the CG, alpha0 = 0
        x = x + step * np.array([beta_dot, p_dot, r_dot, x[1]])
    return out


def _trapezoid(values: np.ndarray, step: float) -> float:
    """``int`` of samples ``values`` (oldest first) over the history, the newest sample's
    half-interval included (the current value is not known yet: the newest stands for it)."""
    return step * (values.sum() - 0.5 * values[0] + 0.5 * values[-1])


def _principal_value(rates: np.ndarray, lags: np.ndarray, T0: float, step: float) -> float:
    """``PV int_0^t beta'(tau) / (T0 - (t - tau)) dtau`` over the history (lags ``t - tau``,
    oldest first): regular until the lag ``T0`` enters it; then the singularity subtracted,
    ``int (f - f0) / (T0 - lag) + f0 ln(T0 / (t - T0))`` with ``f0`` interpolated at ``T0``."""
    if lags[0] < T0:
        return _trapezoid(rates / (T0 - lags), step)
    f0 = np.interp(T0, lags[::-1], rates[::-1])
    return _trapezoid((rates - f0) / (T0 - lags), step) + f0 * np.log(T0 / (lags[0] - T0))


def step_input(t: float) -> float:
    return 0.02 if t >= 0.5 - 1e-12 else 0.0


def doublet_input(t: float) -> float:
    return step_input(t) - 2 * step_input(t - 1.0) + step_input(t - 2.0)


def relative(y: np.ndarray, reference: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean((y - reference) ** 2, axis=1) / np.mean(reference**2, axis=1))


@pytest.mark.parametrize("delta_a", [step_input, doublet_input], ids=["step", "doublet"])
def test_unsteady_simulation_agrees_with_the_seed_duhamel_integrals(delta_a):
    coarse, fine = duhamel(delta_a, STEP), duhamel(delta_a, STEP / 2)
    every = round(DT / STEP)
    reference = 2 * fine[:, :: 2 * every] - coarse[:, ::every]  # Richardson: O(step^2)
    assert np.all(relative(fine[:, :: 2 * every], reference) < 5e-3)  # the march converges
    t = np.arange(reference.shape[1]) * DT
    u = np.stack([[delta_a(x) for x in t], np.zeros_like(t)])
    unsteady = LateralModel(NAVION, tuple(CATALOG[name]() for name in SEED_UNSTEADY))
    result = simulate(unsteady, DT, u)
    steady = simulate(LateralModel(NAVION), DT, u).outputs
    error = relative(result.outputs, reference)
    assert np.all(error < BOUND), error
    assert np.all(relative(steady, reference) > 20 * error)

"""Input design benchmark (issue 22, item 8): the predicted Cramer-Rao bounds of a designed
manoeuvre and of a linear chirp, beside the scatter of fits to noisy records of each.

The Monte-Carlo here is independent of the design's algebra: the records are the periodic
steady state computed through the model's frequency response and an inverse FFT
(:func:`app.identification.synthesize.periodic_response`) plus white noise drawn in the time
domain, and each record is fitted by maximum likelihood on its DFT with scipy's
``least_squares`` and finite-difference Jacobians.
"""

from collections.abc import Mapping, Sequence

import numpy as np
from scipy.optimize import least_squares

from app.identification.input_design import Excitation, InputDesign, design_inputs
from app.identification.synthesize import periodic_response
from app.physics.channels import INPUTS, OUTPUTS
from app.physics.model import LateralModel
from app.schemas.presets import T37
from harness.report import Row

FREE = ("Cl_p", "Cl_r", "Cl_da", "Cn_p", "Cn_r", "Cn_da", "Cl_dr", "Cn_dr", "Cl_beta", "Cn_beta")
NOISE = {"beta": 0.0017, "p": 0.0017, "r": 0.0017, "phi": 0.0017}  # 0.1 deg, 0.1 deg/s
LIMITS = {"beta": 0.1, "p": 0.5, "r": 0.3, "phi": 0.3}  # rad, rad/s
AMPLITUDE = {"delta_a": 0.02, "delta_r": 0.02}  # rad
DURATION_S, SAMPLE_RATE_HZ, BAND = 30.0, 25.0, (0.3, 12.0)
RUNS, SEED = 200, 22
RATIO_GOAL = 1.5


def t37_design() -> tuple[LateralModel, InputDesign]:
    """The benchmark's design: the T-37 preset, both surfaces, 30 s at 25 Hz."""
    model = LateralModel(T37)
    design = design_inputs(
        model, FREE, INPUTS, duration=DURATION_S, sample_rate=SAMPLE_RATE_HZ,
        amplitude=AMPLITUDE, band=BAND, limits=LIMITS, noise_std=NOISE,
    )  # fmt: skip
    return model, design


def realised_std(
    model: LateralModel,
    names: Sequence[str],
    excitation: Excitation,
    sample_rate: float,
    noise_std: Mapping[str, float],
    runs: int,
    seed: int,
) -> dict[str, float]:
    """Standard deviation of the estimates over ``runs`` noisy records of ``excitation``."""
    u = excitation.inputs
    clean = sum(
        periodic_response(model, u[i], sample_rate, surface=s) for i, s in enumerate(INPUTS)
    )
    return scatter(model, names, u, clean, sample_rate, noise_std, runs, seed)


def scatter(
    model: LateralModel,
    names: Sequence[str],
    u: np.ndarray,
    clean: np.ndarray,
    sample_rate: float,
    noise_std: Mapping[str, float],
    runs: int,
    seed: int,
) -> dict[str, float]:
    """Standard deviation of the estimates over ``runs`` records: the clean outputs ``clean``
    (``(5, N)``, :data:`OUTPUTS`, one period of inputs ``u``, ``(2, N)`` rad) plus new white
    noise of ``noise_std`` (output's unit) on the outputs it names, seeded by ``seed``."""
    rng = np.random.default_rng(seed)
    channels = [c for c in OUTPUTS if c in noise_std]
    sigma = np.array([noise_std[c] for c in channels])[:, None]
    rows = [OUTPUTS.index(c) for c in channels]
    estimates = [
        fit_record(model, names, u, clean[rows] + sigma * rng.standard_normal(clean[rows].shape),
                   sample_rate, channels, sigma[:, 0])
        for _ in range(runs)
    ]  # fmt: skip
    return dict(zip(names, np.std(estimates, axis=0, ddof=1), strict=True))


def fit_record(
    model: LateralModel,
    names: Sequence[str],
    u: np.ndarray,
    y: np.ndarray,
    sample_rate: float,
    channels: Sequence[str],
    sigma: np.ndarray,
) -> np.ndarray:
    """Maximum-likelihood estimate of ``names`` from one period: outputs ``y`` (``(C, N)``) of
    inputs ``u`` (``(2, N)``), on the DFT bins where an input has power.

    Residuals ``(Y_ck - sum_i T_ci(theta) U_ik) / sqrt(N sigma_c^2 / 2)``, real and imaginary
    parts: white unit-variance noise at the truth, so least squares is maximum likelihood.
    """
    n = u.shape[1]
    U = np.fft.rfft(u, axis=1)[:, 1 : (n + 1) // 2]
    excited = np.flatnonzero(np.any(np.abs(U) > 1e-12 * np.abs(U).max(), axis=0))
    U = U[:, excited]
    Y = np.fft.rfft(y, axis=1)[:, 1 : (n + 1) // 2][:, excited]
    omega = 2.0 * np.pi * sample_rate * (excited + 1) / n
    rows = [OUTPUTS.index(c) for c in channels]
    scale = np.sqrt(n * sigma**2 / 2.0)[:, None]

    def residuals(theta: np.ndarray) -> np.ndarray:
        T = model.with_values(dict(zip(names, theta, strict=True))).frequency_response(omega)
        r = (Y - np.einsum("cik,ik->ck", T[rows], U)) / scale
        return np.concatenate([r.real.ravel(), r.imag.ravel()])

    start = np.array([model.parameter_values()[name] for name in names])
    return least_squares(residuals, start, method="lm").x


def design_rows() -> list[Row]:
    """The T-37 preset (JSBSim's public data, 400 ft/s), 10 derivatives to resolve (roll and
    yaw rate, sideslip and control derivatives of both surfaces), both surfaces at 0.02 rad
    peak, 30 s at 25 Hz, band 0.3-12 rad/s, noise 0.0017 rad (rad/s) on beta, p, r, phi,
    limits |beta| 0.1, |p| 0.5, |r| 0.3, |phi| 0.3: designed orthogonal multisines beside
    a linear chirp on each surface (aileron up, rudder down, at once), each scaled into the
    limits. Realised: the standard deviation of 200 maximum-likelihood fits (scipy
    least_squares on the DFT) to records of each input with new noise (seed 22), divided by the
    predicted Cramer-Rao bound. Goal: within 1/1.5 to 1.5 for every parameter, and the design's
    predicted bound below the chirp's for every parameter."""
    model, design = t37_design()
    rows = [
        Row(f"relative peak factor {i} (Schroeder {design.schroeder_peak_factor[i]:.3f})", rpf,
            "", "<= 1.1", rpf <= 1.1)
        for i, rpf in design.relative_peak_factor.items()
    ]  # fmt: skip
    limited = design.design.limited_by or "no limit"
    rows.append(Row(f"design amplitude scale (limited by {limited})", design.design.scale, ""))
    for label, excitation in (("design", design.design), ("chirp", design.chirp)):
        realised = realised_std(model, FREE, excitation, SAMPLE_RATE_HZ, NOISE, RUNS, SEED)
        ratios = [realised[p] / excitation.std[p] for p in FREE]  # type: ignore[operator]
        within = all(1 / RATIO_GOAL <= r <= RATIO_GOAL for r in ratios)
        rows.append(Row(f"{label}: realised / predicted std, smallest", min(ratios), "x"))
        rows.append(Row(f"{label}: realised / predicted std, largest", max(ratios), "x",
                        f"within 1/{RATIO_GOAL}..{RATIO_GOAL}", within))  # fmt: skip
    gains = [design.chirp.std[p] / design.design.std[p] for p in FREE]  # type: ignore[operator]
    rows.append(Row("chirp / design predicted std, smallest", min(gains), "x", "> 1",
                    min(gains) > 1))  # fmt: skip
    rows.append(Row("chirp / design predicted std, largest", max(gains), "x"))
    return rows

"""Diagnostics of :mod:`tests.identification.test_estimate_statistics` for the estimator's
engineer: ``python -m reports.estimate_statistics [case ...]`` (from the repository
root) prints, per case and noise level, the 20 reduced chi-squares against their band, the
largest truth residuals, and per channel and frequency region whether the errors are a bias
(the same sign in every seed) or a misstated scatter.

Per point, ``z = (ln T - ln H) / sigma``: magnitude and phase over the stated standard
deviation, as the fit weighs them (positive: the truth above the estimate). Across the seeds,
at each channel and log bin: ``mean z`` (a bias shows as a mean far from 0 against its
standard error ``1/sqrt(20)``), ``sd z`` (the scatter about that mean: 1 if the stated noise
is right, less if overstated), ``same sign`` (the fraction of seeds on a bin's majority side:
1 for a bias, 0.5 to 0.6 for noise), and ``actual/stated``: the RMS error over the RMS stated
standard deviation. The summary's last column is the reduced chi-square's scatter over the
seeds against the chi-square's ``mean * sqrt(2 / dof)``: wider when the residuals are
correlated or their standard deviations estimated.
"""

import sys

import numpy as np

from app.identification.measurement import DB_PER_NEPER
from app.identification.residuals import WeightedData, wrap
from tests.identification import flights
from tests.identification.test_estimate_statistics import (
    BAND,
    CASES,
    NOISE,
    SEEDS,
    band,
    estimate,
    seed_statistics,
)

POINTS = 100
REGIONS = ((0.4, 1.2), (1.2, 3.5), (3.5, 10.0))
"""rad/s: below, around and above the Dutch roll (1.8 rad/s) and roll mode (2.3 1/s)."""


def point_table(case: str, noise: str) -> list[dict]:
    """Every usable point of every seed: seed, bin, omega, channel, z and the error in dB and
    deg, coherence, the stated standard deviations."""
    rows = []
    edges = np.geomspace(*BAND, POINTS + 1)
    for seed in SEEDS:
        m = estimate(case, noise, seed)
        data = WeightedData.from_measurement(m)
        log_truth = np.log(flights.truth(m.omega, data.names))
        error_log = log_truth.real - data.log_magnitude
        error_phase = wrap(log_truth.imag - data.phase)
        bins = np.clip(np.searchsorted(edges, m.omega, side="right") - 1, 0, POINTS - 1)
        for c, name in enumerate(data.names):
            coherence = m.channels[name].coherence
            for i in np.flatnonzero(data.usable[c]):
                rows.append({
                    "seed": seed, "bin": int(bins[i]), "omega": float(m.omega[i]),
                    "channel": name, "coherence": float(coherence[i]),
                    "db": DB_PER_NEPER * error_log[c, i],
                    "deg": np.degrees(error_phase[c, i]),
                    "sigma_db": DB_PER_NEPER * data.sigma_log_magnitude[c, i],
                    "sigma_deg": np.degrees(data.sigma_phase[c, i]),
                    "z_mag": error_log[c, i] / data.sigma_log_magnitude[c, i],
                    "z_phase": error_phase[c, i] / data.sigma_phase[c, i],
                })  # fmt: skip
    return rows


def summary(case: str, noise: str) -> str:
    values = seed_statistics(case, noise)
    chi = np.array([v for _, v, _ in values])
    dofs = np.array([d for _, _, d in values])
    bands = np.array([band(d) for d in dofs])
    low, high = bands[:, 0], bands[:, 1]
    outside = int(np.sum((chi < low) | (chi > high)))
    pooled = float(np.sum(chi * dofs) / dofs.sum())
    p_low, p_high = band(int(dofs.sum()))
    return (
        f"| {case} | {noise} | {np.median(chi):.3f} | {chi.min():.3f} | {chi.max():.3f} | "
        f"{int(np.median(dofs))} | [{np.median(low):.3f}, {np.median(high):.3f}] | "
        f"{outside}/20 | {pooled:.3f} [{p_low:.3f}, {p_high:.3f}] | "
        f"{chi.std(ddof=1):.3f} ({np.mean(chi) * np.sqrt(2.0 / np.median(dofs)):.3f}) |"
    )


def diagnose(case: str, noise: str, top: int = 10) -> str:
    rows = point_table(case, noise)
    lines = [f"### {case}, {noise}", "", "Largest |z| (all seeds):", ""]
    lines.append("| seed | omega | channel | dB err | z mag | deg err | z phase | coh | "
                 "sigma dB | sigma deg |")  # fmt: skip
    lines.append("|---|---|---|---|---|---|---|---|---|---|")
    worst = sorted(rows, key=lambda r: -max(abs(r["z_mag"]), abs(r["z_phase"])))[:top]
    for r in worst:
        lines.append(
            f"| {r['seed']} | {r['omega']:.3f} | {r['channel']} | {r['db']:+.3f} | "
            f"{r['z_mag']:+.2f} | {r['deg']:+.2f} | {r['z_phase']:+.2f} | {r['coherence']:.3f} | "
            f"{r['sigma_db']:.3f} | {r['sigma_deg']:.2f} |"
        )
    lines += ["", "Per channel and region (over seeds; per-bin mean and scatter of z):", ""]
    lines.append("| channel | rad/s | pts | rms z mag | rms z ph | |mean z| mag | |mean z| ph "
                 "| sd z mag | sd z ph | same sign | actual/stated |")  # fmt: skip
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|")
    names = sorted({r["channel"] for r in rows}, key=[r["channel"] for r in rows].index)
    for name in names:
        for lo, hi in REGIONS:
            sel = [r for r in rows if r["channel"] == name and lo <= r["omega"] < hi]
            if not sel:
                continue
            stats = _bin_statistics(sel)
            lines.append(
                f"| {name} | {lo:g}-{hi:g} | {len(sel)} | {stats['rms_mag']:.2f} | "
                f"{stats['rms_phase']:.2f} | {stats['mean_mag']:.2f} | {stats['mean_phase']:.2f} "
                f"| {stats['sd_mag']:.2f} | {stats['sd_phase']:.2f} | {stats['same_sign']:.2f} | "
                f"{stats['ratio']:.2f} |"
            )
    return "\n".join(lines)


def _bin_statistics(rows: list[dict]) -> dict[str, float]:
    """RMS z; per bin (seen by at least 5 seeds) the mean z over seeds and the scatter about
    it, their RMS over bins; the fraction of seeds agreeing with a bin's majority sign; the RMS
    error over the RMS stated standard deviation (magnitude and phase together)."""
    z_mag = np.array([r["z_mag"] for r in rows])
    z_phase = np.array([r["z_phase"] for r in rows])
    per_bin: dict[int, list[dict]] = {}
    for r in rows:
        per_bin.setdefault(r["bin"], []).append(r)
    means, sds, agree = [], [], []
    for group in per_bin.values():
        if len(group) < 5:
            continue
        zm = np.array([g["z_mag"] for g in group])
        zp = np.array([g["z_phase"] for g in group])
        means.append((zm.mean(), zp.mean()))
        sds.append((zm.std(ddof=1), zp.std(ddof=1)))
        for z in (zm, zp):
            agree.append(max(np.mean(z > 0), np.mean(z < 0)))
    means_a, sds_a = np.array(means).reshape(-1, 2), np.array(sds).reshape(-1, 2)
    error = np.concatenate([[r["db"] / DB_PER_NEPER for r in rows],
                            [np.radians(r["deg"]) for r in rows]])  # fmt: skip
    sigma = np.concatenate([[r["sigma_db"] / DB_PER_NEPER for r in rows],
                            [np.radians(r["sigma_deg"]) for r in rows]])  # fmt: skip
    rms = lambda x: float(np.sqrt(np.mean(np.square(x)))) if np.size(x) else float("nan")  # noqa: E731
    return {
        "rms_mag": rms(z_mag), "rms_phase": rms(z_phase),
        "mean_mag": rms(means_a[:, 0]), "mean_phase": rms(means_a[:, 1]),
        "sd_mag": rms(sds_a[:, 0]), "sd_phase": rms(sds_a[:, 1]),
        "same_sign": float(np.mean(agree)) if agree else float("nan"),
        "ratio": rms(error) / rms(sigma),
    }  # fmt: skip


def main(cases: list[str]) -> None:
    print("| case | noise | median | min | max | dof | band (99 %) | outside | pooled [band] | "
          "sd over seeds (chi-square's) |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|")
    for case in cases:
        for noise in NOISE:
            print(summary(case, noise))
    for case in cases:
        for noise in NOISE:
            print()
            print(diagnose(case, noise))


if __name__ == "__main__":
    main(sys.argv[1:] or list(CASES))

"""The JSBSim leveller flights fitted by output error, printed case by case
(:mod:`tests.importers.jsbsim_leveller_flights` says what is flown and what was measured):
``python -m reports.jsbsim_leveller`` (about 2 minutes)."""

import time

import numpy as np

from tests.importers.jsbsim_leveller_flights import CASES, SEED, TRIM, run


def report(name: str, amplitude_deg: float, leveller, perturb: bool, seed: int = SEED) -> dict:
    out = run(amplitude_deg, leveller, perturb, seed)
    clean, result = out["clean"], out["result"]
    gains = "none" if leveller is None else f"k_phi {leveller[0]}, k_p {leveller[1]}"
    print(f"{TRIM}, {name}: leveller {gains}; 120 s 0.2-12 rad/s; seed {seed}")
    print(f"  max |phi| {np.degrees(np.abs(clean.phi).max()):.2f} deg, max |beta| "
          f"{np.degrees(np.abs(clean.beta).max()):.2f} deg, RMS aileron "
          f"{np.degrees(np.sqrt(np.mean(clean.delta_a**2))):.3f} deg")  # fmt: skip
    if leveller is not None:
        r = np.corrcoef(clean.delta_a, clean.delta_r)[0, 1]
        print(f"  corr(delta_a, delta_r) {r:+.3f}")
    print(f"  (a) frequency domain: {out['said']}")
    rf = out["ref_fit"]
    print(f"  reference: fit to the linearisation {rf.status}, reduced chi-square "
          f"{rf.chi_square_after / rf.degrees_of_freedom:.3g} (1 % stated std); max "
          f"|ref - stock import| {out['ref_vs_stock']:.2g}")  # fmt: skip
    print(
        "  model error: the clean outputs' RMS miss / output RMS, simulated on the measured "
        "surfaces, at the reference -> at the fit (share of its energy the fit absorbs):"
    )
    for o, (at_ref, at_fit) in out["model_miss"].items():
        print(f"      {o:4s} {100 * at_ref:.2f} % -> {100 * at_fit:.2f} % "
              f"({100 * (1 - (at_fit / at_ref) ** 2):.0f} %)")  # fmt: skip
    fitted = result.fit
    print(
        f"  (b) output error: {fitted.status} ({fitted.message}), {fitted.iterations} "
        f"Jacobians, {result.noise_iterations} noise rounds, start {result.start}, "
        f"{out['elapsed_s']:.1f} s (with the halves' fits)"
    )
    for channel, residual in result.outputs.items():
        drawn = out["noisy"].noise_rms[channel]
        print(f"      {channel:4s} noise_std / drawn {residual.noise_std / drawn:.3f}, "
              f"lag-one {residual.lag_one_correlation:+.2f}")  # fmt: skip
    print(f"  {'':8s} {'ref':>10s} {'stock':>10s} {'start':>10s} {'fit':>10s} {'sigma':>9s}"
          f" {'z':>7s} {'infl':>5s} {'sig_me':>8s} {'z_noME':>7s}")  # fmt: skip
    for par, r, s, st, v, sd, z in out["rows"]:
        infl = result.variance_inflation.get(par)
        zs = "     --" if z is None else f"{z:+7.2f}"
        me = result.model_error_std.get(par)
        noise_only = None if sd is None else sd**2 - (me or 0.0) ** 2
        z0 = (
            "     --" if not noise_only or noise_only <= 0 else f"{(v - r) / noise_only**0.5:+7.2f}"
        )
        print(f"  {par:8s} {r:10.4g} {s:10.4g} {st:10.4g} {v:10.4g} "
              f"{sd if sd is not None else float('nan'):9.2g} {zs} "
              f"{infl if infl is not None else float('nan'):5.2f} "
              f"{me if me is not None else float('nan'):8.2g} {z0}")  # fmt: skip
    names = list(fitted.estimates)
    roll = [names.index(n) for n in ("Cl_p", "Cl_r", "Cl_da", "Cl_beta") if n in names]
    if len(roll) > 1 and np.all(np.isfinite(fitted.correlation[np.ix_(roll, roll)])):
        c = fitted.correlation[np.ix_(roll, roll)]
        worst = np.max(np.abs(c - np.eye(len(roll))))
        print(f"  max |correlation| among {[names[i] for i in roll]}: {worst:.3f}")
    undetermined = len(out["rows"]) - out["determined"]
    print(f"  within 2 sigma: {out['within_2']} of {out['determined']} determined; "
          f"{undetermined} of {len(out['rows'])} free without a standard error; "
          f"max |z| {out['max_z']:.2f}")  # fmt: skip
    return out


if __name__ == "__main__":
    t0 = time.perf_counter()
    for case in CASES:
        report(*case)
    print(f"total {time.perf_counter() - t0:.1f} s")

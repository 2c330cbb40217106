"""What the diagnosis says on JSBSim data: ``python -m reports.jsbsim_diagnosis``.

Per aircraft x trim (:data:`~tests.importers.jsbsim_diagnosis.TRIMS`) and per data kind
(``linearisation``: JSBSim's FGLinearization with a stated 1 % standard deviation; ``chirp``:
the composite estimate of the clean aileron and rudder sweeps; ``noisy``: the same flights with
seeded sensor noise of ``--noise`` (default 0.1) of each output's RMS; ``turbulent``,
``turbulent2``: sweeps flown in JSBSim's MIL-F-8785C turbulence of severity 1 ("light") and 2,
:mod:`tests.importers.jsbsim_turbulence`; ``aileron``: the clean aileron sweep alone, 5 pairs;
``aileron-hann60``, ``hann60``: the same records estimated with 60 s (half-record) Hann
windows only instead of the composite), the importer's model is diagnosed and the report
prints:

- the baseline fit: reduced chi-square, chi-square, degrees of freedom, J, the verdict; the
  coded coefficients' reduced chi-square and J before it;
- how the baseline chi-square is distributed over the pairs (chi-square per pair and share,
  the pair's J, RMS residual dB / deg);
- the ranking's top candidates: delta chi-square, corrected p-value, delta BIC, flags
  (``A`` acceptable, ``i`` not identifiable, ``b`` at a bound), the fitted effect parameters,
  how much the refit changes the fitted response (largest |dB| and |deg| between the baseline
  fit's and the candidate refit's response over the measured, usable points), and the largest
  shifts of the free derivatives from the baseline fit in units of the baseline's standard
  errors;
- the loop "diagnose, add the named effect, refit" (:func:`iterate`): effect named, J and
  reduced chi-square before and after each step;
- the time of each diagnosis.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from app.identification.compare import compare_model, residuals
from app.identification.diagnose import diagnose
from app.physics.channels import INPUTS, OUTPUTS, pair_name, split_pair
from tests.importers.jsbsim_diagnosis import (
    TRIMS,
    aileron_measurement,
    chirp_measurement,
    imported_model,
    iterate,
    linearisation_measurement,
    turbulent_measurement,
    windowed_measurement,
)

KINDS = (
    "linearisation", "chirp", "noisy", "turbulent", "turbulent2", "aileron", "aileron-hann60",
    "hann60",
)  # fmt: skip


def measurement_of(kind: str, trim: str, noise: float):
    if kind == "linearisation":
        return linearisation_measurement(trim)
    if kind == "chirp":
        return chirp_measurement(trim)
    if kind == "noisy":
        return chirp_measurement(trim, noise_fraction=noise, seed=1)
    if kind == "turbulent":
        return turbulent_measurement(trim, severity=1)
    if kind == "turbulent2":
        return turbulent_measurement(trim, severity=2)
    if kind == "aileron":
        return aileron_measurement(trim)
    if kind == "aileron-hann60":
        return aileron_measurement(trim, windows_s=(60.0,))
    return windowed_measurement(trim, windows_s=(60.0,))


def response_change(baseline_model, candidate_model, measurement) -> tuple[float, float]:
    """Largest |dB| and |deg| between two models' responses on the measured, usable points."""
    H0 = baseline_model.frequency_response(measurement.omega)
    H1 = candidate_model.frequency_response(measurement.omega)
    db, deg = 0.0, 0.0
    for name, channel in measurement.channels.items():
        output, input_name = split_pair(pair_name(name))
        j, k = OUTPUTS.index(output), INPUTS.index(input_name)
        used = np.asarray(channel.coherence) >= 0.6
        m, p = residuals(H1[j, k][used], H0[j, k][used])
        db, deg = max(db, float(np.abs(m).max())), max(deg, float(np.abs(p).max()))
    return db, deg


def derivative_shifts(baseline, refit, top: int = 3) -> list[tuple[str, float]]:
    """The largest ``(refit - baseline) / baseline std`` of the baseline's free parameters."""
    shifts = []
    for name, estimate in baseline.estimates.items():
        if name not in refit.estimates or not estimate.std:
            continue
        shifts.append((name, (refit.estimates[name].value - estimate.value) / estimate.std))
    return sorted(shifts, key=lambda s: -abs(s[1]))[:top]


def usable_points(measurement) -> str:
    return " ".join(
        f"{pair_name(n)}:{int(np.count_nonzero(np.asarray(c.coherence) >= 0.6))}"
        for n, c in measurement.channels.items()
    )


def pair_distribution(comparison) -> list[str]:
    rows = []
    chi = {n: float(c.statistic[c.used].sum()) for n, c in comparison.channels.items()}
    total = sum(chi.values()) or 1.0
    for name, c in sorted(comparison.channels.items(), key=lambda kv: -chi[kv[0]]):
        rows.append(
            f"      {pair_name(name):13s} chi2 {chi[name]:9.1f} ({100 * chi[name] / total:5.1f} %)"
            f"  J {c.J:7.2f}  rms {c.rms_magnitude_db:6.3f} dB {c.rms_phase_deg:6.2f} deg"
            f"  used {int(c.used.sum())}"
        )
    return rows


def report(trim: str, kind: str, noise: float, top: int, steps: int) -> None:
    model = imported_model(trim)
    start = time.perf_counter()
    try:
        measurement = measurement_of(kind, trim, noise)
    except (ValueError, RuntimeError) as error:
        print(f"\n=== {trim} / {kind}: no measurement: {type(error).__name__}: {error}")
        return
    made = time.perf_counter() - start
    start = time.perf_counter()
    try:
        d = diagnose(model, measurement)
    except (ValueError, RuntimeError) as error:  # e.g. too few usable points in turbulence
        print(f"\n=== {trim} / {kind}: not diagnosed: {type(error).__name__}: {error}")
        print(f"  usable points per pair: {usable_points(measurement)}")
        return
    seconds = time.perf_counter() - start
    b = d.baseline
    print(f"\n=== {trim} / {kind}  (measurement {made:.1f} s, diagnosis {seconds:.2f} s)")
    print(f"  usable points per pair: {usable_points(measurement)}")
    print(
        f"  baseline: reduced chi2 {b.reduced_chi_square_after:.3f}  chi2 {b.chi_square_after:.1f}"
        f"  dof {b.degrees_of_freedom}  J {d.baseline_comparison.J:.3f}"
        f"  noise {d.baseline_comparison.noise_source}  free {len(b.estimates)}"
    )
    print(
        f"  coded coefficients (before the baseline fit): reduced chi2"
        f" {b.reduced_chi_square_before:.3f}  J {compare_model(model, measurement).J:.3f}"
    )
    print(f"  named: {d.missing_effect}   tried {len(d.ranking)}  untried {d.untried}")
    print(f"  verdict: {d.explanation}")
    print("  baseline chi-square by pair:")
    print("\n".join(pair_distribution(d.baseline_comparison)))
    print(f"  top {top} candidates:")
    for c in d.ranking[:top]:
        flags = ("A" if c.acceptable else "-") + ("i" if not c.identifiable else "-")
        flags += "b" if not c.plausible else "-"
        params = ", ".join(f"{k.split('.')[-1]}={e.value:.4g}" for k, e in c.parameters.items())
        db, deg = response_change(b.model, c.fit.model, measurement)
        shifts = ", ".join(f"{n} {s:+.1f}" for n, s in derivative_shifts(b, c.fit))
        print(
            f"    {c.effect:26s} [{flags}] dchi2 {c.delta_chi_square:9.2f}  p {c.p_value:8.2g}"
            f"  dBIC {c.delta_bic:+8.1f}  J {c.comparison.J:7.3f}"
            f"  rchi2 {c.fit.reduced_chi_square_after:.3f}"
        )
        print(
            f"        {params}; response change {db:.3f} dB {deg:.2f} deg;"
            f" shifts/sigma: {shifts}" + (f"; aliases {', '.join(c.aliases)}" if c.aliases else "")
        )
    if steps:
        history = iterate(model, measurement, max_steps=steps)
        print("  loop (diagnose, add, refit):")
        for i, s in enumerate(history):
            after = (
                f" -> J {s.J_after:.3f}, rchi2 {s.reduced_chi_square_after:.3f}" if s.effect else ""
            )
            params = ", ".join(f"{k.split('.')[-1]}={v:.4g}" for k, v in s.parameters.items())
            print(
                f"    {i}: J {s.J:.3f}, rchi2 {s.reduced_chi_square:.3f}: {s.effect or 'nothing'}"
                f"{' (' + params + ')' if params else ''}{after}  [{s.seconds:.2f} s]"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trims", nargs="*", default=list(TRIMS), choices=list(TRIMS))
    parser.add_argument("--kinds", nargs="*", default=list(KINDS), choices=KINDS)
    parser.add_argument("--noise", type=float, default=0.1, help="noise / output RMS")
    parser.add_argument("--top", type=int, default=5)
    parser.add_argument("--steps", type=int, default=4, help="loop steps (0: no loop)")
    args = parser.parse_args()
    for trim in args.trims:
        for kind in args.kinds:
            report(trim, kind, args.noise, args.top, args.steps)


if __name__ == "__main__":
    main()

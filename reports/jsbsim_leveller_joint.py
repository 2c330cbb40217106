"""Issue 22 on JSBSim data, the frequency-domain fit of the leveller record pooled with an
open-loop aileron record: ``python -m reports.jsbsim_leveller_joint``.

The records: the rudder sweep flown with the wings-leveller of
:mod:`tests.importers.jsbsim_leveller_flights` (:func:`~tests.importers.jsbsim_leveller_flights.
leveller_flight`, 0.2 deg, its seeded noise) and an open-loop aileron sweep of the same trim
(``t6texan2-cruise``, 120 s 0.2-12 rad/s, the default 0.1 deg), with the same noise: 5 % of
each output's RMS, 0.2 % of the sweep's amplitude on both measured surfaces, the next seed.
Estimated together by :func:`app.identification.spectra.estimate_frequency_response` at its
defaults (the leveller record alone is refused: its aileron follows the rudder), then fitted
by :func:`app.identification.fit.fit` from the imported aircraft with its default free set
(:func:`~app.identification.fit.default_free` of the measured pairs) each scaled by a seeded
factor in ``1 +- 0.2``. The reference of each derivative is the leveller report's: the
frequency-domain fit of the same free set to JSBSim's noise-free linearisation. Printed per
derivative: reference, start, fit, stated sigma, ``z = (fit - ref) / sigma``.
"""

import time

import numpy as np

from app.identification.fit import default_free, fit
from app.identification.spectra import estimate_frequency_response
from tests.importers.jsbsim_diagnosis import TRIMS, _conditions, imported_model
from tests.importers.jsbsim_flights import OUTPUTS, fly_sweeps
from tests.importers.jsbsim_leveller_flights import (
    NOISE_FRACTION,
    SEED,
    SURFACE_NOISE_FRACTION,
    TRIM,
    leveller_flight,
    perturbed,
    record_of,
    reference_values,
)

AMPLITUDE_DEG = 0.2  # the leveller record's rudder sweep


def aileron_flight(seed: int = SEED + 1):
    """The open-loop aileron sweep of the trim, clean and with the leveller record's noise."""
    clean = fly_sweeps(TRIMS[TRIM][0], inputs=("delta_a",), **_conditions(TRIM))
    rms = {o: NOISE_FRACTION * float(np.sqrt(np.mean(getattr(clean, o) ** 2))) for o in OUTPUTS}
    surface = SURFACE_NOISE_FRACTION * float(np.max(np.abs(clean.design["delta_a"])))
    rms |= {"delta_a": surface, "delta_r": surface}
    noisy = fly_sweeps(
        TRIMS[TRIM][0], inputs=("delta_a",), noise_rms=rms, seed=seed, **_conditions(TRIM)
    )
    return clean, noisy


def joint_measurement(seed: int = SEED):
    """The pooled estimate of the leveller record and the aileron record."""
    _, leveller = leveller_flight(AMPLITUDE_DEG, seed=seed)
    _, aileron = aileron_flight(seed + 1)
    return estimate_frequency_response([record_of(leveller), record_of(aileron)])


def run(seed: int = SEED) -> dict:
    """Estimate, fit, compare: the figures, by name."""
    measurement = joint_measurement(seed)
    stock = imported_model(TRIM)
    free = default_free(stock, list(measurement.channels))
    ref, ref_fit = reference_values(free)
    start = perturbed(stock, free, seed)
    t0 = time.perf_counter()
    result = fit(start, measurement, free, time_limit_s=120)
    elapsed = time.perf_counter() - t0
    rows = []
    for name, estimate in result.estimates.items():
        z = None if estimate.std is None else (estimate.value - ref[name]) / estimate.std
        rows.append((name, ref[name], start.parameter_values()[name], estimate.value,
                     estimate.std, z))  # fmt: skip
    determined = [z for *_, z in rows if z is not None]
    return {"measurement": measurement, "result": result, "ref_fit": ref_fit, "rows": rows,
            "elapsed_s": elapsed, "within_2": sum(abs(z) <= 2.0 for z in determined),
            "determined": len(determined),
            "max_z": max((abs(z) for z in determined), default=float("nan"))}  # fmt: skip


def report(seed: int = SEED) -> dict:
    out = run(seed)
    m, result = out["measurement"], out["result"]
    e = m.estimation
    print(f"{TRIM}: leveller rudder record + open-loop aileron record, seed {seed}")
    print(f"  estimate: {len(m.channels)} channels, {m.omega.size} points, band "
          f"{e.band[0]:.3g}-{e.band[1]:.3g} rad/s, {np.size(e.inseparable_omega)} inseparable, "
          f"dropped {sorted(e.dropped_pairs)}")  # fmt: skip
    print(f"  fit: {result.status} ({result.message}), {result.iterations} Jacobians, "
          f"reduced chi-square {result.chi_square_after / result.degrees_of_freedom:.3g}, "
          f"{out['elapsed_s']:.1f} s")  # fmt: skip
    print(f"  {'':8s} {'ref':>10s} {'start':>10s} {'fit':>10s} {'sigma':>9s} {'z':>7s}")
    for par, r, st, v, sd, z in out["rows"]:
        zs = "     --" if z is None else f"{z:+7.2f}"
        sds = "       --" if sd is None else f"{sd:9.2g}"
        print(f"  {par:8s} {r:10.4g} {st:10.4g} {v:10.4g} {sds} {zs}")
    print(f"  within 2 sigma: {out['within_2']} of {out['determined']} determined "
          f"({len(out['rows'])} free); max |z| {out['max_z']:.2f}")  # fmt: skip
    return out


if __name__ == "__main__":
    report()

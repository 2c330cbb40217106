"""Issue 22's acceptance on JSBSim data: a rudder sweep flown with a wings-leveller on the
aileron, fitted by the time-domain output error:
``python -m tests.importers.jsbsim_leveller_report``.

The flight (:func:`tests.importers.jsbsim_flights.fly_sweeps`): the ``t6texan2`` at 300 ft/s,
5000 ft (neither the Cessna 172 family nor the 310), a 120 s logarithmic rudder sweep
0.2-12 rad/s of :data:`RUDDER_AMPLITUDE_RAD` (the default knee at 1 rad/s), the leveller
``delta_a = -0.5 phi - 0.2 p`` (:data:`LEVELLER`, rad per rad, rad per rad/s) on the aileron,
100 Hz. Seeded white noise: :data:`NOISE_FRACTION` of each output's RMS, :data:`SURFACE_NOISE`
rad on both measured surfaces.

(a) The frequency-domain estimate of the record
(:func:`app.identification.spectra.estimate_frequency_response`): what it says.

(b) :func:`app.identification.output_error.fit_output_error`, its default free set, from the
imported stock aircraft (:func:`tests.importers.jsbsim_diagnosis.imported_model`) with each free
derivative scaled by a seeded uniform factor in ``1 +- 0.2``; the surfaces' trim stated (the
record is deviations from the trim: 0). The reference of each derivative is JSBSim's
linearisation of the same trim expressed in the model's derivatives: the frequency-domain fit
of the imported model, the same free set, to the noise-free linearisation
(:func:`tests.importers.jsbsim_diagnosis.linearisation_measurement`, 10 pairs). Printed per
derivative: the reference, the stock import, the start, the fit, its stated sigma and
``z = (fit - ref) / sigma``; then how many are within 2 sigma.
"""

import time

import numpy as np

from app.identification.errors import MeasurementError
from app.identification.fit import default_free, fit
from app.identification.measurement import TimeRecord
from app.identification.output_error import fit_output_error, recorded_pairs
from app.identification.spectra import estimate_frequency_response
from tests.importers.jsbsim_diagnosis import (
    TRIMS,
    _conditions,
    imported_model,
    linearisation_measurement,
)
from tests.importers.jsbsim_flights import OUTPUTS, fly_sweeps

TRIM = "t6texan2-cruise"
LEVELLER = (0.5, 0.2)  # k_phi rad/rad, k_p rad/(rad/s)
RUDDER_AMPLITUDE_RAD = float(np.radians(1.0))
NOISE_FRACTION = 0.05  # of each output's RMS
SURFACE_NOISE = 2e-5  # rad
PERTURBATION = 0.2
SEED = 1


def leveller_flight(seed: int = SEED):
    """The clean flight and the noisy one (the same cached flight, seeded noise)."""
    kwargs = dict(
        inputs=("delta_r",),
        leveller_gains=LEVELLER,
        amplitude_rad=(float(np.radians(0.1)), RUDDER_AMPLITUDE_RAD),
        **_conditions(TRIM),
    )
    clean = fly_sweeps(TRIMS[TRIM][0], **kwargs)
    rms = {o: NOISE_FRACTION * float(np.sqrt(np.mean(getattr(clean, o) ** 2))) for o in OUTPUTS}
    rms |= {"delta_a": SURFACE_NOISE, "delta_r": SURFACE_NOISE}
    return clean, fly_sweeps(TRIMS[TRIM][0], noise_rms=rms, seed=seed, **kwargs)


def record_of(flight) -> TimeRecord:
    outputs = {o: np.array(getattr(flight, o)) for o in OUTPUTS}
    return TimeRecord(np.array(flight.t), np.array(flight.delta_a), outputs,
                      delta_r=np.array(flight.delta_r))  # fmt: skip


def perturbed(model, free, seed: int = SEED):
    rng = np.random.default_rng(seed + 100)
    values = model.parameter_values()
    return model.with_values(
        {n: values[n] * (1 + rng.uniform(-PERTURBATION, PERTURBATION)) for n in free}
    )


def reference_values(free) -> tuple[dict[str, float], object]:
    """JSBSim's linearisation in the model's derivatives (the frequency-domain fit to it)."""
    result = fit(imported_model(TRIM), linearisation_measurement(TRIM), free, time_limit_s=60)
    return {n: e.value for n, e in result.estimates.items()}, result


def run(seed: int = SEED) -> dict:
    """Fly, fit, compare: the figures, by name."""
    clean, noisy = leveller_flight(seed)
    record = record_of(noisy)
    try:
        estimate_frequency_response([record])
        refusal = None
    except MeasurementError as err:
        refusal = f"{type(err).__name__} ({err.field}): {err}"
    stock = imported_model(TRIM)
    free = default_free(stock, recorded_pairs([record]))
    ref, ref_fit = reference_values(free)
    start = perturbed(stock, free, seed)
    t0 = time.perf_counter()
    result = fit_output_error(start, [record], trim={"delta_a": 0.0, "delta_r": 0.0},
                              time_limit_s=300)  # fmt: skip
    elapsed = time.perf_counter() - t0
    rows = []
    for name, estimate in result.fit.estimates.items():
        z = None if estimate.std is None else (estimate.value - ref[name]) / estimate.std
        rows.append((name, ref[name], stock.parameter_values()[name],
                     start.parameter_values()[name], estimate.value, estimate.std, z))  # fmt: skip
    return {"clean": clean, "noisy": noisy, "refusal": refusal, "ref_fit": ref_fit,
            "result": result, "rows": rows, "elapsed_s": elapsed}  # fmt: skip


def report(seed: int = SEED) -> None:
    t0 = time.perf_counter()
    out = run(seed)
    clean, result = out["clean"], out["result"]
    print(f"{TRIM}: leveller k_phi {LEVELLER[0]}, k_p {LEVELLER[1]}; rudder sweep 120 s "
          f"0.2-12 rad/s, {np.degrees(RUDDER_AMPLITUDE_RAD):.1f} deg; seed {seed}")  # fmt: skip
    print(f"  max |phi| {np.degrees(np.abs(clean.phi).max()):.2f} deg, RMS aileron "
          f"{np.degrees(np.sqrt(np.mean(clean.delta_a**2))):.3f} deg, corr(delta_a, delta_r) "
          f"{np.corrcoef(clean.delta_a, clean.delta_r)[0, 1]:+.3f}")  # fmt: skip
    print(f"  (a) frequency domain: {out['refusal'] or 'ACCEPTED (no refusal)'}")
    rf = out["ref_fit"]
    print(f"  reference: fit to the linearisation {rf.status}, reduced chi-square "
          f"{rf.chi_square_after / rf.degrees_of_freedom:.3g} (1 % stated std)")  # fmt: skip
    fitted = result.fit
    print(
        f"  (b) output error: {fitted.status} ({fitted.message}), {fitted.iterations} "
        f"Jacobians, {result.noise_iterations} noise rounds, {out['elapsed_s']:.1f} s"
    )
    for name, residual in result.outputs.items():
        drawn = out["noisy"].noise_rms[name]
        print(f"      {name:3s} noise_std {residual.noise_std:.3g} (drawn {drawn:.3g}), "
              f"lag-one {residual.lag_one_correlation:+.2f}")  # fmt: skip
    print(f"  {'':8s} {'ref':>10s} {'stock':>10s} {'start':>10s} {'fit':>10s} {'sigma':>9s}"
          f" {'z':>7s} {'infl':>5s}")  # fmt: skip
    within, determined = 0, 0
    for name, r, s, st, v, sd, z in out["rows"]:
        infl = result.variance_inflation.get(name)
        zs = "   --" if z is None else f"{z:+7.2f}"
        print(f"  {name:8s} {r:10.4g} {s:10.4g} {st:10.4g} {v:10.4g} "
              f"{sd if sd is not None else float('nan'):9.2g} {zs} "
              f"{infl if infl is not None else float('nan'):5.2f}")  # fmt: skip
        if z is not None:
            determined += 1
            within += abs(z) < 2.0
    zmax = max(abs(z) for *_, z in out["rows"] if z is not None)
    total = time.perf_counter() - t0
    print(f"  within 2 sigma: {within} of {determined} determined "
          f"({len(out['rows'])} free); max |z| {zmax:.2f}; total {total:.1f} s")  # fmt: skip


if __name__ == "__main__":
    report()

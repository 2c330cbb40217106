"""Issue 22's acceptance on JSBSim data: a rudder sweep flown with a wings-leveller on the
aileron, fitted by the time-domain output error (:func:`run`); the figures below are printed by
``python -m reports.jsbsim_leveller``.

The flight (:func:`tests.importers.jsbsim_flights.fly_sweeps`): the ``t6texan2`` at 300 ft/s,
5000 ft (neither the Cessna 172 family nor the 310), a 120 s logarithmic rudder sweep
0.2-12 rad/s (the default knee at 1 rad/s) of 0.2 deg (the default) and of 1 deg, the leveller
``delta_a = -0.5 phi - 0.2 p`` (:data:`LEVELLER`, rad per rad, rad per rad/s) on the aileron,
100 Hz. Seeded white noise: :data:`NOISE_FRACTION` of each output's RMS,
:data:`SURFACE_NOISE_FRACTION` of the rudder amplitude on both measured surfaces. A control
case: the same 0.2 deg rudder sweep open loop (no leveller, no aileron column).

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
``z = (fit - ref) / sigma``; then how many are within 2 sigma. A third leveller case starts
from the unperturbed import (the reference itself: the t6texan2's coefficients are constants
that the import reproduces), to separate the start from the data. ``sigma`` includes the
halves' model-error term (``sig_me``, :mod:`app.identification.model_error`); ``z_noME`` is
``z`` without it. The model-error lines: the clean outputs' RMS miss of a simulation on the
measured surfaces, at the reference and at the fit, and the share of the miss's energy that
the fit absorbs into its parameters (which no residual-based sigma can see).

Measured (117 s in all, 2 shared cores, flights integrated by Adams-Bashforth 3:
:data:`tests.importers.jsbsim_flights.INTEGRATED`):

- The reference is right: the fit to the linearisation has reduced chi-square 4.7e-8 and is
  within 8e-6 of the stock import, whose derivatives are the XML's constants.
- The flight's integrator was part of the model error. With JSBSim's default rectangular
  Euler on the rotational states (1 kHz) the linearisation missed a 0.02 deg rudder sweep by
  0.46 % in p open loop and 1.63 % with the leveller, 0.17 % and 0.55 % at 4 kHz (a
  first-order scheme's error); with Adams-Bashforth 2, 3 or 4, 0.14 % and 0.38 % at 1 and
  4 kHz alike. Open loop at 0.2 deg the output-error fit then has 11 of 12 derivatives within
  2 sigma, max |z| 2.3 (Cn_dr); with Euler it had 5 of 12, max |z| 3.1.
- What is left with the leveller is the 6-DOF's nonlinearity, growing with the amplitude: the
  linearisation misses the 0.2 deg flight by 2.25 % (p), 2.69 % (phi), 0.46 % (beta, r, ay),
  the 1 deg flight by 8.5 % and 10.2 %. Its energy is at the Dutch roll; the fit absorbs 89 %
  (p), 96 % (phi) of it into the roll derivatives, whose bias both halves share (the
  model-error term cannot see it). 0.2 deg: 9 of 15 within 2 sigma, max |z| 10.5 (Cl_r;
  Cl_p +6.4, Cl_da -9.5, Cl_beta +9.4, Cl_dr -3.2, Cn_p +2.1), from the perturbed start and
  from the stock import alike. 1 deg: 0 of 15, max |z| 69.
- Smaller is not the way out: at 0.05 deg (p miss 0.90 %) the fit converges but leaves 6 of
  15 without a standard error and the rest 10-100 times wider (Cl_p sigma 0.38): the roll
  group is not determined by so small a closed-loop record.
"""

import functools
import re
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from app.identification.errors import MeasurementError
from app.identification.fit import default_free, fit
from app.identification.measurement import TimeRecord
from app.identification.output_error import fit_output_error, recorded_pairs
from app.identification.spectra import estimate_frequency_response
from app.physics.channels import OUTPUTS as ALL_OUTPUTS
from app.physics.simulation import simulate
from tests.importers.jsbsim_diagnosis import (
    TRIMS,
    _conditions,
    imported_model,
    linearisation_measurement,
)
from tests.importers.jsbsim_flights import OUTPUTS, fly_sweeps

TRIM = "t6texan2-cruise"
LEVELLER = (0.5, 0.2)  # k_phi rad/rad, k_p rad/(rad/s)
NOISE_FRACTION = 0.05  # of each output's RMS
SURFACE_NOISE_FRACTION = 0.002  # of the rudder amplitude, rad
PERTURBATION = 0.2
SEED = 1
MAX_ITERATIONS = 1000
"""The fit's budget is its time (300 s), not a count: the fit and its halves' fits share the
Jacobians (41 + 2 x ~20 here; before the noise relaxation the fit alone took 236)."""
CASES = (  # name, rudder amplitude deg, leveller gains, start perturbed
    ("leveller, 0.2 deg rudder", 0.2, LEVELLER, True),
    ("leveller, 1 deg rudder", 1.0, LEVELLER, True),
    ("leveller, 0.2 deg rudder, from the unperturbed import", 0.2, LEVELLER, False),
    ("open loop, 0.2 deg rudder (control)", 0.2, None, True),
)


_COPIES = tempfile.TemporaryDirectory(prefix="jsbsim-no-sideslip-drag-")


@functools.cache
def without_sideslip_drag() -> str:
    """The path of a private copy of the trim's aircraft without its drag due to sideslip
    (``aero/coefficient/CDbeta``, ``qbar S 0.23 |beta|``, set to 0): every lateral derivative
    and the trim unchanged (the drag is 0 at ``beta = 0`` and has no slope there), only the
    airspeed the sweep bleeds off through ``|beta|`` is gone."""
    import jsbsim

    aircraft = TRIMS[TRIM][0]
    folder = Path(_COPIES.name) / aircraft
    shutil.copytree(Path(jsbsim.get_default_root_dir()) / "aircraft" / aircraft, folder)
    xml = folder / f"{aircraft}.xml"
    pattern = r'(<function name="aero/coefficient/CDbeta">.*?<value>)[^<]*(</value>)'
    text, n = re.subn(pattern, r"\g<1>0.0\2", xml.read_text(), count=1, flags=re.S)
    if n != 1:
        raise RuntimeError(f"no CDbeta with a constant factor in {xml}")
    xml.write_text(text)
    return str(folder)


def leveller_flight(
    amplitude_deg: float, leveller=LEVELLER, seed: int = SEED, aircraft: str | None = None
):
    """The clean flight and the noisy one (the same cached flight, seeded noise) of
    ``aircraft`` (the trim's stock aircraft, or the path of a private copy of it)."""
    aircraft = aircraft or TRIMS[TRIM][0]
    amplitude = float(np.radians(amplitude_deg))
    kwargs = dict(
        inputs=("delta_r",),
        leveller_gains=leveller,
        amplitude_rad=(float(np.radians(0.1)), amplitude),
        **_conditions(TRIM),
    )
    clean = fly_sweeps(aircraft, **kwargs)
    rms = {o: NOISE_FRACTION * float(np.sqrt(np.mean(getattr(clean, o) ** 2))) for o in OUTPUTS}
    surface = SURFACE_NOISE_FRACTION * amplitude
    rms |= {"delta_a": surface, "delta_r": surface}
    return clean, fly_sweeps(aircraft, noise_rms=rms, seed=seed, **kwargs)


def record_of(flight, with_aileron: bool = True) -> TimeRecord:
    outputs = {o: np.array(getattr(flight, o)) for o in OUTPUTS}
    aileron = np.array(flight.delta_a) if with_aileron else None
    return TimeRecord(np.array(flight.t), aileron, outputs, delta_r=np.array(flight.delta_r))


def perturbed(model, free, seed: int = SEED):
    """Each free parameter scaled by a seeded uniform factor in ``1 +- PERTURBATION``."""
    rng = np.random.default_rng(seed + 100)
    values = model.parameter_values()
    return model.with_values(
        {n: values[n] * (1 + rng.uniform(-PERTURBATION, PERTURBATION)) for n in free}
    )


def miss(model, surfaces, flight, output: str) -> float:
    """RMS of ``model``'s simulation on the measured ``surfaces`` (a flight: those the fit was
    given, with their noise) less ``flight``'s ``output`` (less its mean: the fit's bias), over
    the output's RMS (dimensionless)."""
    u = np.stack([np.asarray(surfaces.delta_a), np.asarray(surfaces.delta_r)])
    k = ALL_OUTPUTS.index(output)
    y = simulate(model, float(flight.t[1] - flight.t[0]), u, hold="foh").outputs[k]
    measured = np.asarray(getattr(flight, output))
    e = (y - measured) - np.mean(y - measured)
    return float(np.sqrt(np.mean(e**2)) / np.sqrt(np.mean(measured**2)))


def reference_values(free) -> tuple[dict[str, float], object]:
    """JSBSim's linearisation in the model's derivatives (the frequency-domain fit to it)."""
    result = fit(imported_model(TRIM), linearisation_measurement(TRIM), free, time_limit_s=60)
    return {n: e.value for n, e in result.estimates.items()}, result


def frequency_domain(record: TimeRecord) -> str:
    """What :func:`estimate_frequency_response` says of the record."""
    try:
        m = estimate_frequency_response([record])
    except MeasurementError as err:
        return f"refused: {type(err).__name__} ({err.field}): {err}"
    e = m.estimation
    said = f"accepted, {e.conditioning}, {len(m.channels)} channels, band {e.band}"
    if e.input_coherence is not None:
        c = np.asarray(e.input_coherence)
        said += f", input coherence median {np.median(c):.3f} max {c.max():.3f}"
    said += f", {np.size(e.inseparable_omega)} inseparable points"
    return said + (f", dropped {sorted(e.dropped_pairs)}" if e.dropped_pairs else "")


def run(
    amplitude_deg: float,
    leveller=LEVELLER,
    perturb: bool = True,
    seed: int = SEED,
    aircraft: str | None = None,
) -> dict:
    """Fly ``aircraft`` (:func:`leveller_flight`), fit, compare: the figures, by name. The
    reference is the stock aircraft's linearisation: a copy must not change its lateral
    derivatives."""
    clean, noisy = leveller_flight(amplitude_deg, leveller, seed, aircraft)
    record = record_of(noisy, with_aileron=leveller is not None)
    said = frequency_domain(record)
    stock = imported_model(TRIM)
    free = default_free(stock, recorded_pairs([record]))
    ref, ref_fit = reference_values(free)
    start = perturbed(stock, free, seed) if perturb else stock
    t0 = time.perf_counter()
    result = fit_output_error(start, [record], trim={"delta_a": 0.0, "delta_r": 0.0},
                              time_limit_s=300, max_iterations=MAX_ITERATIONS)  # fmt: skip
    elapsed = time.perf_counter() - t0
    ref_model = stock.with_values(ref)
    rows = []
    for name, estimate in result.fit.estimates.items():
        z = None if estimate.std is None else (estimate.value - ref[name]) / estimate.std
        rows.append((name, ref[name], stock.parameter_values()[name],
                     start.parameter_values()[name], estimate.value, estimate.std, z))  # fmt: skip
    determined = [z for *_, z in rows if z is not None]
    return {"clean": clean, "noisy": noisy, "said": said, "ref_fit": ref_fit, "stock": stock,
            "model_miss": {o: (miss(ref_model, noisy, clean, o),
                               miss(result.fit.model, noisy, clean, o)) for o in OUTPUTS},
            "ref_vs_stock": max(abs(ref[n] - stock.parameter_values()[n]) for n in free),
            "result": result, "rows": rows, "elapsed_s": elapsed,
            "within_2": sum(abs(z) < 2.0 for z in determined), "determined": len(determined),
            "max_z": max((abs(z) for z in determined), default=float("nan"))}  # fmt: skip

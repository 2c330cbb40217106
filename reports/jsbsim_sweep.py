"""The whole chain on shipped JSBSim aircraft that no test uses: ``python -m
reports.jsbsim_sweep [trim ...]``.

For each trim: the import (trim, derivatives), clean aileron and rudder sweeps, their composite
estimate against JSBSim's own linearisation (per pair, points of coherence >= 0.9: RMS dB,
deg and standardized RMS), then the loop "diagnose, add the named effect, refit" from the
imported model, and what it named that the aircraft lacks. A generalisation check, not a test:
its aircraft are not tuned to, and the Cessna 172 family and the 310 are not among them (they
are kept for acceptance). Failures to trim are printed, not raised.
"""

import sys

import numpy as np

from tests.importers import jsbsim_diagnosis as chain
from tests.importers.jsbsim_reference import INPUTS, frequency_response

SWEEP = {  # aircraft, true airspeed ft/s, altitude ft
    "OV10-cruise": ("OV10", 250.0, 5000.0),
    "DHC6-cruise": ("DHC6", 220.0, 5000.0),
    "A4-cruise": ("A4", 500.0, 10000.0),
    "global5000-cruise": ("global5000", 500.0, 20000.0),
    "737-cruise": ("737", 450.0, 15000.0),
    "pc7-slow": ("pc7", 200.0, 5000.0),
    "fokker50-cruise": ("fokker50", 400.0, 15000.0),
}
chain.TRIMS.update(SWEEP)  # the chain's helpers look their trims up there


def report(trim: str) -> None:
    try:
        model, reference = chain.imported_model(trim), chain.reference(trim)
    except Exception as err:  # a trim or model failure is part of the report
        print(f"{trim}: no import ({type(err).__name__}: {err})")
        return
    measurement = chain.chirp_measurement(trim)
    truth = frequency_response(reference.A, reference.B, reference.C, reference.D,
                               measurement.omega)  # fmt: skip
    print(f"{trim}: alpha0 {np.degrees(reference.alpha0):.2f} deg")
    for name, channel in measurement.channels.items():
        output, _, input_name = name.partition("/")
        exact = truth[chain.OUTPUTS.index(output), INPUTS.index(input_name or "delta_a")]
        high = channel.coherence >= 0.9
        if high.sum() < 3:
            continue
        ratio = channel.response[high] / exact[high]
        db, deg = 20 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))
        z = np.concatenate([db / channel.std_magnitude_db[high], deg / channel.std_phase_deg[high]])
        print(f"  {name:13s} {np.sqrt(np.mean(db**2)):6.3f} dB {np.sqrt(np.mean(deg**2)):6.2f} deg"
              f"  standardized {np.sqrt(np.mean(z**2)):5.2f}")  # fmt: skip
    history = chain.iterate(model, measurement, max_steps=3)
    print(f"  loop named {chain.named_effects(history)}; lacking {chain.lacking(history)}")


if __name__ == "__main__":
    for trim in sys.argv[1:] or SWEEP:
        report(trim)

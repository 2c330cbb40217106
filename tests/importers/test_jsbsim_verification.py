"""Time-domain verification on JSBSim (issue 12): a model identified from an aileron and a
rudder sweep of the t6texan2 (neither the Cessna 172 family nor the 310), verified against a
3-2-1-1 and doublet flown in light MIL-F-8785C turbulence, a record it was not identified from.

The identification starts from the imported model with its sideslip and damping derivatives
30 % off and fits them to the composite estimate of the two clean sweeps
(:func:`tests.importers.jsbsim_diagnosis.chirp_measurement`); the verification flight
(:func:`tests.importers.jsbsim_turbulence.fly_turbulent`, ``manoeuvre="3211_doublet"``) is 30 s
long, 2 deg of aileron and 4 deg of rudder, its outputs deviations from the trim.

Measured: Jrms 1.02 (acceptable: CIFER's guideline is 1 to 2), Theil's coefficient 0.04-0.05
on every output (good); the perturbed start 5.4; JSBSim's imported model itself 1.04. The
residual is the gusts' response (per output, rms weighted: beta 0.38 deg, p 1.25 deg/s,
r 0.50 deg/s, phi 1.56 deg, ay 0.90 ft/s^2, against a bank angle of 19 deg RMS); with a drift
estimated too, Jrms 0.96.
"""

import pytest

pytest.importorskip("jsbsim")

from app.identification.fit import fit  # noqa: E402
from app.identification.measurement import TimeRecord  # noqa: E402
from app.identification.verification import JRMS_ACCEPTABLE, TIC_GOOD, verdict, verify  # noqa: E402
from tests.importers.jsbsim_diagnosis import (  # noqa: E402
    TRIMS,
    _conditions,
    chirp_measurement,
    imported_model,
)
from tests.importers.jsbsim_flights import OUTPUTS  # noqa: E402
from tests.importers.jsbsim_turbulence import fly_turbulent  # noqa: E402

TRIM = "t6texan2-cruise"
OFF = ("Cl_beta", "Cn_beta", "Cl_p", "Cn_r")  # started 30 % off
AMPLITUDE_SCALE = 20.0  # x (0.1 deg, 0.2 deg): 2 deg of aileron, 4 deg of rudder


def identified():
    """The fit of the perturbed imported model to the two clean sweeps."""
    model = imported_model(TRIM)
    start = model.with_values({name: 1.3 * model.parameter_values()[name] for name in OFF})
    return start, fit(start, chirp_measurement(TRIM)).model


def verification_record() -> TimeRecord:
    conditions = _conditions(TRIM)
    flight = fly_turbulent(
        TRIMS[TRIM][0], conditions["airspeed_fps"], conditions["altitude_ft"],
        conditions["latitude_deg"], ("delta_a", "delta_r"), severity=1, seed=3,
        duration_s=30.0, amplitude_scale=AMPLITUDE_SCALE, manoeuvre="3211_doublet",
    )  # fmt: skip
    outputs = {o: getattr(flight, o) for o in OUTPUTS}
    return TimeRecord(flight.t, flight.delta_a, outputs, delta_r=flight.delta_r)


def test_the_identified_model_verifies_within_the_guideline_on_an_unseen_manoeuvre():
    start, model = identified()
    record = verification_record()
    result = verify(model, record, remove_input_trim=False)
    before = verify(start, record, remove_input_trim=False)
    print(f"\nJSBSim {TRIM}: identified Jrms = {result.jrms:.3f} ({verdict(result)}); "
          f"start Jrms = {before.jrms:.3f}; TIC "
          + ", ".join(f"{n} {f.tic:.3f}" for n, f in result.outputs.items()))  # fmt: skip
    assert result.jrms <= JRMS_ACCEPTABLE
    assert result.jrms < 0.25 * before.jrms
    assert all(f.tic <= TIC_GOOD for f in result.outputs.values())

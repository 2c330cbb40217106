"""JSBSim flights with a hidden effect: something the flight has and the imported model lacks.

The product's promise is "compare the model with measurements, see where it fails, learn which
physical effect is missing, add it, and watch the error fall". These helpers make the flights
that test it, for the propeller aircraft the importer takes through JSBSim's full trim
(:data:`TRIMS`: the ``J3Cub`` at 100 ft/s and the ``pa28`` at 140 ft/s, both at 3000 ft): the
aileron and the rudder sweeps of :func:`tests.importers.jsbsim_flights.fly_sweeps` (the same
trim, FCS map, sweep design, 1000 Hz integration, 100 Hz recording, 120 s, unforced drift
subtracted), with one effect inserted by the test harness around JSBSim (JSBSim's XML is
untouched):

- ``actuator_lag``: the pilot's aileron command (the designed surface deflection, rad, turned
  into JSBSim's normalised command by the FCS gain as ``fly_sweeps`` does) passes through
  ``1 / (tau s + 1)`` before it reaches ``fcs/aileron-cmd-norm``. The record's ``delta_a`` is
  the un-lagged design: the measured input is the command, the surface lags it. The rudder is
  untouched (the catalog's ``actuator_lag`` acts on ``input:delta_a`` only).
- ``sensor_lag_p``: the roll rate is recorded through ``1 / (tau s + 1)`` (a sensor's or an
  anti-aliasing filter's lag, on ``p`` alone): nothing in the catalog acts on one output, so
  the diagnosis should call it out of catalog and locate it in ``p``.
- ``time_delay``: both surface commands reach JSBSim ``tau`` late (a transport delay, a whole
  number of 1 ms integration steps); the record holds the commands as given.

The null case (``hidden=None``) records the designed deflections too: for these aircraft the
FCS is static and the one-sided FCS map makes the surface position the design to rounding
(checked: :data:`DESIGN_MATCH_RAD`), so the null flight is ``fly_sweeps``' own.

The lags are discretised by the bilinear transform at the rate they run at (1000 Hz for the
actuator, 100 Hz for the sensor): at 10 rad/s its frequency warping is 0.08 % at 100 Hz, far
below anything an estimate resolves.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import signal

from app.identification.measurement import FrequencyMeasurement, TimeRecord
from app.identification.spectra import estimate_frequency_response
from app.physics.model import LateralModel
from tests.importers.jsbsim_diagnosis import BAND, flight_conditions, model_of
from tests.importers.jsbsim_flights import (
    DEFAULT_AMPLITUDE_RAD,
    FORCE_Y,
    INPUTS,
    MASS,
    OUTPUTS,
    PROPERTIES,
    Flight,
    _command,
    fly_sweeps,
    sweep_design,
)
from tests.importers.jsbsim_reference import COMMANDS, _trim, open_aircraft

TRIMS = {  # aircraft, true airspeed ft/s, altitude ft (as tests/importers/test_jsbsim.py)
    "J3Cub": ("J3Cub", 100.0, 3000.0),
    "pa28": ("pa28", 140.0, 3000.0),
}
TRUTH = {
    "actuator_lag": 0.08,  # s: the aileron servo's time constant (12.5 rad/s bandwidth)
    "sensor_lag_p": 0.05,  # s: the roll-rate sensor's time constant
    "time_delay": 0.06,  # s: transport delay of both commands (60 integration steps)
}
HIDDEN = tuple(TRUTH)
SWEEPS = (("delta_a",), ("delta_r",))
TURBULENT_AMPLITUDE_SCALE = 4.0  # as jsbsim_turbulence.fly_turbulent's default
DESIGN_MATCH_RAD = 1e-9
"""The null flight's measured surface position and its design agree within this (rad)."""


def conditions(trim: str) -> dict[str, float]:
    return flight_conditions(*TRIMS[trim][1:])


def imported_model(trim: str) -> LateralModel:
    """The model of :data:`TRIMS` ``[trim]`` (:func:`tests.importers.jsbsim_diagnosis.model_of`)."""
    return model_of(*TRIMS[trim])


def first_order_lag(x: np.ndarray, tau: float, rate_hz: float) -> np.ndarray:
    """``1 / (tau s + 1)`` applied to samples of ``x`` at ``rate_hz`` (bilinear), from rest."""
    b, a = signal.bilinear([1.0], [tau, 1.0], fs=rate_hz)
    return signal.lfilter(b, a, x)


def delayed(x: np.ndarray, steps: int) -> np.ndarray:
    """``x`` ``steps`` samples late, zero (the trim) before."""
    out = np.zeros_like(x)
    out[steps:] = x[: len(x) - steps]
    return out


def _null(trim: str, inputs: tuple[str, ...]) -> Flight:
    flight = fly_sweeps(TRIMS[trim][0], inputs=inputs, **conditions(trim))
    for name in INPUTS:
        gap = float(np.max(np.abs(getattr(flight, name) - flight.design[name])))
        if gap > DESIGN_MATCH_RAD:
            raise RuntimeError(f"{trim}: {name}'s surface departs from its design by {gap} rad")
    return flight


@functools.cache
def _fly_commanded(trim: str, inputs: tuple[str, ...], hidden: str) -> dict[str, np.ndarray]:
    """The outputs (deviations from the trim, less the unforced drift) of the sweep ``inputs``
    flown with the surface commands altered by ``hidden`` (``actuator_lag``, ``time_delay``)."""

    null = _null(trim, inputs)
    aircraft = TRIMS[trim][0]
    c = conditions(trim)
    rate = null.integration_rate_hz
    k = round(rate / null.sample_rate_hz)
    dt = 1.0 / rate
    duration = float(null.t[-1])
    fdm = open_aircraft(aircraft)
    _trim(fdm, c["airspeed_fps"], c["altitude_ft"], c["latitude_deg"])
    if abs(fdm["aero/alpha-rad"] - null.trim.alpha0) > 1e-9:
        raise RuntimeError("the flight's trim is not the null flight's")
    fdm["propulsion/fuel_freeze"] = 1
    fdm.set_dt(dt)
    n_steps = round(duration * rate)
    t_fine = np.arange(n_steps + 1) * dt
    design = sweep_design(inputs, t_fine, duration_s=duration, amplitude_rad=DEFAULT_AMPLITUDE_RAD)
    # fly_sweeps' defaults, as the null flight
    for name in INPUTS:
        if np.max(np.abs(design[name][::k] - null.design[name])) > 1e-12:
            raise RuntimeError(f"{name}: the design is not the null flight's")
    flown = _altered(design, hidden, rate)
    gains, commands0 = null.trim.gains, null.trim.commands
    cmd = {
        name: [_command(s, commands0[name], gains[name]) for s in flown[name]] for name in INPUTS
    }
    (ca, _), (cr, _) = COMMANDS
    props = [PROPERTIES[o] for o in OUTPUTS if o != "ay"]

    def read() -> list[float]:
        return [fdm[p] for p in props] + [fdm[FORCE_Y] / fdm[MASS]]

    rows = [read()]
    for i in range(1, n_steps + 1):
        fdm[ca] = cmd["delta_a"][i]
        fdm[cr] = cmd["delta_r"][i]
        fdm.run()
        if i % k == 0:
            rows.append(read())
    data = np.asarray(rows)
    data -= data[0]
    names = [o for o in OUTPUTS if o != "ay"] + ["ay"]
    return {o: data[:, j] - null.unforced[o] for j, o in enumerate(names)}


def record(trim: str, inputs: tuple[str, ...], hidden: str | None) -> TimeRecord:
    """One sweep's record with ``hidden`` (None: the null flight): the inputs as commanded (the
    design, rad of surface), the outputs as sensed."""
    null = _null(trim, inputs)
    outputs = {o: np.array(getattr(null, o)) for o in OUTPUTS}
    if hidden in ("actuator_lag", "time_delay"):
        outputs = _fly_commanded(trim, inputs, hidden)
    elif hidden == "sensor_lag_p":
        outputs["p"] = first_order_lag(outputs["p"], TRUTH[hidden], null.sample_rate_hz)
    elif hidden is not None:
        raise ValueError(f"hidden={hidden!r}: one of {HIDDEN} or None")
    return TimeRecord(null.t, null.design["delta_a"], outputs, delta_r=null.design["delta_r"])


@functools.cache
def measurement(trim: str, hidden: str | None) -> FrequencyMeasurement:
    """The composite estimate (the estimator's defaults, over :data:`BAND`) of the trim's
    aileron and rudder sweeps with ``hidden``, as ``jsbsim_diagnosis.chirp_measurement``."""
    records = [record(trim, inputs, hidden) for inputs in SWEEPS]
    return estimate_frequency_response(records, band_rad_s=BAND)


def _altered(design: dict[str, np.ndarray], hidden: str, rate_hz: float) -> dict:
    """The surface commands JSBSim is given: the design with ``hidden`` applied."""
    tau = TRUTH[hidden]
    if hidden == "actuator_lag":
        return {
            "delta_a": first_order_lag(design["delta_a"], tau, rate_hz),
            "delta_r": design["delta_r"],
        }
    if hidden == "time_delay":
        return {name: delayed(design[name], round(tau * rate_hz)) for name in INPUTS}
    raise ValueError(f"hidden={hidden!r} does not alter the commands")


@functools.cache
def _fly_turbulent_commanded(
    trim: str, inputs: tuple[str, ...], hidden: str, severity: int, seed: int
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """:func:`tests.importers.jsbsim_turbulence.fly_turbulent`'s flight (the same trim, seed,
    turbulence, sweeps 4 times the default amplitudes) with the surface commands altered by
    ``hidden``: the outputs (deviations from the trim) and the commands as given (the design).
    """

    from tests.importers.jsbsim_turbulence import fly_turbulent

    aircraft = TRIMS[trim][0]
    c = conditions(trim)
    null = _null(trim, inputs)  # the FCS map and trim commands
    rate, k = 1000.0, 10
    fdm = open_aircraft(aircraft)
    fdm["simulation/randomseed"] = seed
    _trim(fdm, c["airspeed_fps"], c["altitude_ft"], c["latitude_deg"])
    fdm["propulsion/fuel_freeze"] = 1
    fdm.set_dt(1.0 / rate)
    fdm["atmosphere/turb-type"] = 3
    fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = 15.0
    fdm["atmosphere/turbulence/milspec/severity"] = severity
    n_steps = round(120.0 * rate)
    t_fine = np.arange(n_steps + 1) / rate
    design = sweep_design(
        inputs,
        t_fine,
        duration_s=120.0,
        band_rad_s=(0.2, 12.0),
        amplitude_rad=tuple(TURBULENT_AMPLITUDE_SCALE * a for a in DEFAULT_AMPLITUDE_RAD),
        taper_fraction=0.05,
        knee_rad_s=1.0,
        rudder_per_aileron=None,
    )  # fly_turbulent's
    flown = _altered(design, hidden, rate)
    gains, commands0 = null.trim.gains, null.trim.commands
    cmd = {n: [_command(v, commands0[n], gains[n]) for v in flown[n]] for n in INPUTS}
    (ca, _), (cr, _) = COMMANDS
    props = [PROPERTIES[o] for o in OUTPUTS if o != "ay"]
    rows = [[fdm[p] for p in props] + [fdm[FORCE_Y] / fdm[MASS]]]
    for i in range(1, n_steps + 1):
        fdm[ca] = cmd["delta_a"][i]
        fdm[cr] = cmd["delta_r"][i]
        fdm.run()
        if i % k == 0:
            rows.append([fdm[p] for p in props] + [fdm[FORCE_Y] / fdm[MASS]])
    data = np.asarray(rows)
    data -= data[0]
    reference = fly_turbulent(
        aircraft, c["airspeed_fps"], c["altitude_ft"], c["latitude_deg"], inputs,
        severity=severity, seed=seed,
    )  # fmt: skip
    for name in INPUTS:  # the design is fly_turbulent's (its surfaces: the design, static FCS)
        if np.max(np.abs(design[name][::k] - getattr(reference, name))) > DESIGN_MATCH_RAD:
            raise RuntimeError(f"{name}: the design is not fly_turbulent's")
    names = [o for o in OUTPUTS if o != "ay"] + ["ay"]
    return {o: data[:, j] for j, o in enumerate(names)}, {n: design[n][::k] for n in INPUTS}


def turbulent_record(
    trim: str, inputs: tuple[str, ...], hidden: str | None, severity: int = 1, seed: int = 1
) -> TimeRecord:
    """One sweep flown in JSBSim's MIL-F-8785C turbulence of ``severity`` (the gusts seeded),
    4 times the default amplitudes, with ``hidden``; inputs as commanded."""
    from tests.importers.jsbsim_turbulence import fly_turbulent

    c = conditions(trim)
    if hidden in ("actuator_lag", "time_delay"):
        outputs, commanded = _fly_turbulent_commanded(trim, inputs, hidden, severity, seed)
        t = np.arange(len(outputs["p"])) / 100.0
        return TimeRecord(t, commanded["delta_a"], outputs, delta_r=commanded["delta_r"])
    flight = fly_turbulent(
        TRIMS[trim][0], c["airspeed_fps"], c["altitude_ft"], c["latitude_deg"], inputs,
        severity=severity, seed=seed,
    )  # fmt: skip
    outputs = {o: np.array(getattr(flight, o)) for o in OUTPUTS}
    if hidden == "sensor_lag_p":
        outputs["p"] = first_order_lag(outputs["p"], TRUTH[hidden], 100.0)
    elif hidden is not None:
        raise ValueError(f"hidden={hidden!r}: one of {HIDDEN} or None")
    return TimeRecord(flight.t, flight.delta_a, outputs, delta_r=flight.delta_r)


@functools.cache
def turbulent_measurement(
    trim: str, hidden: str | None, severity: int = 1, seed: int = 1
) -> FrequencyMeasurement:
    """The composite estimate of the two sweeps flown in turbulence (seeds ``seed``,
    ``seed + 1``), as ``jsbsim_diagnosis.turbulent_measurement``."""
    records = [
        turbulent_record(trim, inputs, hidden, severity, seed + k)
        for k, inputs in enumerate(SWEEPS)
    ]
    return estimate_frequency_response(records, band_rad_s=BAND)

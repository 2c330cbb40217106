"""Chirp flights in JSBSim's atmospheric turbulence: process noise for the diagnosis report.

:func:`fly_turbulent` flies the sweeps of :func:`tests.importers.jsbsim_flights.fly_sweeps`
(the same trim, FCS map, sweep design, 1000 Hz integration and 100 Hz recording) with JSBSim's
MIL-F-8785C turbulence (``atmosphere/turb-type`` 3, ``ttMilspec``) switched on after the trim,
of a given ``atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps`` and ``severity``, and
JSBSim's random generator seeded (``simulation/randomseed``). The outputs are deviations from
the trim (the unforced drift is not subtracted: an unforced flight would fly other gusts).

At 5000-10000 ft the MIL-F-8785C model's intensity depends on ``severity`` only (the wind at
20 ft does not enter): ``severity`` 1 ("light") against the default sweeps (0.1 deg aileron,
0.2 deg rudder) leaves gust responses 1.0-2.7 times the sweep's RMS (t6texan2 cruise), so the
sweeps are flown ``amplitude_scale`` (default 4) times larger: 0.4 deg aileron, 0.8 deg rudder,
where JSBSim's own nonlinearity is 1-3 % of the response (``test_jsbsim_flights.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from tests.importers.jsbsim_flights import (
    DEFAULT_AMPLITUDE_RAD,
    FORCE_Y,
    INPUTS,
    MASS,
    OUTPUTS,
    PROPERTIES,
    _command,
    _fcs_map,
    sweep_design,
)
from tests.importers.jsbsim_reference import COMMANDS, _trim, open_aircraft


@dataclass(frozen=True)
class TurbulentFlight:
    """``t`` s; ``delta_a, delta_r`` rad (measured); outputs as :class:`Flight` (deviations)."""

    t: np.ndarray
    delta_a: np.ndarray
    delta_r: np.ndarray
    beta: np.ndarray
    p: np.ndarray
    r: np.ndarray
    phi: np.ndarray
    ay: np.ndarray


def three_two_one_one_doublet(
    t: np.ndarray, amplitude_rad: tuple[float, float]
) -> dict[str, np.ndarray]:
    """An aileron 3-2-1-1 of 1 s units from t = 1 s, then a rudder doublet of 2 s a side from
    t = 12 s (surface rad), each smoothed over 0.1 s (a pilot's or an actuator's ramp)."""

    def pulse(start: float, width: float) -> np.ndarray:
        ramp = 0.1  # s
        rise = np.clip((t - start) / ramp, 0.0, 1.0)
        fall = np.clip((t - start - width) / ramp, 0.0, 1.0)
        return rise - fall

    aileron = pulse(1.0, 3.0) - pulse(4.0, 2.0) + pulse(6.0, 1.0) - pulse(7.0, 1.0)
    rudder = pulse(12.0, 2.0) - pulse(14.0, 2.0)
    return {"delta_a": amplitude_rad[0] * aileron, "delta_r": amplitude_rad[1] * rudder}


@lru_cache(maxsize=16)
def fly_turbulent(
    aircraft: str,
    airspeed_fps: float,
    altitude_ft: float,
    latitude_deg: float,
    inputs: tuple[str, ...],
    windspeed_fps: float = 15.0,
    severity: int = 1,
    seed: int = 1,
    duration_s: float = 120.0,
    amplitude_scale: float = 4.0,
    manoeuvre: str = "sweeps",
) -> TurbulentFlight:
    """``manoeuvre``: ``"sweeps"`` (the sweeps of ``inputs``) or ``"3211_doublet"`` (an aileron
    3-2-1-1 and a rudder doublet, :func:`three_two_one_one_doublet`: the verification
    manoeuvre, ``inputs`` ignored), ``amplitude_scale`` times the default sweep amplitudes."""

    sample_hz, integration_hz = 100.0, 1000.0
    k = round(integration_hz / sample_hz)
    fdm = open_aircraft(aircraft)
    fdm["simulation/randomseed"] = seed
    _trim(fdm, airspeed_fps, altitude_ft, latitude_deg)
    fdm["propulsion/fuel_freeze"] = 1
    fdm.set_dt(1.0 / integration_hz)
    fdm["atmosphere/turb-type"] = 3
    fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = windspeed_fps
    fdm["atmosphere/turbulence/milspec/severity"] = severity
    gains = _fcs_map(aircraft, airspeed_fps, altitude_ft, latitude_deg)
    commands0 = {name: fdm[c] for name, (c, _) in zip(INPUTS, COMMANDS, strict=True)}
    n_steps = round(duration_s * integration_hz)
    t_fine = np.arange(n_steps + 1) / integration_hz
    amplitude = tuple(amplitude_scale * a for a in DEFAULT_AMPLITUDE_RAD)
    if manoeuvre == "3211_doublet":
        design = three_two_one_one_doublet(t_fine, amplitude)
    else:
        design = sweep_design(inputs, t_fine, duration_s=duration_s, amplitude_rad=amplitude)
    channels = INPUTS + OUTPUTS

    def read() -> list[float]:
        return [fdm[FORCE_Y] / fdm[MASS] if c == "ay" else fdm[PROPERTIES[c]] for c in channels]

    (ca, _), (cr, _) = COMMANDS
    rows = [read()]
    for i in range(1, n_steps + 1):
        fdm[ca] = _command(design["delta_a"][i], commands0["delta_a"], gains["delta_a"])
        fdm[cr] = _command(design["delta_r"][i], commands0["delta_r"], gains["delta_r"])
        fdm.run()
        if i % k == 0:
            rows.append(read())
    data = np.asarray(rows)
    data = data - data[0]
    t = np.arange(len(rows)) / sample_hz
    return TurbulentFlight(t, *(data[:, j] for j in range(len(channels))))

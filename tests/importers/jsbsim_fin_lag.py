"""JSBSim flights of an aircraft whose fin's side force lags the sideslip: independent data
for the seed's unsteady tail side force (``unsteady_tail_sideforce``).

The aircraft is the ``J3Cub`` (neither the Cessna 172 family nor the 310, which are reserved for
acceptance): its file gives the fin's area and arm (``<vtailarea>`` 10.2 ft^2, ``<vtailarm>``
13.4 ft), and it is trimmed and flown as :mod:`tests.importers.jsbsim_hidden` flies it (100 ft/s,
3000 ft, JSBSim's full trim). :func:`lagged_copy` writes a private copy of its folder whose
aerodynamics add, to each lateral axis, the fin's share of the sideslip force times
``beta_lag - beta``, ``beta_lag`` a first-order lag ``1 / (tau s + 1)`` of ``aero/beta-rad``
(a ``<lag_filter>`` in a ``<system>`` of the copy). In steady flight ``beta_lag = beta``: the
trim and every steady response are the stock aircraft's; in motion the fin's whole sideslip
side force (and its rolling and yawing moments) is ``C_v beta_lag``, the stock's ``C_v beta``
lagged.

The fin (what is assumed, :data:`FIN`)
-------------------------------------
- ``Sv = 10.2 ft^2``, ``lv = 13.4 ft`` (the file's ``<metrics>``; ``lv`` taken from the CG, as
  aeromatic++ defines it), ``cw = 5.25 ft`` (``<chord>``).
- Height (fin and rudder, root to tip) ``b_v = 3.0 ft`` (assumed: a J-3's fin and rudder stand
  about 3 ft above the rear fuselage); mean chord ``cv = Sv / b_v = 3.4 ft``.
- Effective aspect ratio ``A = 1.55 b_v^2 / Sv = 1.37`` (the factor 1.55: the fuselage and the
  horizontal tail at the root act as an end plate), and Helmbold's lifting-surface slope
  ``a = 2 pi A / (2 + sqrt(A^2 + 4)) = 1.94`` per rad: ``Cy_beta_v = -1.94`` (referred to
  ``Sv`` and the freestream dynamic pressure, no sidewash: ``dsigma_dbeta = 0``).
- ``Zv = 1.4 ft``: the fin's centre of pressure (about 45 % of its height) above the CG, the
  fin's root on the rear fuselage's top line, which is about the CG's height (the CG is 1.9 ft
  below the file's reference point, the thrust line 0.1 ft below the CG).
- The fin's shares, per rad (:func:`fin_shares`): side force ``(Sv/Sw) Cy_beta_v = -0.111``
  (83 % of the file's -0.134; 71 % of the import's body-axis -0.156, whose rest is the -CD
  projection), yaw ``-(Sv lv / (Sw b)) Cy_beta_v = +0.042`` (70 % of the file's and the
  import's 0.060), roll ``(Sv Zv / (Sw b)) Cy_beta_v = -0.0044``. A fin a little short of the
  whole ``Cy_beta`` and ``Cn_beta`` of this file (whose fuselage adds little side force) is
  the most it plausibly has.

The moments are written about the file's aerodynamic reference point, from which JSBSim moves
them to the CG with the side force's own arm: the roll and yaw functions carry ``Zv + dz`` and
``-lv - dx`` (``dx, dz`` the reference point from the CG in body axes, read from the loaded
FDM), so that about the CG the fin's force acts at ``(-lv, 0, -Zv)``.

The lag in JSBSim
-----------------
A ``<lag_filter>``'s coefficients are fixed from the FCS's time step at load (JSBSim's default
1/120 s), and every ``run_ic`` (``dt = 0``, many in a trim) steps it. Its ``c1`` is therefore a
property (:data:`C1`) set by an ``<fcs_function>`` ahead of it: ``dt / (tau dt_load)`` in flight,
which makes it the bilinear ``1 / (tau s + 1)`` at the flight's ``dt``; ``2 / dt_load`` while
``simulation/dt`` is 0, which makes the output the mean of the last two inputs, so that
``beta_lag = beta`` through a trim and after each ``run_ic``. The filter reads ``aero/beta-rad``
of the previous step (JSBSim runs its systems before its aerodynamics): 1 ms late.
"""

from __future__ import annotations

import functools
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np

from app.physics.fin import helmbold_lift_slope
from tests.importers.jsbsim_hidden import conditions

AIRCRAFT = "J3Cub"
TRIM = "J3Cub"  # jsbsim_hidden.TRIMS: 100 ft/s, 3000 ft
DT_LOAD = 1.0 / 120.0
"""JSBSim's default time step, at which the copy is loaded (its filter's coefficients')."""
BETA_LAG = "fin-lag/beta-lag-rad"
C1 = "fin-lag/c1"

FIN_HEIGHT_FT = 3.0  # b_v, assumed (see the module doc)
END_PLATE = 1.55
ZV_FT = 1.4  # assumed (see the module doc)


@functools.cache
def metrics() -> dict[str, float]:
    """The stock file's metrics and reference point from the CG (body axes, ft), at the trim."""
    from tests.importers.jsbsim_reference import _trim, open_aircraft

    fdm = open_aircraft(AIRCRAFT)
    c = conditions(TRIM)
    _trim(fdm, c["airspeed_fps"], c["altitude_ft"], c["latitude_deg"])
    structural = {
        axis: (fdm[f"metrics/aero-rp-{axis}-in"] - fdm[f"inertia/cg-{axis}-in"]) / 12.0
        for axis in "xyz"
    }  # JSBSim's structural frame: x aft, y right, z up
    return {
        "Sw": fdm["metrics/Sw-sqft"],
        "bw": fdm["metrics/bw-ft"],
        "cw": fdm["metrics/cbarw-ft"],
        "Sv": fdm["metrics/Sv-sqft"],
        "lv": fdm["metrics/lv-ft"],
        "dx": -structural["x"],  # body x forward
        "dz": -structural["z"],  # body z down
        "V": fdm["velocities/vt-fps"],
    }


def fin() -> dict[str, float]:
    """The fin in the whole-airframe form's fields (ft, ft^2, per rad)."""
    m = metrics()
    return {
        "tail_area": m["Sv"],
        "lv": m["lv"],
        "Zv": ZV_FT,
        "tail_chord": m["Sv"] / FIN_HEIGHT_FT,
        "Cy_beta_v": -helmbold_lift_slope(FIN_HEIGHT_FT, m["Sv"], endplate_factor=END_PLATE),
        "dsigma_dbeta": 0.0,
        "wing_chord": m["cw"],
    }


FIN = fin  # the assumed fin, as a function (it reads the file's metrics)


def fin_shares() -> dict[str, float]:
    """The fin's shares of ``Cy_beta, Cl_beta, Cn_beta`` about the CG (per rad)."""
    m, f = metrics(), fin()
    ratio = f["tail_area"] / m["Sw"] * f["Cy_beta_v"]
    return {
        "Cy": ratio,
        "Cl": ratio * f["Zv"] / m["bw"],
        "Cn": -ratio * f["lv"] / m["bw"],
    }


def lag_time_s(z: float, V: float | None = None) -> float:
    """The seed's lag time ``cv / (2 z V)`` of ``unsteady_tail_sideforce`` with ``y = 1``."""
    return fin()["tail_chord"] / (2.0 * z * (metrics()["V"] if V is None else V))


def z_of(tau: float) -> float:
    """The ``z`` of ``unsteady_tail_sideforce`` (``y = 1``) whose lag is ``tau`` s."""
    return fin()["tail_chord"] / (2.0 * metrics()["V"] * tau)


def _system(tau: float) -> str:
    return f"""
 <system name="hidden fin lag">
  <channel name="fin lag">
   <fcs_function name="{C1}">
    <function>
     <ifthen>
      <eq> <property>simulation/dt</property> <value>0</value> </eq>
      <value>{2.0 / DT_LOAD!r}</value>
      <quotient>
       <property>simulation/dt</property>
       <value>{tau * DT_LOAD!r}</value>
      </quotient>
     </ifthen>
    </function>
   </fcs_function>
   <lag_filter name="{BETA_LAG}">
    <input>aero/beta-rad</input>
    <c1>{C1}</c1>
   </lag_filter>
  </channel>
 </system>
"""


def _function(axis: str, coefficient: float, moment: bool) -> str:
    span = "\n     <property>metrics/bw-ft</property>" if moment else ""
    return f"""
    <function name="aero/{"moment" if moment else "force"}/{axis}_fin_lag">
     <description>The fin's share of the sideslip {axis.lower()} term, lagged</description>
     <product>
      <property>aero/qbar-psf</property>
      <property>metrics/Sw-sqft</property>{span}
      <difference>
       <property>{BETA_LAG}</property>
       <property>aero/beta-rad</property>
      </difference>
      <value>{coefficient!r}</value>
     </product>
    </function>
"""


def coefficients_about_reference_point() -> dict[str, float]:
    """The coefficients the copy's SIDE (wind axes, +right), ROLL and YAW (body axes, about
    the file's reference point) functions carry: about the CG, the fin's shares."""
    m, f = metrics(), fin()
    ratio = f["tail_area"] / m["Sw"] * f["Cy_beta_v"]
    return {
        "SIDE": ratio,
        "ROLL": ratio * (f["Zv"] + m["dz"]) / m["bw"],
        "YAW": ratio * (-f["lv"] - m["dx"]) / m["bw"],
    }


_COPIES = tempfile.TemporaryDirectory(prefix="jsbsim-fin-lag-")


@functools.cache
def lagged_copy(tau: float) -> str:
    """The path of a private copy of the aircraft's folder with the hidden fin lag ``tau`` s."""
    import jsbsim

    source = Path(jsbsim.get_default_root_dir()) / "aircraft" / AIRCRAFT
    folder = Path(_COPIES.name) / f"tau-{tau:g}" / AIRCRAFT
    shutil.copytree(source, folder)
    xml = folder / f"{AIRCRAFT}.xml"
    text = xml.read_text()
    text, n = re.subn(r"(\n\s*<flight_control\b)", _system(tau) + r"\1", text, count=1)
    if n != 1:
        raise RuntimeError("no <flight_control> to put the fin lag's system before")
    c = coefficients_about_reference_point()
    for axis, moment in (("SIDE", False), ("ROLL", True), ("YAW", True)):
        pattern = rf'(<axis name="{axis}">)'
        text, n = re.subn(pattern, r"\1" + _function(axis, c[axis], moment), text, count=1)
        if n != 1:
            raise RuntimeError(f"no {axis} axis in {xml}")
    xml.write_text(text)
    _check_load_step(str(folder))
    return str(folder)


def _check_load_step(folder: str) -> None:
    from tests.importers.jsbsim_reference import open_aircraft

    fdm = open_aircraft(folder)
    if abs(fdm["simulation/channel-dt"] - DT_LOAD) > 1e-12:
        raise RuntimeError(f"the copy loads at dt {fdm['simulation/channel-dt']}, not {DT_LOAD}")


@functools.cache
def imported() -> dict:
    """The stock aircraft's import at the trim (``import_jsbsim_aircraft``)."""
    from app.importers.jsbsim import import_jsbsim_aircraft

    return import_jsbsim_aircraft(AIRCRAFT, **conditions(TRIM))


def lag_columns() -> np.ndarray:
    """``d[beta', p', r', ay] / d(beta_lag - beta)``: the fin's shares as accelerations."""
    ac, share = imported(), fin_shares()
    q = 0.5 * ac["rho"] * ac["V"] ** 2
    S, b, m = ac["wing_area"], ac["span"], ac["mass"]
    Y, L, N = q * S * share["Cy"], q * S * b * share["Cl"], q * S * b * share["Cn"]
    J = np.array([[ac["Ix"], -ac["Ixz"]], [-ac["Ixz"], ac["Iz"]]])
    p_dot, r_dot = np.linalg.solve(J, [L, N])
    return np.array([Y / (m * ac["V"]), p_dot, r_dot, Y / m])


def lagged_state_space(A, B, C, D, tau: float):
    """A lateral model ``(A, B, C, D)`` (states ``beta, p, r, phi``, outputs ``beta, p, r, phi,
    ay``) with the fin's sideslip share through ``1 / (tau s + 1)``: a fifth state ``beta_lag``."""
    beta_dot, p_dot, r_dot, ay = lag_columns()
    force = np.array([beta_dot, p_dot, r_dot, 0.0])
    A5 = np.zeros((5, 5))
    A5[:4, :4] = A
    A5[:4, 0] -= force
    A5[:4, 4] = force
    A5[4, 0], A5[4, 4] = 1.0 / tau, -1.0 / tau
    B5 = np.vstack([B, np.zeros((1, 2))])
    C5 = np.hstack([C, np.zeros((5, 1))])
    C5[4, 0] -= ay
    C5[4, 4] = ay
    return A5, B5, C5, D


def predicted_change(tau: float, omega: np.ndarray) -> dict[str, tuple[float, float]]:
    """Per pair, the largest change (dB, deg) the lag makes to JSBSim's linearisation."""
    from tests.importers.jsbsim_reference import (
        compare_bode,
        frequency_response,
        jsbsim_lateral_reference,
    )

    ref = jsbsim_lateral_reference(AIRCRAFT, **conditions(TRIM))
    H0 = frequency_response(ref.A, ref.B, ref.C, ref.D, omega)
    H1 = frequency_response(*lagged_state_space(ref.A, ref.B, ref.C, ref.D, tau), omega)
    return compare_bode(H1, H0)


TAU_S = 0.08
"""The hidden lag, s: the largest change it makes to the J3Cub's responses over 0.3-12 rad/s is
2.2 dB (p/delta_r) and 11.8 deg (r/delta_a) (:func:`predicted_change`); z = cv / (2 V tau)
= 0.213 in ``unsteady_tail_sideforce`` with y = 1."""
SWEEPS = (("delta_a",), ("delta_r",))
VERIFICATION_AMPLITUDE_SCALE = 10.0  # x (0.1, 0.2) deg: 1 deg of aileron, 2 deg of rudder
VERIFICATION_SEVERITY = 0
"""MIL-F-8785C severity of the verification flight: 0, calm (in light turbulence, severity 1,
the gusts' response dominates the residual of a 1 deg manoeuvre: Jrms 0.49-0.50 with or
without the effect)."""


def aircraft(lagged: bool) -> str:
    """What to fly: the stock aircraft's name, or the path of its copy with the lag."""
    return lagged_copy(TAU_S) if lagged else AIRCRAFT


def _record(flight):
    from app.identification.measurement import TimeRecord
    from tests.importers.jsbsim_flights import OUTPUTS

    outputs = {o: np.array(getattr(flight, o)) for o in OUTPUTS}
    return TimeRecord(flight.t, flight.delta_a, outputs, delta_r=flight.delta_r)


def sweep_records(lagged: bool) -> list:
    """The clean aileron and rudder sweeps (:func:`tests.importers.jsbsim_flights.fly_sweeps`'
    defaults: open loop, no wings-leveller, 120 s, 0.2-12 rad/s, 0.1 deg / 0.2 deg)."""
    from tests.importers.jsbsim_flights import fly_sweeps

    return [
        _record(fly_sweeps(aircraft(lagged), inputs=inputs, **conditions(TRIM)))
        for inputs in SWEEPS
    ]


def turbulent_records(lagged: bool, seed: int = 1) -> list:
    """The same sweeps, 4 times larger, in JSBSim's light MIL-F-8785C turbulence (seeds
    ``seed``, ``seed + 1``), with seeded sensor noise of 2 % of each output's RMS."""
    from tests.importers.jsbsim_turbulence import fly_turbulent

    c = conditions(TRIM)
    out = []
    rng = np.random.default_rng(seed)
    for k, inputs in enumerate(SWEEPS):
        flight = fly_turbulent(
            aircraft(lagged), c["airspeed_fps"], c["altitude_ft"], c["latitude_deg"], inputs,
            severity=1, seed=seed + k,
        )  # fmt: skip
        record = _record(flight)
        for y in record.outputs.values():
            y += NOISE_FRACTION * float(np.sqrt(np.mean(y**2))) * rng.standard_normal(y.shape)
        out.append(record)
    return out


NOISE_FRACTION = 0.02


def verification_record(lagged: bool):
    """An aileron 3-2-1-1 and a rudder doublet (1 deg, 2 deg; 30 s), calm
    (:data:`VERIFICATION_SEVERITY`): a manoeuvre not fitted, flown as
    ``test_jsbsim_verification.py`` flies it."""
    from tests.importers.jsbsim_turbulence import fly_turbulent

    c = conditions(TRIM)
    flight = fly_turbulent(
        aircraft(lagged), c["airspeed_fps"], c["altitude_ft"], c["latitude_deg"],
        ("delta_a", "delta_r"), severity=VERIFICATION_SEVERITY, seed=3, duration_s=30.0,
        amplitude_scale=VERIFICATION_AMPLITUDE_SCALE, manoeuvre="3211_doublet",
    )  # fmt: skip
    return _record(flight)


@functools.cache
def measurement(lagged: bool):
    """The composite estimate (the estimator's defaults over 0.3-10 rad/s) of the clean sweeps."""
    from app.identification.spectra import estimate_frequency_response
    from tests.importers.jsbsim_diagnosis import BAND

    return estimate_frequency_response(sweep_records(lagged), band_rad_s=BAND)


@functools.cache
def turbulent_measurement(lagged: bool):
    from app.identification.spectra import estimate_frequency_response
    from tests.importers.jsbsim_diagnosis import BAND

    return estimate_frequency_response(turbulent_records(lagged), band_rad_s=BAND)

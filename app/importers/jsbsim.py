"""Whole-airframe lateral aircraft fields from a JSBSim aircraft, trimmed in straight level flight.

The importer loads an aircraft that ships with the PyPI ``jsbsim`` package (or one from a folder),
trims it wings-level at a true airspeed and altitude (an asymmetric aircraft, such as a single
propeller's, with the aileron, rudder and slight bank of JSBSim's full trim), and takes the
lateral-directional
derivatives by central differences of JSBSim's own aerodynamic force and moment outputs at that
trim. JSBSim's linearisation (``jsbsim.FGLinearization``) is deliberately not used, so that it
stays an independent check of the result (``tests/importers``).

``jsbsim`` is an optional extra (``pip install '.[jsbsim]'``) and is imported only when an import
is asked for; without it :class:`JSBSimNotInstalledError` is raised and nothing else is affected.

Conventions of the returned fields (those of the physics core)
--------------------------------------------------------------
- Body axes at the trim (x forward along JSBSim's body x, z down), moments about the CG.
- ``Ixz = +∫ x z dm`` in body axes, so that ``L = Ix p' - Ixz r'`` and ``N = Iz r' - Ixz p'``.
  JSBSim's property ``inertia/ixz-slugs_ft2`` is the inertia-tensor element ``J[0, 2]``
  (``FGMassBalance::GetIxz`` returns ``mJ(1,3)``, and its equations of motion use
  ``Ixz = -mJ(1,3)``), that is ``-∫ x z dm``: the importer negates it.
- ``delta_a`` is ``fcs/left-aileron-pos-rad`` and ``delta_r`` is ``fcs/rudder-pos-rad``: the surface
  deflections, in rad, that JSBSim's aerodynamic tables read. JSBSim's sign: a positive aileron
  command (stick right) gives a positive ``left-aileron-pos-rad`` and a positive (right-wing-down)
  rolling moment, so ``Cl_da > 0`` as in the seed's Navion. A positive rudder command gives a
  positive ``rudder-pos-rad``, a positive side force and a nose-left yawing moment in the aircraft
  tested (``t6texan2``, ``T37``): ``Cy_dr > 0``, ``Cn_dr < 0``, the textbook trailing-edge-left
  convention. Both surfaces keep JSBSim's own sign. The mapping from the normalised commands
  ``fcs/aileron-cmd-norm`` and ``fcs/rudder-cmd-norm`` is measured at the trim and stated in the
  description.
- Derivatives per rad, rate derivatives per unit of ``p b / 2V`` and ``r b / 2V``.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

from app.importers.configuration import Configuration, load, loading, loading_words
from app.importers.errors import JSBSimModelError, JSBSimNotInstalledError, JSBSimTrimError

CLEAN = Configuration()
"""Flaps and gear up, fuel and payload as the file loads them."""

G_FT_S2 = 32.174
"""Standard gravity, ft/s^2, as in the physics core's lateral equations."""

AILERON_COMMAND = "fcs/aileron-cmd-norm"
AILERON_POSITION = "fcs/left-aileron-pos-rad"
RUDDER_COMMAND = "fcs/rudder-cmd-norm"
RUDDER_POSITION = "fcs/rudder-pos-rad"

STATE_STEPS = {"beta": 1e-4, "p": 1e-3, "r": 1e-3}
"""Central-difference half-steps: rad for ``beta``, rad/s for ``p`` and ``r``."""

COMMAND_STEP = 1e-3
"""Central-difference half-step of the normalised surface commands (about 0.02 deg of surface)."""

EARTH_RATE_RAD_S = 7.292115e-5
"""Rotation rate of JSBSim's default planet (WGS84 Earth), rad/s."""

TRIM_RESIDUAL_LIMIT = 1e-6
"""Largest lateral acceleration left by the trim: rad/s^2 for ``p'``, ``r'``; ft/s^2 for ``v'``
beyond the Coriolis term."""

MAX_TRIM_BANK_RAD = math.radians(5.0)
"""Largest bank, and sideslip, of a full (asymmetric) trim, rad: the model is linearised about
wings-level flight without sideslip, and drops terms of order ``1 - cos`` of them (0.4 % at
5 deg). A propeller's torque is balanced by a few tenths of a degree of aileron and no bank."""


@dataclass(frozen=True)
class _Trim:
    """The trimmed flight condition, as JSBSim reports it."""

    V: float  # ft/s, true airspeed
    altitude_ft: float
    latitude_deg: float
    gravity: float  # ft/s^2, JSBSim's effective gravity at the trim
    alpha0: float  # rad
    theta0: float  # rad
    rho: float  # slug/ft^3
    qbar: float  # lbf/ft^2
    aileron_command: float  # normalised
    rudder_command: float  # normalised
    phi0: float = 0.0  # rad, bank of a full trim
    beta0: float = 0.0  # rad, sideslip of a full trim
    full: bool = False  # JSBSim's full trim (controls balancing an asymmetry), not the level one


NOT_INSTALLED = "the JSBSim importer needs the optional extra 'jsbsim': pip install '.[jsbsim]'"


def _load_jsbsim() -> ModuleType:
    try:
        import jsbsim
    except ImportError as err:
        raise JSBSimNotInstalledError(NOT_INSTALLED) from err
    return jsbsim


def _open(
    jsbsim: ModuleType, aircraft: str | os.PathLike[str], root_dir: str | None, scratch: str
) -> tuple[Any, Path]:
    """An ``FGFDMExec`` with the aircraft loaded, and the path of its XML file.

    The aircraft is loaded from a copy of its folder in ``scratch`` without the sockets its
    files may declare (:func:`without_sockets`), and the ``<output>`` files it may declare
    (the shipped B17 writes ``JSBoutB17.csv``) go to ``scratch``: an import never writes into
    the server's working directory, listens on a port or sends to one. JSBSim's banner is not
    printed (its process-wide debug level is 0 while the FDM is made, then restored).
    """
    base = jsbsim.FGJSBBase()
    level, base.debug_lvl = base.debug_lvl, 0
    try:
        fdm = jsbsim.FGFDMExec(root_dir)
    finally:
        base.debug_lvl = level
    fdm.set_debug_level(0)
    fdm.set_output_path(scratch)
    root = Path(fdm.get_root_dir())
    folder = Path(aircraft) if Path(aircraft).is_dir() else root / "aircraft" / str(aircraft)
    xml = folder / f"{folder.name}.xml"
    if not xml.is_file():
        raise JSBSimModelError(f"JSBSim cannot load the aircraft {str(aircraft)!r}")
    copy = Path(scratch) / "aircraft" / folder.name
    shutil.copytree(folder, copy)
    for path in copy.rglob("*.xml"):
        path.write_bytes(without_sockets(path.read_bytes()))
    loaded = fdm.load_model_with_paths(
        folder.name, str(copy.parent), str(root / "engine"), str(root / "systems")
    )
    if not loaded:
        raise JSBSimModelError(f"JSBSim cannot load the aircraft {str(aircraft)!r}")
    return fdm, xml


SOCKETS = tuple(
    re.compile(pattern, re.DOTALL | re.IGNORECASE)
    for pattern in (
        rb"<input\b[^>]*\bport\s*=[^>]*/>",
        rb"<input\b[^>]*\bport\s*=[^>]*>.*?</input\s*>",
        rb"<output\b[^>]*\btype\s*=\s*[\"']SOCKET[\"'][^>]*/>",
        rb"<output\b[^>]*\btype\s*=\s*[\"']SOCKET[\"'][^>]*>.*?</output\s*>",
    )
)
"""JSBSim's network directives: an ``<input port="...">`` (a server that takes ``set``
commands for the aircraft's properties) and an ``<output type="SOCKET">``. A flight-control
component's ``<input>`` and ``<output>`` (a property name, no attributes) do not match."""


def without_sockets(xml: bytes) -> bytes:
    """An aircraft file's text without its network directives (:data:`SOCKETS`): the shipped
    737 listens on port 5137 and would take commands from anyone who connects."""
    for pattern in SOCKETS:
        xml = pattern.sub(b"", xml)
    return xml


def _effective_gravity(fdm: Any) -> float:
    """JSBSim's gravity at its present position less the vertical centrifugal term, ft/s^2."""
    latitude = fdm["position/lat-geod-rad"]
    centrifugal = EARTH_RATE_RAD_S**2 * fdm["position/radius-to-vehicle-ft"] * math.cos(latitude)
    return float(fdm["accelerations/gravity-ft_sec2"] - centrifugal * math.cos(latitude))


def standard_gravity_latitude(fdm: Any, altitude_ft: float) -> float:
    """The latitude, deg, where JSBSim's effective gravity at ``altitude_ft`` is ``G_FT_S2``.

    JSBSim's Earth is WGS84 with its J2 gravity and rotation: at the equator and 10,000 ft its
    effective gravity is about 32.06 ft/s^2, 0.4 % below the model's standard 32.174 ft/s^2,
    enough to move the spiral-mode end of ``r/delta_r`` by about 1 deg. Bisection in latitude.
    """
    fdm["ic/h-sl-ft"] = altitude_ft
    low, high = 0.0, 90.0
    for _ in range(40):
        fdm["ic/lat-geod-deg"] = 0.5 * (low + high)
        fdm.run_ic()
        if _effective_gravity(fdm) < G_FT_S2:
            low = 0.5 * (low + high)
        else:
            high = 0.5 * (low + high)
    if not 0.0 < low < 90.0:
        raise JSBSimTrimError(f"JSBSim's gravity at {altitude_ft=} ft is never {G_FT_S2} ft/s^2")
    return 0.5 * (low + high)


def _trim(
    fdm: Any,
    airspeed_fps: float,
    altitude_ft: float,
    latitude_deg: float,
    configuration: Configuration,
) -> _Trim:
    """Trim straight and level, flaps and gear as ``configuration`` sets them: wings level with
    the lateral controls centred (JSBSim's longitudinal trim) when that leaves no lateral
    acceleration; else (an asymmetric aircraft: a propeller's torque and slipstream) JSBSim's
    full trim, whose aileron, rudder and bank balance it, within :data:`MAX_TRIM_BANK_RAD` of
    wings level."""
    for prop, value in {
        "ic/lat-geod-deg": latitude_deg,
        "ic/long-gc-deg": 0.0,
        "ic/h-sl-ft": altitude_ft,
        "ic/vt-fps": airspeed_fps,
        "ic/gamma-deg": 0.0,
        "ic/beta-rad": 0.0,
        "ic/phi-rad": 0.0,
        "ic/psi-true-rad": 0.0,
        "ic/p-rad_sec": 0.0,
        "ic/q-rad_sec": 0.0,
        "ic/r-rad_sec": 0.0,
        "fcs/flap-cmd-norm": configuration.flaps_norm,
        "gear/gear-cmd-norm": 1.0 if configuration.gear_down else 0.0,
        AILERON_COMMAND: 0.0,
        RUDDER_COMMAND: 0.0,
    }.items():
        fdm[prop] = value
    fdm["propulsion/set-running"] = -1
    fdm.run_ic()
    condition = f"{airspeed_fps=} ft/s, {altitude_ft=} ft, {configuration.words}"
    _do_trim(fdm, 0, condition)  # tLongitudinal: alpha, throttle and pitch; beta, phi, p, r 0
    full = _lateral_residual(fdm, airspeed_fps) > TRIM_RESIDUAL_LIMIT
    if full:
        _do_trim(fdm, 1, condition)  # tFull: also aileron (p'), rudder (r'), bank (v')
    residual = _lateral_residual(fdm, airspeed_fps)
    if residual > TRIM_RESIDUAL_LIMIT:
        raise JSBSimTrimError(
            f"JSBSim's full trim leaves a lateral acceleration of {residual:.3g} (limit "
            f"{TRIM_RESIDUAL_LIMIT}) at {condition}"
        )
    trim = _Trim(
        V=fdm["velocities/vt-fps"],
        altitude_ft=altitude_ft,
        latitude_deg=latitude_deg,
        gravity=_effective_gravity(fdm),
        alpha0=fdm["aero/alpha-rad"],
        theta0=fdm["attitude/theta-rad"],
        rho=fdm["atmosphere/rho-slugs_ft3"],
        qbar=fdm["aero/qbar-psf"],
        aileron_command=fdm[AILERON_COMMAND],
        rudder_command=fdm[RUDDER_COMMAND],
        phi0=fdm["attitude/phi-rad"] if full else 0.0,
        beta0=fdm["aero/beta-rad"] if full else 0.0,
        full=full,
    )
    if max(abs(trim.phi0), abs(trim.beta0)) > MAX_TRIM_BANK_RAD:
        raise JSBSimTrimError(
            f"the full trim at {condition} banks {math.degrees(trim.phi0):.2f} deg with "
            f"{math.degrees(trim.beta0):.2f} deg of sideslip, beyond "
            f"{math.degrees(MAX_TRIM_BANK_RAD):g} deg: the wings-level lateral model does not "
            "describe it"
        )
    # The trim leaves the FDM at the trimmed state but JSBSim's IC at the requested one; put the
    # trimmed attitude into the IC so that every evaluation below starts from the trim.
    fdm["ic/alpha-rad"] = trim.alpha0
    fdm["ic/beta-rad"] = trim.beta0
    fdm["ic/phi-rad"] = trim.phi0
    fdm["ic/gamma-rad"] = 0.0
    _evaluate(fdm, {})
    if (
        abs(fdm["aero/alpha-rad"] - trim.alpha0) > 1e-9
        or abs(fdm["attitude/phi-rad"] - trim.phi0) > 1e-9
    ):
        raise JSBSimTrimError("JSBSim did not restart from its own trimmed attitude")
    return trim


def _do_trim(fdm: Any, mode: int, condition: str) -> None:
    try:
        fdm.do_trim(mode)
    except Exception as err:  # JSBSim raises its own TrimFailureError, or a RuntimeError
        raise JSBSimTrimError(f"JSBSim cannot trim in level flight at {condition}: {err}") from err


def _lateral_residual(fdm: Any, airspeed_fps: float) -> float:
    """The largest lateral acceleration at the trim: ``|p'|``, ``|r'|`` (rad/s^2) and ``|v'|``
    (ft/s^2) beyond the Coriolis acceleration ``2 Omega x V``, whose lateral part (up to
    ``2 Omega V``, 0.04 ft/s^2 at 300 ft/s) a level trim leaves: constant, not part of the
    Jacobian."""
    return float(
        max(
            abs(fdm["accelerations/vdot-ft_sec2"]) - 2.0 * EARTH_RATE_RAD_S * airspeed_fps,
            abs(fdm["accelerations/pdot-rad_sec2"]),
            abs(fdm["accelerations/rdot-rad_sec2"]),
        )
    )


def _evaluate(fdm: Any, settings: dict[str, float]) -> tuple[float, float, float]:
    """Body-axis aerodynamic side force (lbf) and rolling, yawing moments about the CG (lbf ft).

    ``settings`` are IC or FCS properties to set first; JSBSim is then run once without
    integrating, from its IC, and the outputs read.
    """
    for prop, value in settings.items():
        fdm[prop] = value
    fdm.run_ic()
    return (
        fdm["forces/fby-aero-lbs"],
        fdm["moments/l-aero-lbsft"],
        fdm["moments/n-aero-lbsft"],
    )


def _central(fdm: Any, prop: str, value: float, step: float) -> tuple[float, float, float]:
    """Central differences of ``_evaluate`` with respect to one property, per unit of it."""
    plus = _evaluate(fdm, {prop: value + step})
    minus = _evaluate(fdm, {prop: value - step})
    _evaluate(fdm, {prop: value})
    return tuple((a - b) / (2.0 * step) for a, b in zip(plus, minus, strict=True))  # type: ignore[return-value]


def _surface(
    fdm: Any, command: str, position: str, value: float
) -> tuple[float, tuple[float, float, float]]:
    """Gain rad/norm of a surface's position to its command, and the force derivatives per rad."""
    try:
        fdm[position]
    except Exception as err:
        raise JSBSimModelError(f"the aircraft has no property {position!r}") from err
    positions = []
    for sign in (1.0, -1.0):
        fdm[command] = value + sign * COMMAND_STEP
        fdm.run_ic()
        positions.append(fdm[position])
    fdm[command] = value
    per_command = _central(fdm, command, value, COMMAND_STEP)
    gain = (positions[0] - positions[1]) / (2.0 * COMMAND_STEP)
    if gain == 0.0:
        raise JSBSimModelError(f"{position!r} does not move with {command!r} at the trim")
    return gain, tuple(d / gain for d in per_command)


def _derivatives(
    fdm: Any, trim: _Trim, S: float, b: float
) -> tuple[dict[str, float], dict[str, float]]:
    """Whole-airframe non-dimensional derivatives, and the command-to-surface gains."""
    force, moment = trim.qbar * S, trim.qbar * S * b
    rate = 2.0 * trim.V / b  # d/d(p b/2V) = (2V/b) d/dp

    def coefficients(d: tuple[float, float, float], scale: float = 1.0) -> tuple[float, ...]:
        return d[0] * scale / force, d[1] * scale / moment, d[2] * scale / moment

    out: dict[str, float] = {}
    wrt = {
        "beta": coefficients(_central(fdm, "ic/beta-rad", trim.beta0, STATE_STEPS["beta"])),
        "p": coefficients(_central(fdm, "ic/p-rad_sec", 0.0, STATE_STEPS["p"]), rate),
        "r": coefficients(_central(fdm, "ic/r-rad_sec", 0.0, STATE_STEPS["r"]), rate),
    }
    gain_a, per_a = _surface(fdm, AILERON_COMMAND, AILERON_POSITION, trim.aileron_command)
    gain_r, per_r = _surface(fdm, RUDDER_COMMAND, RUDDER_POSITION, trim.rudder_command)
    wrt["da"], wrt["dr"] = coefficients(per_a), coefficients(per_r)
    for suffix, (cy, cl, cn) in wrt.items():
        out[f"Cy_{suffix}"], out[f"Cl_{suffix}"], out[f"Cn_{suffix}"] = cy, cl, cn
    return out, {"delta_a": gain_a, "delta_r": gain_r}


def _full_trim_text(trim: _Trim, gains: dict[str, float]) -> str:
    """The description's account of a full trim (empty for a level one)."""
    if not trim.full:
        return ""
    aileron = math.degrees(trim.aileron_command * gains["delta_a"])
    rudder = math.degrees(trim.rudder_command * gains["delta_r"])
    return (
        ", by JSBSim's full trim: the level trim left a rolling or yawing acceleration (an "
        f"asymmetry such as a propeller's torque), balanced by {aileron:.3g} deg of aileron, "
        f"{rudder:.3g} deg of rudder and {math.degrees(trim.phi0):.3g} deg of bank "
        f"({math.degrees(trim.beta0):.3g} deg of sideslip); the lateral model neglects that "
        "bank, and the coupling of the lateral and longitudinal motions such an asymmetry brings"
    )


FIN_FIELDS = ("tail_area", "lv", "Zv", "tail_chord", "Cy_beta_v", "dsigma_dbeta", "wing_chord")
"""The whole-airframe form's optional description of the vertical fin (docs/model.md)."""

FIN_SOURCES = {
    "tail_area": ("metrics/Sv-sqft", "<vtailarea>"),
    "lv": ("metrics/lv-ft", "<vtailarm>"),
    "wing_chord": ("metrics/cbarw-ft", "<chord>"),
}
"""Where a JSBSim file gives a fin field: the loaded FDM's property and the ``<metrics>``
element it is read from (``FGAircraft::Load``; an element left out reads 0)."""

NOT_IN_JSBSIM = {
    "Zv": "the fin's height above the CG",
    "tail_chord": "its chord",
    "Cy_beta_v": "its own side-force slope (the file's aerodynamics are the whole airframe's)",
    "dsigma_dbeta": "the sidewash gradient (the service then takes 0)",
}
"""The fin fields a JSBSim file never gives, each with what it lacks."""

VTAILARM_REFERENCE = (
    "JSBSim stores <vtailarm> as a bare length (FGAircraft.cpp: metrics/lv-ft, and only the "
    "tail-volume ratios lv-norm = lv / cbar and vbarv-norm = lv Sv / (b S) are made from it; "
    "no force is applied there) and defines no reference point for it; its generator "
    "aeromatic++ (Aircraft.cpp) estimates it as the distance from the CG to the vertical "
    "tail's aerodynamic centre, which is how it is taken here (lv)"
)


def fin_geometry(fdm: Any) -> dict[str, Any]:
    """What a loaded aircraft's ``<metrics>`` give of the fin: ``found`` (field -> value, ft^2
    or ft; a zero in the file is not a value), ``missing`` (the fin fields not found, in
    :data:`FIN_FIELDS` order) and ``explanation`` (one sentence: where the values came from
    and why the others are missing)."""
    found: dict[str, float] = {}
    zero: list[str] = []
    for name, (prop, _) in FIN_SOURCES.items():
        value = float(fdm[prop])
        if math.isfinite(value) and value > 0.0:
            found[name] = value
        else:
            zero.append(name)
    missing = [name for name in FIN_FIELDS if name not in found]
    given = ", ".join(
        f"{name} = {found[name]:g} from {FIN_SOURCES[name][1]} ({FIN_SOURCES[name][0]})"
        for name in found
    )
    absent = "; ".join(
        [f"{FIN_SOURCES[n][1]} is 0 or absent (no {n})" for n in zero]
        + ["JSBSim's file format has no " + ", ".join(
            f"{text} ({name})" for name, text in NOT_IN_JSBSIM.items())]
    )  # fmt: skip
    arm = f"; {VTAILARM_REFERENCE}" if "lv" in found else ""
    explanation = (
        f"Fin from the file's <metrics>: {given or 'nothing'}{arm}; missing "
        f"{', '.join(missing)}: {absent}."
    )
    return {"found": found, "missing": missing, "explanation": explanation}


def aircraft_fields(imported: dict[str, Any]) -> dict[str, Any]:
    """The :class:`~app.schemas.aircraft.AircraftSpec` fields of an import's answer: the
    aircraft's, with the fin's values the file gives (``fin["found"]``)."""
    fields = {k: v for k, v in imported.items() if k not in ("description", "loading", "fin")}
    return {**fields, **imported["fin"]["found"]}


def _file_revision(xml: Path) -> str:
    import xml.etree.ElementTree as ET

    header = ET.parse(xml).getroot().find("fileheader")
    version = (
        header.findtext("version", "").strip().strip("$").strip() if header is not None else ""
    )
    return version.replace("Revision:", "revision").strip() or "no revision"


def import_jsbsim_aircraft(
    aircraft: str | os.PathLike[str],
    *,
    airspeed_fps: float,
    altitude_ft: float,
    latitude_deg: float | None = None,
    root_dir: str | None = None,
    configuration: Configuration = CLEAN,
) -> dict[str, Any]:
    """Trim a JSBSim aircraft in straight level flight and return its lateral aircraft fields.

    Parameters
    ----------
    aircraft : str or path-like
        The name of an aircraft that ships with the ``jsbsim`` package (``"t6texan2"``, ``"T37"``,
        the folder names under ``jsbsim.get_default_root_dir()/aircraft``), or the path of an
        aircraft folder ``<name>/`` holding ``<name>.xml``; engines and systems are then looked
        for in that folder and in the package's ``engine/`` and ``systems/``.
    airspeed_fps : float
        Trim true airspeed, ft/s.
    altitude_ft : float
        Trim altitude above sea level, ft (standard atmosphere, no wind).
    latitude_deg : float, optional
        Geodetic latitude of the trim, deg. By default the latitude where JSBSim's gravity less
        the centrifugal term equals the model's ``g = 32.174`` ft/s^2 at that altitude (see
        :func:`standard_gravity_latitude`), so that JSBSim and the model share one gravity.
    root_dir : str, optional
        A JSBSim root folder (with ``aircraft/``, ``engine/``, ``systems/``); the package's own
        when ``None``.
    configuration : Configuration, optional
        Flaps (``fcs/flap-cmd-norm``, 0 up by default, to 1 fully down), landing gear
        (``gear/gear-cmd-norm``, up by default), fuel (a fraction of each tank's capacity) and
        payload (lbs by point-mass name); fuel and payload not given stay as the file loads
        them (:mod:`app.importers.configuration`).

    Returns
    -------
    dict
        ``mass`` (slug), ``Ix``, ``Iz``, ``Ixz`` (slug ft^2, ``Ixz = +∫ x z dm`` in body axes),
        ``span`` (``b``, ft), ``wing_area`` (``S``, ft^2), ``V`` (ft/s), ``rho`` (slug/ft^3),
        ``alpha0``, ``theta0`` (rad), the 15 whole-airframe derivatives ``Cy_beta`` ... ``Cn_dr``
        (body axes, about the CG, per rad, rates by ``b/2V``), ``description`` (the JSBSim
        version, the aircraft file and its revision, the trim, the weight and CG, the
        command-to-surface gains, where the fin's values came from), ``loading`` (the weight
        and balance JSBSim computed: :func:`~app.importers.configuration.loading`) and ``fin``
        (:func:`fin_geometry`: the fin fields the file gives, those it does not, and why).
        :func:`aircraft_fields` drops the last three.

    Raises
    ------
    JSBSimNotInstalledError
        The optional extra ``jsbsim`` is not installed.
    JSBSimModelError
        The aircraft cannot be loaded, or lacks ``fcs/left-aileron-pos-rad`` or
        ``fcs/rudder-pos-rad``.
    JSBSimTrimError
        JSBSim cannot trim it level at that airspeed and altitude, or only with more than
        :data:`MAX_TRIM_BANK_RAD` of bank or sideslip.
    JSBSimLoadingError
        The fuel or payload does not fit the aircraft (no tanks; no point mass of that name).

    Notes
    -----
    Each derivative is a central difference of JSBSim's ``forces/fby-aero-lbs``,
    ``moments/l-aero-lbsft`` and ``moments/n-aero-lbsft`` (body axes, about the CG: JSBSim rotates
    wind- or stability-axis tables to body axes and transfers the moments from its aerodynamic
    reference point) at the trim, the state or surface moved by a small step and JSBSim run once
    without integrating. The body-axis side force therefore carries the ``-CD`` projection of
    wind-axis tables in ``Cy_beta``. Surface derivatives are per rad of the surface position; the
    flight-control system is only used to move the surface, so it must be a static map from
    command to surface (no filter or feedback of the aircraft's motion) for the result to
    describe the aircraft alone.

    Examples
    --------
    >>> fields = import_jsbsim_aircraft("T37", airspeed_fps=400.0, altitude_ft=10000.0)
    ... # doctest: +SKIP
    >>> round(fields["alpha0"], 3)  # doctest: +SKIP
    0.021
    """
    if not (math.isfinite(airspeed_fps) and airspeed_fps > 0.0):
        raise ValueError(f"{airspeed_fps=} must be a positive true airspeed in ft/s")
    if not math.isfinite(altitude_ft):
        raise ValueError(f"{altitude_ft=} must be a finite altitude in ft")
    if not 0.0 <= configuration.flaps_norm <= 1.0:
        raise ValueError(f"{configuration.flaps_norm=} must be a normalised flap command in [0, 1]")
    jsbsim = _load_jsbsim()
    with tempfile.TemporaryDirectory(prefix="jsbsim-output-") as scratch:
        try:
            return _fields(*_open(jsbsim, aircraft, root_dir, scratch), airspeed_fps, altitude_ft,
                           latitude_deg, configuration)  # fmt: skip
        except jsbsim.BaseError as err:  # a file JSBSim loads but cannot run (a missing property)
            raise JSBSimModelError(f"JSBSim cannot run {str(aircraft)!r}: {err}") from err


def _fields(
    fdm: Any,
    xml: Path,
    airspeed_fps: float,
    altitude_ft: float,
    latitude_deg: float | None,
    configuration: Configuration,
) -> dict[str, Any]:
    """The trim of a loaded aircraft and its lateral fields (:func:`import_jsbsim_aircraft`)."""
    if latitude_deg is None:
        latitude_deg = standard_gravity_latitude(fdm, altitude_ft)
    load(fdm, xml, configuration)
    trim = _trim(fdm, airspeed_fps, altitude_ft, latitude_deg, configuration)
    weight_and_balance = loading(fdm, xml)
    S, b = fdm["metrics/Sw-sqft"], fdm["metrics/bw-ft"]
    derivatives, gains = _derivatives(fdm, trim, S, b)
    fin = fin_geometry(fdm)
    description = (
        f"JSBSim {fdm.get_version().split()[0]} aircraft {xml.parent.name}/{xml.name} "
        f"({_file_revision(xml)}), trimmed straight and level at {trim.V:g} ft/s true airspeed, "
        f"{trim.altitude_ft:g} ft, {configuration.words}, {loading_words(weight_and_balance)}, "
        f"latitude {trim.latitude_deg:.2f} deg "
        f"(effective gravity {trim.gravity:.3f} ft/s^2){_full_trim_text(trim, gains)}; "
        "derivatives by central "
        "differences of JSBSim's body-axis aerodynamic forces and moments about the CG; "
        f"delta_a = {AILERON_POSITION} ({gains['delta_a']:.4g} rad per unit {AILERON_COMMAND}), "
        f"delta_r = {RUDDER_POSITION} ({gains['delta_r']:.4g} rad per unit {RUDDER_COMMAND})."
    )
    return {
        "mass": fdm["inertia/mass-slugs"],
        "Ix": fdm["inertia/ixx-slugs_ft2"],
        "Iz": fdm["inertia/izz-slugs_ft2"],
        "Ixz": 0.0 - fdm["inertia/ixz-slugs_ft2"],  # tensor element -∫xz dm -> product +∫xz dm
        "span": b,
        "wing_area": S,
        "V": trim.V,
        "rho": trim.rho,
        "alpha0": trim.alpha0,
        "theta0": trim.theta0,
        **derivatives,
        "description": f"{description} {fin['explanation']}",
        "loading": weight_and_balance,
        "fin": fin,
    }

"""JSBSim's own linearisation of a level trim, reduced to the lateral block: a test reference.

Independent of ``app.importers.jsbsim``: its own trim, JSBSim's ``FGLinearization`` (a numerical
Jacobian of JSBSim's full nonlinear 6-DOF equations of motion, states ``Vt, Alpha, Theta, Q,
Beta, Phi, P, Psi, R, Latitude, Longitude, Alt`` in ft/s, rad, rad/s, ft; inputs the normalised
commands ``ThtlCmd, DaCmd, DeCmd, DrCmd``), and a comparison of frequency responses that any
model can use: :func:`frequency_response` and :func:`compare_bode`.

What is taken from where
------------------------
- ``A`` (4x4, states ``beta, p, r, phi``) and ``B`` (4x2): rows and columns ``Beta, P, R, Phi``
  and ``DaCmd, DrCmd`` of JSBSim's linearisation. JSBSim's ``Beta`` is
  ``atan2(v, sqrt(u^2 + w^2))`` and ``P, R`` are body rates, so no change of state is needed; the
  input columns are divided by the FCS gains ``d(surface rad)/d(command)``, measured at the trim,
  to be per rad of ``fcs/left-aileron-pos-rad`` and ``fcs/rudder-pos-rad``.
- ``C`` (5x4) and ``D`` (5x2): ``beta, p, r, phi`` are states (identity rows). JSBSim's
  linearisation has no lateral-acceleration output, so the ``ay`` row is the central difference,
  at the same trim, of JSBSim's total body-axis force ``forces/fby-total-lbs`` (aerodynamic,
  propulsive, ground, external) over ``inertia/mass-slugs``: the specific force at the CG,
  without gravity. Each state is set in JSBSim's IC as ``FGLinearization`` sets it.
- The lateral block stands for the whole only if the longitudinal-lateral coupling is negligible
  at the symmetric trim: :func:`lateral_coupling` measures it by comparing the lateral block
  with JSBSim's whole 12-state linearisation.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

OUTPUTS = ("beta", "p", "r", "phi", "ay")
INPUTS = ("delta_a", "delta_r")
PAIRS = tuple(f"{o}/{i}" for o in OUTPUTS for i in INPUTS)

JSBSIM_STATES = ("Beta", "P", "R", "Phi")
JSBSIM_INPUTS = ("DaCmd", "DrCmd")
COMMANDS = (
    ("fcs/aileron-cmd-norm", "fcs/left-aileron-pos-rad"),
    ("fcs/rudder-cmd-norm", "fcs/rudder-pos-rad"),
)
IC_STATES = ("ic/beta-rad", "ic/p-rad_sec", "ic/r-rad_sec", "ic/phi-rad")
STEP = 1e-4  # rad, rad/s, and normalised command: central-difference half-step of the ay row
# Where JSBSim writes the <output> files some aircraft declare (B17, for one): never the test's cwd.
_SCRATCH = tempfile.TemporaryDirectory(prefix="jsbsim-test-output-")


def open_aircraft(aircraft: str):
    """A quiet ``FGFDMExec`` with ``aircraft`` loaded: a name shipped with ``jsbsim``, or the
    path of an aircraft folder ``<name>/<name>.xml`` (engines and systems then looked for in
    it and in the package's ``engine/``, ``systems/``; e.g. a test's altered copy).

    Its declared output files go to a scratch folder, not the working directory.
    """
    import jsbsim

    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_output_path(_SCRATCH.name)
    folder = Path(aircraft)
    if folder.is_absolute() and (folder / f"{folder.name}.xml").is_file():
        root = Path(fdm.get_root_dir())
        loaded = fdm.load_model_with_paths(
            folder.name, str(folder.parent), str(root / "engine"), str(root / "systems")
        )
    else:
        loaded = fdm.load_model(aircraft)
    if not loaded:
        raise ValueError(f"JSBSim cannot load {aircraft!r}")
    return fdm


@dataclass(frozen=True)
class LateralReference:
    """JSBSim's linear lateral model at one trim, inputs in rad of surface deflection.

    ``A, B, C, D`` are the lateral block (states ``beta, p, r, phi``; inputs ``delta_a,
    delta_r``, rad; outputs ``beta, p, r, phi, ay``, ay in ft/s^2). ``A_full, B_full`` are
    JSBSim's whole linearisation (B in rad of surface, columns ``delta_a, delta_r``), with
    ``lateral_index`` the positions of ``Beta, P, R, Phi`` in its states.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    A_full: np.ndarray
    B_full: np.ndarray
    lateral_index: tuple[int, ...]
    state_names: tuple[str, ...]
    gains: tuple[float, float]  # rad of surface per unit normalised command
    alpha0: float  # rad
    theta0: float  # rad
    V: float  # ft/s


def _trim(fdm, airspeed_fps: float, altitude_ft: float, latitude_deg: float) -> None:
    fdm["ic/lat-geod-deg"] = latitude_deg
    fdm["ic/long-gc-deg"] = 0.0
    fdm["ic/h-sl-ft"] = altitude_ft
    fdm["ic/vt-fps"] = airspeed_fps
    fdm["ic/gamma-deg"] = 0.0
    fdm["fcs/flap-cmd-norm"] = 0.0
    fdm["gear/gear-cmd-norm"] = 0.0
    fdm["propulsion/set-running"] = -1
    fdm.run_ic()
    fdm.do_trim(0)  # JSBSim's tLongitudinal: wings level, beta = p = r = 0
    if max(abs(fdm["accelerations/pdot-rad_sec2"]), abs(fdm["accelerations/rdot-rad_sec2"])) > 1e-6:
        fdm.do_trim(1)  # an asymmetric aircraft (a propeller): tFull, as the importer does


def _specific_force_y(fdm, settings: dict[str, float]) -> float:
    """``forces/fby-total-lbs / mass``, ft/s^2, after setting properties and one run from the IC."""
    psi = fdm["ic/psi-true-rad"]
    for prop, value in settings.items():
        fdm[prop] = value
    fdm["ic/psi-true-rad"] = psi  # setting beta turns the body; FGLinearization restores psi too
    fdm.run_ic()
    return fdm["forces/fby-total-lbs"] / fdm["inertia/mass-slugs"]


def _ay_rows(fdm, gains: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """``d ay / d[beta, p, r, phi]`` and ``d ay / d[delta_a, delta_r]`` by central differences."""
    base = {prop: fdm[prop] for prop in IC_STATES + tuple(c for c, _ in COMMANDS)}
    c_row, d_row = np.zeros(4), np.zeros(2)
    for j, prop in enumerate(IC_STATES):
        plus = _specific_force_y(fdm, {prop: base[prop] + STEP})
        minus = _specific_force_y(fdm, {prop: base[prop] - STEP})
        _specific_force_y(fdm, base)
        c_row[j] = (plus - minus) / (2 * STEP)
    for k, (command, _) in enumerate(COMMANDS):
        plus = _specific_force_y(fdm, {command: base[command] + STEP})
        minus = _specific_force_y(fdm, {command: base[command] - STEP})
        _specific_force_y(fdm, base)
        d_row[k] = (plus - minus) / (2 * STEP) / gains[k]
    return c_row, d_row


def _gains(fdm) -> tuple[float, float]:
    """Surface rad per unit normalised command, by central differences through the FCS."""
    gains = []
    for command, position in COMMANDS:
        value = fdm[command]
        fdm[command] = value + STEP
        fdm.run_ic()
        plus = fdm[position]
        fdm[command] = value - STEP
        fdm.run_ic()
        minus = fdm[position]
        fdm[command] = value
        fdm.run_ic()
        gains.append((plus - minus) / (2 * STEP))
    return gains[0], gains[1]


@lru_cache(maxsize=16)
def jsbsim_lateral_reference(
    aircraft: str, *, airspeed_fps: float, altitude_ft: float, latitude_deg: float
) -> LateralReference:
    """Trim ``aircraft`` level at ``airspeed_fps`` (TAS, ft/s), ``altitude_ft`` and
    ``latitude_deg`` (geodetic); linearise.

    Returns the lateral block of JSBSim's own linearisation (see the module docstring).
    """
    import jsbsim

    fdm = open_aircraft(aircraft)
    _trim(fdm, airspeed_fps, altitude_ft, latitude_deg)
    alpha0, theta0, V = fdm["aero/alpha-rad"], fdm["attitude/theta-rad"], fdm["velocities/vt-fps"]
    linearisation = jsbsim.FGLinearization(fdm)
    A_full, B_norm, _, _ = (np.asarray(m, dtype=float) for m in linearisation.state_space)
    states, inputs = tuple(linearisation.x_names), tuple(linearisation.u_names)
    lat = tuple(states.index(s) for s in JSBSIM_STATES)
    ctl = [inputs.index(u) for u in JSBSIM_INPUTS]
    # After FGLinearization, JSBSim's IC holds the trimmed state it linearised about.
    if abs(fdm["ic/alpha-rad"] - alpha0) > 1e-9:
        raise RuntimeError("JSBSim's IC is not at the trim after its linearisation")
    gains = _gains(fdm)
    B_full = B_norm[:, ctl] / np.asarray(gains)
    A = A_full[np.ix_(lat, lat)]
    B = B_full[lat, :]
    c_ay, d_ay = _ay_rows(fdm, gains)
    C = np.vstack([np.eye(4), c_ay])
    D = np.vstack([np.zeros((4, 2)), d_ay])
    return LateralReference(
        A, B, C, D, A_full, B_full, lat, states, gains, float(alpha0), float(theta0), float(V)
    )


def frequency_response(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, omega: np.ndarray
) -> np.ndarray:
    """``H(j omega) = C (j omega I - A)^-1 B + D``, shape ``(outputs, inputs, len(omega))``."""
    n = A.shape[0]
    sI_A = 1j * np.asarray(omega)[:, None, None] * np.eye(n) - A
    H = C @ np.linalg.solve(sI_A, np.broadcast_to(B, (len(omega), *B.shape))) + D
    return np.moveaxis(H, 0, -1)


def compare_bode(H_model: np.ndarray, H_ref: np.ndarray) -> dict[str, tuple[float, float]]:
    """Largest magnitude (dB) and wrapped phase (deg) differences per ``output/input`` pair.

    Both arrays are ``(5 outputs, 2 inputs, n omega)`` in :data:`OUTPUTS` x :data:`INPUTS`
    order (a ``(4, 2, n)`` pair of arrays is compared on its first four outputs).
    """
    ratio = H_model / H_ref
    db = np.abs(20.0 * np.log10(np.abs(ratio))).max(axis=-1)
    deg = np.abs(np.degrees(np.angle(ratio))).max(axis=-1)  # angle of the ratio: wrapped
    return {
        f"{OUTPUTS[i]}/{INPUTS[k]}": (float(db[i, k]), float(deg[i, k]))
        for i in range(H_ref.shape[0])
        for k in range(H_ref.shape[1])
    }


def lateral_coupling(reference: LateralReference, omega: np.ndarray) -> dict[str, tuple]:
    """How far JSBSim's whole linearisation is from its lateral block (beta, p, r, phi outputs)."""
    C_full = np.zeros((4, reference.A_full.shape[0]))
    C_full[range(4), reference.lateral_index] = 1.0
    H_full = frequency_response(reference.A_full, reference.B_full, C_full, 0.0, omega)
    H_block = frequency_response(reference.A, reference.B, np.eye(4), 0.0, omega)
    return compare_bode(H_block, H_full)

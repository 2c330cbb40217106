"""The JSBSim importer against JSBSim's own linearisation, an independent reference (issue 9).

For two shipped aircraft with a plain, static flight-control system (``t6texan2``: single engine
with a direct thruster, no propeller model, ``Ixz != 0``; ``T37``: twin jet, CG 8.8 in below its
aerodynamic reference point, ``Ixz = 0``), at a cruise trim and a slow trim with ``alpha0 > 2``
deg each, and two propeller aircraft whose torque needs JSBSim's full trim (``J3Cub``,
``pa28``): the aircraft fields come from :func:`app.importers.jsbsim.import_jsbsim_aircraft`
(finite differences of JSBSim's aerodynamic forces and moments), the model is the service's own
(``AircraftSpec`` in the whole-airframe form, then ``LateralModel``), and the reference
JSBSim's ``FGLinearization`` (``tests/importers/jsbsim_reference.py``). All 10 ``output/input``
pairs over 0.1-20 rad/s must agree within 0.1 dB and 0.5 deg (off notches 40 dB deep; there
within 1.45 % of the peak), and fail to when the trim kinematics or ``Ixz`` are dropped.
"""

import contextlib
import functools
import math
import socket
from pathlib import Path

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

from app.importers.jsbsim import (  # noqa: E402
    MAX_TRIM_BANK_RAD,
    JSBSimModelError,
    JSBSimTrimError,
    aircraft_fields,
    import_jsbsim_aircraft,
    standard_gravity_latitude,
    without_sockets,
)
from app.physics.model import LateralModel  # noqa: E402
from app.schemas.aircraft import AircraftSpec  # noqa: E402
from tests.importers.jsbsim_reference import (  # noqa: E402
    PAIRS,
    compare_bode,
    frequency_response,
    jsbsim_lateral_reference,
    lateral_coupling,
    open_aircraft,
)

G_FT_S2 = 32.174
OMEGA = np.logspace(-1.0, math.log10(20.0), 200)  # rad/s
DB_LIMIT, DEG_LIMIT = 0.1, 0.5
RELATIVE_LIMIT = abs(10.0 ** (DB_LIMIT / 20.0) * np.exp(1j * np.radians(DEG_LIMIT)) - 1.0)
"""Both limits as one complex difference relative to the response: 1.45 %."""
NOTCH_DB = 40.0
"""More than this below a pair's peak, its dB and deg differences measure JSBSim's own finite
differences more than the import: a difference of 1.6e-4 of the pa28's ``N_beta`` (JSBSim's
linearisation against the importer's) moves its ay/delta_r notch, 50 dB below the peak, by
0.18 dB. There the complex difference, relative to the peak, is held to RELATIVE_LIMIT."""

TRIMS = {  # aircraft, true airspeed ft/s, altitude ft
    "t6texan2-cruise": ("t6texan2", 300.0, 5000.0),
    "t6texan2-slow": ("t6texan2", 200.0, 5000.0),
    "T37-cruise": ("T37", 400.0, 10000.0),
    "T37-slow": ("T37", 230.0, 5000.0),
    "J3Cub-cruise": ("J3Cub", 100.0, 3000.0),  # propeller: the full trim
    "pa28-cruise": ("pa28", 140.0, 3000.0),
}
SLOW = ["t6texan2-slow", "T37-slow"]
FULL_TRIMS = ["J3Cub-cruise", "pa28-cruise"]  # a propeller's torque: JSBSim's full trim
WITH_IXZ = ["t6texan2-cruise", "t6texan2-slow"]  # the T37's file gives no product of inertia


def service_response(
    ac: dict, *, trim_kinematics: bool = True, product_of_inertia: bool = True
) -> np.ndarray:
    """The service's response (``(5, 2, n)``) of the imported aircraft, through the request
    schema (whole-airframe form) and the compute core. ``trim_kinematics=False`` sets
    ``alpha0 = theta0 = 0`` (the seed's kinematics); ``product_of_inertia=False`` ``Ixz = 0``."""
    fields = aircraft_fields(ac)
    if not trim_kinematics:
        fields.update(alpha0=0.0, theta0=0.0)
    if not product_of_inertia:
        fields["Ixz"] = 0.0
    aircraft = AircraftSpec(preset=None, tail="none", **fields).to_aircraft()
    return LateralModel(aircraft).frequency_response(OMEGA)


@pytest.fixture(scope="module", params=list(TRIMS))
def trim(request):
    return request.param


@functools.cache
def _latitude_deg(altitude_ft: float) -> float:
    """Where JSBSim's effective gravity is the model's 32.174 ft/s^2: a trim condition shared."""

    fdm = open_aircraft("T37")
    return standard_gravity_latitude(fdm, altitude_ft)


@functools.cache
def _imported(name: str) -> dict:
    aircraft, airspeed, altitude = TRIMS[name]
    return import_jsbsim_aircraft(
        aircraft, airspeed_fps=airspeed, altitude_ft=altitude, latitude_deg=_latitude_deg(altitude)
    )


def _reference(name: str):
    aircraft, airspeed, altitude = TRIMS[name]
    return jsbsim_lateral_reference(
        aircraft, airspeed_fps=airspeed, altitude_ft=altitude, latitude_deg=_latitude_deg(altitude)
    )


def _responses(name: str, **options: bool) -> tuple[np.ndarray, np.ndarray]:
    """The service's and JSBSim's responses, ``(5, 2, n)`` each."""
    reference = _reference(name)
    H_ref = frequency_response(reference.A, reference.B, reference.C, reference.D, OMEGA)
    return service_response(_imported(name), **options), H_ref


def _errors(name: str, **options: bool) -> dict[str, tuple[float, float]]:
    return compare_bode(*_responses(name, **options))


def _errors_off_notches(name: str) -> dict[str, tuple[float, float, float]]:
    """Per pair: the largest dB and deg differences where the reference is within
    :data:`NOTCH_DB` of its peak, and the largest complex difference relative to the peak."""
    H_model, H_ref = _responses(name)
    peak = np.abs(H_ref).max(axis=-1, keepdims=True)
    off_notch = np.abs(H_ref) >= peak * 10.0 ** (-NOTCH_DB / 20.0)
    ratio = np.where(off_notch, H_model / H_ref, 1.0)
    db = np.abs(20.0 * np.log10(np.abs(ratio))).max(axis=-1)
    deg = np.abs(np.degrees(np.angle(ratio))).max(axis=-1)
    relative = (np.abs(H_model - H_ref) / peak).max(axis=-1)
    return {
        f"{output}/{input_}": (float(db[i, k]), float(deg[i, k]), float(relative[i, k]))
        for i, output in enumerate(("beta", "p", "r", "phi", "ay"))
        for k, input_ in enumerate(("delta_a", "delta_r"))
    }


def _worst(errors: dict[str, tuple[float, float]]) -> tuple[float, float]:
    return max(e[0] for e in errors.values()), max(e[1] for e in errors.values())


def test_imported_model_matches_jsbsim_linearisation_on_all_pairs(trim):
    errors = _errors_off_notches(trim)
    assert set(errors) == set(PAIRS)
    failing = {
        p: e
        for p, e in errors.items()
        if e[0] > DB_LIMIT or e[1] > DEG_LIMIT or e[2] > RELATIVE_LIMIT
    }
    assert not failing, f"{trim}: {failing}"


@pytest.mark.parametrize("name", SLOW)
def test_dropping_trim_kinematics_breaks_the_agreement(name):
    assert math.degrees(_imported(name)["alpha0"]) > 2.0
    worst_db, worst_deg = _worst(_errors(name, trim_kinematics=False))
    assert worst_db > DB_LIMIT or worst_deg > DEG_LIMIT, (worst_db, worst_deg)


@pytest.mark.parametrize("name", WITH_IXZ)
def test_dropping_product_of_inertia_breaks_the_agreement(name):
    worst_db, worst_deg = _worst(_errors(name, product_of_inertia=False))
    assert worst_db > DB_LIMIT and worst_deg > DEG_LIMIT, (worst_db, worst_deg)


@pytest.mark.parametrize("name", [t for t in TRIMS if t not in FULL_TRIMS])
def test_lateral_block_stands_for_the_whole_linearisation(name):
    worst_db, worst_deg = _worst(lateral_coupling(_reference(name), OMEGA))
    assert worst_db < 1e-3 and worst_deg < 1e-2, (worst_db, worst_deg)


@pytest.mark.parametrize("name", FULL_TRIMS)
def test_a_propeller_couples_the_longitudinal_motion_into_the_lateral(name):
    """What the lateral model leaves out on a propeller aircraft: JSBSim's whole linearisation
    differs from its lateral block by tenths of a dB and 1-3 deg (the torque and slipstream
    change with airspeed and pitch), two to three orders beyond the symmetric aircraft's."""
    worst_db, worst_deg = _worst(lateral_coupling(_reference(name), OMEGA))
    assert 0.05 < worst_db < 1.0 and 0.5 < worst_deg < 5.0, (worst_db, worst_deg)
    assert "full trim" in _imported(name)["description"]


def test_imported_signs_and_mass_properties(trim):
    ac = _imported(trim)
    assert ac["Cl_da"] > 0.0  # positive aileron: right wing down, as the seed's Navion
    assert ac["Cn_dr"] < 0.0  # positive rudder: trailing edge left, nose left
    assert ac["Cy_beta"] < 0.0 and ac["Cn_beta"] > 0.0 and ac["Cl_beta"] < 0.0
    assert ac["Cl_p"] < 0.0 and ac["Cn_r"] < 0.0
    assert ac["alpha0"] == pytest.approx(_reference(trim).alpha0, abs=1e-9)
    # Level flight: theta0 = alpha0 wings level; tan(theta0) = tan(alpha0) cos(phi0) banked.
    assert ac["theta0"] == pytest.approx(ac["alpha0"], rel=1.0 - math.cos(MAX_TRIM_BANK_RAD))
    if trim not in FULL_TRIMS:
        assert ac["theta0"] == pytest.approx(ac["alpha0"], abs=1e-9)
    assert "JSBSim" in ac["description"] and TRIMS[trim][0] in ac["description"]


def test_default_latitude_gives_the_models_gravity():
    ac = import_jsbsim_aircraft("T37", airspeed_fps=400.0, altitude_ft=10000.0)
    assert f"latitude {_latitude_deg(10000.0):.2f} deg" in ac["description"]
    assert "effective gravity 32.174 ft/s^2" in ac["description"]


def test_import_rejects_a_nonpositive_airspeed():
    with pytest.raises(ValueError, match="airspeed_fps=-1.0 must be a positive"):
        import_jsbsim_aircraft("T37", airspeed_fps=-1.0, altitude_ft=5000.0)


def test_import_names_an_unknown_aircraft():
    with pytest.raises(JSBSimModelError, match="cannot load the aircraft 'no-such-aircraft'"):
        import_jsbsim_aircraft("no-such-aircraft", airspeed_fps=300.0, altitude_ft=5000.0)


def test_import_from_an_aircraft_folder_matches_the_name(tmp_path):
    import shutil

    import jsbsim

    source = Path(jsbsim.get_default_root_dir()) / "aircraft" / "T37"
    folder = shutil.copytree(source, tmp_path / "T37")
    by_folder = import_jsbsim_aircraft(folder, airspeed_fps=400.0, altitude_ft=10000.0)
    by_name = import_jsbsim_aircraft("T37", airspeed_fps=400.0, altitude_ft=10000.0)
    assert aircraft_fields(by_folder) == pytest.approx(aircraft_fields(by_name))


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")  # jsbsim returns np.matrix
def test_imported_product_of_inertia_is_minus_jsbsims_tensor_element():

    fdm = open_aircraft("t6texan2")
    fdm.run_ic()
    J = np.array(fdm.get_mass_balance().get_J()).reshape(
        3, 3
    )  # the inertia tensor, J[0, 2] = -∫xz dm
    assert J[0, 2] == pytest.approx(fdm["inertia/ixz-slugs_ft2"])
    assert _imported("t6texan2-cruise")["Ixz"] == pytest.approx(-J[0, 2])
    assert _imported("t6texan2-cruise")["Ixz"] > 0.0


def test_an_import_writes_nothing_into_the_working_directory(tmp_path, monkeypatch):
    """The shipped B17 declares an ``<output>`` file (``JSBoutB17.csv``): JSBSim writes it into
    the working directory at its first step unless told otherwise. An import, trimmed or not,
    leaves the server's working directory as it was."""
    monkeypatch.chdir(tmp_path)
    for airspeed_fps in (250.0, 330.0):
        with contextlib.suppress(JSBSimTrimError):  # trimmed or not: nothing written
            import_jsbsim_aircraft("B17", airspeed_fps=airspeed_fps, altitude_ft=5000.0)
    assert list(tmp_path.iterdir()) == []


def test_an_aircraft_jsbsim_loads_but_cannot_run_is_a_model_error_with_jsbsim_s_reason():
    """The shipped fokker50 reads ``/controls/engines/engine/throttle``, which nothing defines:
    JSBSim raises its own ``LogExceptionError`` at the first step. The import says so as a
    ``JSBSimModelError`` (a 422 through the API), not an unexplained failure."""
    with pytest.raises(JSBSimModelError, match="fokker50.*throttle does not exist"):
        import_jsbsim_aircraft("fokker50", airspeed_fps=400.0, altitude_ft=15000.0)


def test_an_import_opens_no_socket_the_aircraft_declares(capfd):
    """The shipped 737 declares ``<input port="5137"/>``: JSBSim would listen there for ``set``
    commands to the aircraft's properties while it is imported. With the port taken, JSBSim
    says "Could not bind"; loaded from the importer's copy without its sockets, it tries
    nothing. The flight-control system's own ``<input>`` and ``<output>`` elements stay."""
    original = (Path(jsbsim.get_default_root_dir()) / "aircraft/737/737.xml").read_bytes()
    cleaned = without_sockets(original)
    assert b'port="5137"' in original and b'port="5137"' not in cleaned
    assert cleaned.count(b"<output>") == original.count(b"<output>") > 10
    assert cleaned.count(b"<input>") == original.count(b"<input>") > 10
    with socket.socket() as taken:
        taken.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        taken.bind(("", 5137))
        taken.listen()
        fields = import_jsbsim_aircraft("737", airspeed_fps=450.0, altitude_ft=15000.0)
    captured = capfd.readouterr()
    assert "bind" not in captured.out + captured.err
    assert fields["alpha0"] > 0.0


# --- The vertical fin -------------------------------------------------------------------------
# A JSBSim file's <metrics> may give the fin's area (<vtailarea>) and arm (<vtailarm>); many
# give the area and an arm of 0 (pa28, t6texan2, T37, f16, c172p); none give its height, chord
# or side-force slope. The import fills what is there, never a zero, and says what is missing.


def _metrics(aircraft: str) -> dict[str, float]:
    import xml.etree.ElementTree as ET

    xml = Path(jsbsim.get_default_root_dir()) / "aircraft" / aircraft / f"{aircraft}.xml"
    metrics = ET.parse(xml).getroot().find("metrics")
    return {e.tag: float(e.text) for e in metrics if e.tag in ("vtailarea", "vtailarm", "chord")}


def test_the_fin_of_an_aircraft_with_area_and_arm_is_filled_from_its_metrics():
    """The J3Cub's file gives <vtailarea> 10.2 ft^2 and <vtailarm> 13.4 ft (its FDM's
    metrics/Sv-sqft and metrics/lv-ft): both are found, with the wing chord; Zv, tail_chord,
    Cy_beta_v and dsigma_dbeta are missing, and the answer says where lv is measured from."""
    fin = _imported("J3Cub-cruise")["fin"]
    metrics = _metrics("J3Cub")
    assert fin["found"] == pytest.approx(
        {"tail_area": metrics["vtailarea"], "lv": metrics["vtailarm"], "wing_chord": 5.25}
    )
    assert fin["found"]["tail_area"] == pytest.approx(10.2)
    assert fin["found"]["lv"] == pytest.approx(13.4)
    assert fin["missing"] == ["Zv", "tail_chord", "Cy_beta_v", "dsigma_dbeta"]
    assert "<vtailarm>" in fin["explanation"] and "from the CG" in fin["explanation"]
    assert fin["explanation"] in _imported("J3Cub-cruise")["description"]


def test_an_arm_of_zero_is_missing_not_a_value():
    """The pa28's file gives <vtailarea> 11.4 ft^2 and <vtailarm> 0: the area is found, the
    arm is missing (a zero is not a length), and the explanation says the file's arm is 0."""
    ac = _imported("pa28-cruise")
    fin = ac["fin"]
    assert _metrics("pa28")["vtailarm"] == 0.0
    assert fin["found"] == pytest.approx({"tail_area": 11.4, "wing_chord": 5.25})
    assert "lv" not in fin["found"]
    assert fin["missing"] == ["lv", "Zv", "tail_chord", "Cy_beta_v", "dsigma_dbeta"]
    assert "<vtailarm> is 0 or absent (no lv)" in fin["explanation"]
    assert "lv" not in aircraft_fields(ac) and "fin" not in aircraft_fields(ac)
    assert aircraft_fields(ac)["tail_area"] == pytest.approx(11.4)


def test_the_fin_is_read_from_the_loaded_fdm_as_the_file_states_it():
    """metrics/Sv-sqft and metrics/lv-ft of a loaded FDM are the file's <vtailarea> and
    <vtailarm> (FGAircraft::Load; 0 when left out) for every aircraft the tests trim."""
    for aircraft in ("J3Cub", "pa28", "t6texan2", "T37"):
        fdm = open_aircraft(aircraft)
        metrics = _metrics(aircraft)
        assert fdm["metrics/Sv-sqft"] == pytest.approx(metrics["vtailarea"]), aircraft
        assert fdm["metrics/lv-ft"] == pytest.approx(metrics["vtailarm"]), aircraft
        assert fdm["metrics/cbarw-ft"] == pytest.approx(metrics["chord"]), aircraft

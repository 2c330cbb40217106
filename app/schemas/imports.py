"""The body and the answer of ``POST /v1/aircraft/jsbsim``: an aircraft of JSBSim's data set,
trimmed, as an :class:`~app.schemas.aircraft.AircraftSpec` in the whole-airframe form."""

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, StringConstraints

from app.schemas.aircraft import AircraftSpec, Real

MAX_AIRSPEED_FPS = 3000.0
"""Largest trim airspeed asked of JSBSim, ft/s (Mach 2.7 at sea level)."""

MAX_POINT_MASS_LBS = 1.0e6
"""Largest weight of one point mass, lbs (a loaded airliner's whole payload is ~1e5)."""

PointMassName = Annotated[str, StringConstraints(min_length=1, max_length=64)]


class JSBSimImportRequest(BaseModel):
    """A JSBSim aircraft and the straight, level trim to import it at."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"aircraft": "t6texan2", "airspeed_fps": 300.0, "altitude_ft": 5000.0},
                {
                    "aircraft": "t6texan2",
                    "airspeed_fps": 200.0,
                    "altitude_ft": 3000.0,
                    "flaps_norm": 1.0,
                    "gear_down": True,
                },
                {
                    "aircraft": "J3Cub",
                    "airspeed_fps": 110.0,
                    "altitude_ft": 2000.0,
                    "fuel_fraction": 0.5,
                    "payload_lbs": {"Pilot": 200.0},
                },
            ]
        },
    )

    aircraft: str = Field(
        pattern=r"^[A-Za-z0-9_-]{1,64}$",
        description="Name of an aircraft that ships with the jsbsim package (a folder of its "
        "aircraft/ directory, e.g. 't6texan2', 'T37'). Its flight-control system must map the "
        "commands to the surfaces statically (no yaw damper).",
    )
    airspeed_fps: Real = Field(gt=0, le=MAX_AIRSPEED_FPS, description="Trim true airspeed, ft/s.")
    altitude_ft: Real = Field(
        ge=-1000.0, le=100000.0, description="Trim altitude, ft (standard atmosphere, no wind)."
    )
    flaps_norm: Real = Field(
        0.0,
        ge=0.0,
        le=1.0,
        description="Flap command, normalised: 0 up (default) to 1 fully down (JSBSim's "
        "fcs/flap-cmd-norm); the flaps are at it when trimmed.",
    )
    gear_down: bool = Field(
        False, description="Landing gear down (default up); its drag and moments are trimmed."
    )
    latitude_deg: Real | None = Field(
        None,
        ge=-90.0,
        le=90.0,
        description="Geodetic latitude of the trim, deg; null (default): where JSBSim's gravity "
        "less the centrifugal term is the model's 32.174 ft/s^2 at that altitude. Elsewhere "
        "JSBSim's gravity differs from the model's, and the description gives it.",
    )
    fuel_fraction: Real | None = Field(
        None,
        ge=0.0,
        le=1.0,
        description="Fuel in every tank as a fraction of its capacity (0 empty to 1 full); "
        "null (default): as the file loads it. The answer's loading gives each tank.",
    )
    payload_lbs: dict[PointMassName, Real] = Field(
        default_factory=dict,
        max_length=64,
        description="Weight of point masses of the file's <mass_balance> by name, lbs (e.g. "
        "{'Pilot': 200}), at the locations the file gives; the others as the file loads them. "
        "The answer's loading names them all; an unknown name is a 422 that lists them.",
    )


class JSBSimCatalog(BaseModel):
    """The aircraft that ship with the server's jsbsim package."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"version": "1.3.3", "aircraft": ["737", "c172p"]}]}
    )

    version: str = Field(description="The jsbsim package's version.")
    aircraft: list[str] = Field(
        description="The names POST /v1/aircraft/jsbsim takes: each folder of the package's "
        "aircraft/ that holds <name>/<name>.xml, sorted case-insensitively. Not every one trims "
        "or has a static flight-control map: the import says why when it does not."
    )


class ImportedFin(BaseModel):
    """What the JSBSim file gives of the vertical fin (the whole-airframe form's optional fin
    fields, docs/model.md), and what it does not."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "found": {"tail_area": 10.2, "lv": 13.4, "wing_chord": 5.25},
                    "missing": ["Zv", "tail_chord", "Cy_beta_v", "dsigma_dbeta"],
                    "explanation": "Fin from the file's <metrics>: tail_area = 10.2 from "
                    "<vtailarea> (metrics/Sv-sqft), lv = 13.4 from <vtailarm> ...",
                }
            ]
        }
    )

    found: dict[str, float] = Field(
        description="The fin fields the file gives, by name (tail_area ft^2 from <vtailarea>, "
        "lv ft from <vtailarm>, wing_chord ft from <chord>): only values the file states and "
        "that are above 0 (many files give the fin's area and an arm of 0)."
    )
    missing: list[str] = Field(
        description="The fin fields the file does not give: a JSBSim file never gives Zv, "
        "tail_chord, Cy_beta_v or dsigma_dbeta; tail_area or lv when <vtailarea> or "
        "<vtailarm> is 0 or absent. The fin's effects say what they lack without them."
    )
    explanation: str = Field(description="Where the values came from and why the rest is missing.")


class ImportedTank(BaseModel):
    """One fuel tank at the trim."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"contents_lbs": 18.75, "capacity_lbs": 75.0}]}
    )

    contents_lbs: float = Field(description="Fuel in the tank, lbs.")
    capacity_lbs: float = Field(description="The tank's capacity, lbs.")


class ImportedLoading(BaseModel):
    """The weight and balance JSBSim computed at the trim, from the fuel and payload asked
    for and the file's own values for the rest."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "weight_lbs": 1020.97,
                    "cg_in": {"x": 1.86, "y": 0.0, "z": -25.8},
                    "tanks": [{"contents_lbs": 18.75, "capacity_lbs": 75.0}],
                    "payload_lbs": {"Pilot": 237.22},
                }
            ]
        }
    )

    weight_lbs: float = Field(description="Gross weight, lbs.")
    cg_in: dict[str, float] = Field(
        description="Centre of gravity x, y, z in the file's structural frame, in."
    )
    tanks: list[ImportedTank] = Field(description="Each fuel tank, in the file's order.")
    payload_lbs: dict[str, float] = Field(
        description="Every point mass of the file by name, lbs: the names payload_lbs takes."
    )


class ImportedAircraft(BaseModel):
    """The imported aircraft, ready to POST as a model's aircraft."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "description": "JSBSim 1.3.3 aircraft t6texan2/t6texan2.xml (revision "
                    "1.14), trimmed straight and level at 300 ft/s true airspeed, 5000 ft, ...",
                    "aircraft": {"preset": None, "tail": "none", "mass": 186.486, "Ixz": 997.41},
                    "loading": {
                        "weight_lbs": 6000.0,
                        "cg_in": {"x": 189.0, "y": 0.0, "z": -2.0},
                        "tanks": [{"contents_lbs": 500.0, "capacity_lbs": 500.0}] * 2,
                        "payload_lbs": {},
                    },
                    "fin": {
                        "found": {"tail_area": 50.0, "wing_chord": 5.27},
                        "missing": ["lv", "Zv", "tail_chord", "Cy_beta_v", "dsigma_dbeta"],
                        "explanation": "Fin from the file's <metrics>: tail_area = 50 from "
                        "<vtailarea> (metrics/Sv-sqft), ...",
                    },
                }
            ]
        }
    )

    description: str = Field(
        description="Where the numbers come from: JSBSim's version, the aircraft file, the "
        "trim and how the derivatives were taken."
    )
    aircraft: AircraftSpec = Field(
        description="The aircraft in the whole-airframe form (tail 'none', preset null), "
        "imperial units: derivatives about the CG in body axes at the trim."
    )
    loading: ImportedLoading = Field(
        description="Weight, CG, fuel per tank and payload per point mass at the trim, as "
        "JSBSim computed them (the aircraft's mass and inertias follow from them)."
    )
    fin: ImportedFin = Field(
        description="The vertical fin as the file gives it: the values found, the fields "
        "missing and why."
    )

"""The body and the answer of ``POST /v1/aircraft/jsbsim``: an aircraft of JSBSim's data set,
trimmed, as an :class:`~app.schemas.aircraft.AircraftSpec` in the whole-airframe form."""

from pydantic import BaseModel, ConfigDict, Field

from app.schemas.aircraft import AircraftSpec, Real

MAX_AIRSPEED_FPS = 3000.0
"""Largest trim airspeed asked of JSBSim, ft/s (Mach 2.7 at sea level)."""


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


class ImportedAircraft(BaseModel):
    """The imported aircraft, ready to POST as a model's aircraft."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "description": "JSBSim 1.3.3 aircraft t6texan2/t6texan2.xml (revision "
                    "1.14), trimmed straight and level at 300 ft/s true airspeed, 5000 ft, ...",
                    "aircraft": {"preset": None, "tail": "none", "mass": 186.486, "Ixz": 997.41},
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
    fin: ImportedFin = Field(
        description="The vertical fin as the file gives it: the values found, the fields "
        "missing and why."
    )

"""Named aircraft and their conversion to SI units: the seed's Navion, and two aircraft of
JSBSim's public data set in the whole-airframe form."""

from dataclasses import asdict

from app.physics.aircraft import NAVION, NUMERIC_FIELDS, SEED_NAMES, Aircraft
from app.physics.channels import INPUTS

T37 = Aircraft(
    mass=147.821, Ix=7985.0, Iz=11183.0, Ixz=0.0, span=33.83, wing_area=182.0, V=400.0,
    rho=0.00175556, alpha0=0.0206661, theta0=0.0206661,
    Cy_beta=-0.380654, Cl_beta=-0.102651, Cn_beta=0.1106, Cy_p=-0.0827, Cl_p=-0.443793,
    Cn_p=-0.0443, Cy_r=0.3, Cl_r=0.0991031, Cn_r=-0.139, Cy_da=0.0, Cl_da=0.154826,
    Cn_da=-0.0254, Cy_dr=0.2, Cl_dr=0.0193354, Cn_dr=-0.0365,
)  # fmt: skip
"""The Cessna T-37 of JSBSim 1.3.3 (``python -m app.importers T37 --airspeed-fps 400
--altitude-ft 10000``)."""

T6_TEXAN_II = Aircraft(
    mass=186.486, Ix=4781.8, Iz=10894.9, Ixz=997.41, span=33.4, wing_area=176.0, V=300.0,
    rho=0.00204819, alpha0=0.0223789, theta0=0.0223789,
    Cy_beta=-1.46333, Cl_beta=-0.0970125, Cn_beta=0.0392698, Cy_p=0.0, Cl_p=-0.5, Cn_p=0.0,
    Cy_r=0.0, Cl_r=0.005, Cn_r=-0.1, Cy_da=0.0, Cl_da=0.29, Cn_da=0.0,
    Cy_dr=0.0, Cl_dr=0.012, Cn_dr=-0.06,
)  # fmt: skip
"""The Beechcraft T-6 Texan II of JSBSim 1.3.3 (``python -m app.importers t6texan2
--airspeed-fps 300 --altitude-ft 5000``)."""

PRESETS: dict[str, Aircraft] = {"navion": NAVION, "t37": T37, "t6texan2": T6_TEXAN_II}
"""Every preset, in imperial units (slug, ft, s)."""

DESCRIPTIONS = {
    "navion": "The seed's Navion-like light aircraft at 240 ft/s (seed Table 1 and text), in "
    "the seed's form (wing-fuselage plus vertical tail). The seed gives no rudder data: its "
    "rudder derivatives are 0.",
    "t37": "Cessna T-37 twin jet trainer at 400 ft/s true airspeed, 10,000 ft, level flight "
    "(alpha0 = theta0 = 1.18 deg), whole airframe; from JSBSim 1.3.3's aircraft/T37/T37.xml "
    "(public data), imported by app.importers.jsbsim: derivatives about the CG in body axes "
    "by central differences of JSBSim's aerodynamic forces and moments; delta_a = "
    "fcs/left-aileron-pos-rad, delta_r = fcs/rudder-pos-rad. Agrees with JSBSim's own "
    "linearisation within 0.001 dB and 0.005 deg on all 10 pairs (tests/importers).",
    "t6texan2": "Beechcraft T-6 Texan II at 300 ft/s true airspeed, 5,000 ft, level flight "
    "(alpha0 = theta0 = 1.28 deg), whole airframe, Ixz = +997 slug ft^2; from JSBSim 1.3.3's "
    "aircraft/t6texan2/t6texan2.xml (public data; its file has no Cy_p, Cy_r, Cn_p, Cy_da, "
    "Cn_da or Cy_dr, which are 0 here), imported by app.importers.jsbsim as for t37.",
}
"""One line per preset, naming its source."""

STATED_MASS_PROPERTIES: dict[str, dict[str, str]] = {
    "navion": {},
    "t37": {},
    "t6texan2": {
        "Ixz": "JSBSim 1.3.3's t6texan2.xml gives <ixz> (-1000 slug ft^2, negated cross "
        "products); with its point masses JSBSim's inertia tensor gives Ixz = +997.41",
    },
}
"""The mass properties whose value each preset states, with where it is stated. The navion's
Ixz is 0 only because the seed's Table 1 gives none (the seed assumes principal axes); the
T37's because JSBSim's T37.xml has no <ixz> element (JSBSim defaults it to 0). A property a
preset does not state, and the request does not give, is 0 assumed and unknown to the
diagnosis (docs/diagnosis.md D5)."""

FOOT = 0.3048  # m
SLUG = 14.59390294  # kg
SI_FACTORS: dict[str, float] = {
    "mass": SLUG,
    **dict.fromkeys(("Ix", "Iz", "Ixz"), SLUG * FOOT**2),
    **dict.fromkeys(
        (
            "span",
            "wing_chord",
            "tail_chord",
            "tail_span",
            "lv",
            "Zv",
            "V",
            "sensor_x",
            "sensor_z",
            "moment_reference_x",
            "moment_reference_z",
        ),
        FOOT,
    ),  # fmt: skip
    **dict.fromkeys(("wing_area", "tail_area"), FOOT**2),
    "rho": SLUG / FOOT**3,
}
"""Imperial -> SI factor per dimensional field (slug ft^2 -> kg m^2 is 1.35581795, slug/ft^3 ->
kg/m^3 is 515.378818); the derivatives and angles are dimensionless and absent."""

SEED_SPEC_NAMES = {core: spec for spec, core in SEED_NAMES.items()}
"""The seed form's request names of the core's sideslip moments (``Cl_beta`` -> ``Cl_beta_wf``)."""


def preset_values(name: str, units: str) -> dict[str, float]:
    """The numeric fields of preset ``name`` in ``units`` (``"imperial"`` or ``"si"``), named as
    the request's fields of its form."""
    aircraft = PRESETS[name]
    values = {k: v for k, v in asdict(aircraft).items() if k in NUMERIC_FIELDS and v is not None}
    if aircraft.has_seed_tail:  # the seed form has no wing-body or aileron side force
        values = {SEED_SPEC_NAMES.get(k, k): v for k, v in values.items()}
        del values["Cy_beta"], values["Cy_da"]
    if units == "si":
        values = {k: v * SI_FACTORS.get(k, 1.0) for k, v in values.items()}
    return values


def inputs_with_data(aircraft: Aircraft) -> list[str]:
    """The inputs with at least one non-zero control derivative."""
    return [
        name
        for name, suffix in zip(INPUTS, ("da", "dr"), strict=True)
        if any(getattr(aircraft, f"{axis}_{suffix}") for axis in ("Cy", "Cl", "Cn"))
    ]

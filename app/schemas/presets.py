"""Named aircraft and their conversion to SI units."""

from dataclasses import asdict

from app.physics.aircraft import NAVION, NUMERIC_FIELDS, SEED_NAMES, Aircraft
from app.physics.channels import INPUTS

PRESETS: dict[str, Aircraft] = {"navion": NAVION}
"""Every preset, in imperial units (slug, ft, s)."""

DESCRIPTIONS = {
    "navion": "The seed's Navion-like light aircraft at 240 ft/s (seed Table 1 and text), in "
    "the seed's form (wing-fuselage plus vertical tail). The seed gives no rudder data: its "
    "rudder derivatives are 0.",
}
"""One line per preset, naming its source."""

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

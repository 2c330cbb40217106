"""Named aircraft (the seed's Navion) and their conversion to SI units."""

from dataclasses import asdict

from app.physics.aircraft import NAVION, NUMERIC_FIELDS, Aircraft

PRESETS: dict[str, Aircraft] = {"navion": NAVION}
"""Every preset, in the seed's imperial units (slug, ft, s)."""

DESCRIPTIONS = {
    "navion": "The seed's Navion-like light aircraft at 240 ft/s (seed Table 1 and text).",
}
"""One line per preset."""

FOOT = 0.3048  # m
SLUG = 14.59390294  # kg
SI_FACTORS: dict[str, float] = {
    "mass": SLUG,
    "Ix": SLUG * FOOT**2,
    "Iz": SLUG * FOOT**2,
    **dict.fromkeys(("span", "wing_chord", "tail_chord", "lv", "Zv", "V"), FOOT),
    **dict.fromkeys(("wing_area", "tail_area"), FOOT**2),
    "rho": SLUG / FOOT**3,
}
"""Imperial -> SI factor per dimensional field (slug ft^2 -> kg m^2 is 1.35581795, slug/ft^3 ->
kg/m^3 is 515.378818); the derivatives are dimensionless and absent."""


def preset_values(name: str, units: str) -> dict[str, float]:
    """The numeric fields of preset ``name`` in ``units`` (``"imperial"`` or ``"si"``)."""
    values = {k: v for k, v in asdict(PRESETS[name]).items() if k in NUMERIC_FIELDS}
    if units == "si":
        values = {k: v * SI_FACTORS.get(k, 1.0) for k, v in values.items()}
    return values

"""The configuration of a JSBSim aircraft at its trim: flaps, gear, fuel and payload, and the
weight and balance JSBSim computes from them.

Fuel is set per tank as a fraction of its capacity (``propulsion/tank[i]/contents-lbs``; JSBSim
caps a tank's contents at its capacity, which is how the capacity is read), the payload per
point mass of the file's ``<mass_balance>`` by its name (``inertia/pointmass-weight-lbs[i]``,
at the location the file gives it). What is not set stays as the file loads it; the answer
states all of it (:func:`loading`), as JSBSim computes the weight, CG and inertias at the trim.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from app.importers.errors import JSBSimLoadingError

FULL_LBS = 1e12
"""A tank content beyond any capacity, lbs: JSBSim caps it at the tank's capacity."""


@dataclass(frozen=True)
class Configuration:
    """The aircraft's configuration at the trim.

    ``flaps_norm``: flap command, normalised (0 up to 1 fully down); ``gear_down``: landing
    gear; ``fuel_fraction``: every tank's contents as a fraction of its capacity (None: as the
    file loads them); ``payload_lbs``: weight of point masses by name, lbs (the others as the
    file loads them).
    """

    flaps_norm: float = 0.0
    gear_down: bool = False
    fuel_fraction: float | None = None
    payload_lbs: Mapping[str, float] = field(default_factory=dict)

    @property
    def words(self) -> str:
        """The configuration in words, for the description and the trim's errors."""
        flaps = "flaps up" if self.flaps_norm == 0.0 else f"flaps {self.flaps_norm:g} (of full)"
        words = f"{flaps}, gear {'down' if self.gear_down else 'up'}"
        if self.fuel_fraction is not None:
            words += f", fuel {self.fuel_fraction:.0%} of capacity"
        if self.payload_lbs:
            words += ", payload " + ", ".join(f"{n} {w:g} lbs" for n, w in self.payload_lbs.items())
        return words


def point_masses(xml: Path) -> list[str]:
    """The names of the file's point masses, in JSBSim's order (``pointmass[i]`` when a point
    mass has no name, or shares it with another)."""
    root = ET.parse(xml).getroot()
    names = [p.get("name", "") for p in root.iterfind("mass_balance/pointmass")]
    return [n if n and names.count(n) == 1 else f"pointmass[{i}]" for i, n in enumerate(names)]


def _tanks(fdm: Any) -> int:
    manager = fdm.get_property_manager()
    count = 0
    while manager.hasNode(f"propulsion/tank[{count}]/contents-lbs"):
        count += 1
    return count


def _capacity_lbs(fdm: Any, tank: int) -> float:
    """Tank ``tank``'s capacity, lbs, its contents left as they were."""
    prop = f"propulsion/tank[{tank}]/contents-lbs"
    contents = fdm[prop]
    fdm[prop] = FULL_LBS
    capacity = float(fdm[prop])
    fdm[prop] = contents
    return capacity


def load(fdm: Any, xml: Path, configuration: Configuration) -> None:
    """Fill the tanks and set the point masses as ``configuration`` says (before the trim's
    ``run_ic``, at which JSBSim recomputes the mass properties)."""
    fraction = configuration.fuel_fraction
    if fraction is not None:
        if not (math.isfinite(fraction) and 0.0 <= fraction <= 1.0):
            raise JSBSimLoadingError(f"{fraction=} must be in [0, 1]", field="fuel_fraction")
        tanks = _tanks(fdm)
        if tanks == 0:
            raise JSBSimLoadingError(f"{xml.name} has no fuel tank", field="fuel_fraction")
        for tank in range(tanks):
            fdm[f"propulsion/tank[{tank}]/contents-lbs"] = fraction * _capacity_lbs(fdm, tank)
    names = point_masses(xml)
    for name, weight in configuration.payload_lbs.items():
        where = f"payload_lbs.{name}"
        if name not in names:
            known = ", ".join(names) or "none"
            raise JSBSimLoadingError(
                f"{xml.name} has no point mass {name!r} (its point masses: {known})", field=where
            )
        if not (math.isfinite(weight) and weight >= 0.0):
            raise JSBSimLoadingError(f"{weight=} must be a weight of 0 lbs or more", field=where)
        fdm[f"inertia/pointmass-weight-lbs[{names.index(name)}]"] = weight


def loading(fdm: Any, xml: Path) -> dict[str, Any]:
    """The weight and balance at the trim: ``weight_lbs``, ``cg_in`` (x, y, z in the file's
    structural frame, in), each tank's ``contents_lbs`` and ``capacity_lbs``, and each point
    mass's weight, lbs, by name."""
    tanks = [
        {"contents_lbs": fdm[f"propulsion/tank[{t}]/contents-lbs"],
         "capacity_lbs": _capacity_lbs(fdm, t)}
        for t in range(_tanks(fdm))
    ]  # fmt: skip
    return {
        "weight_lbs": fdm["inertia/weight-lbs"],
        "cg_in": {axis: fdm[f"inertia/cg-{axis}-in"] for axis in "xyz"},
        "tanks": tanks,
        "payload_lbs": {
            name: fdm[f"inertia/pointmass-weight-lbs[{i}]"]
            for i, name in enumerate(point_masses(xml))
        },
    }


def loading_words(report: Mapping[str, Any]) -> str:
    """The weight and balance of :func:`loading` in words, for the description."""
    fuel = sum(t["contents_lbs"] for t in report["tanks"])
    capacity = sum(t["capacity_lbs"] for t in report["tanks"])
    words = f"weight {report['weight_lbs']:.0f} lbs, CG x {report['cg_in']['x']:.1f} in"
    if capacity > 0.0:
        words += f", fuel {fuel:.0f} of {capacity:.0f} lbs"
    return words

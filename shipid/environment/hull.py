"""Hull data needed by the environmental load formulas (areas, centroids, lengths).

Values come from the vessel file's ``particulars.hull`` when present, else from a ``[hull]`` table
next to the thrusters (``pipelines/*.toml``).  Everything is SI and in the body frame (x forward of the
vessel's reference point, z down); angles are given in files as ``*_deg`` and stored in radians.

Known keys (all optional until a formula needs them; a missing one is named in the error):

=========================  ====  =====================================================================
key                        unit  meaning
=========================  ====  =====================================================================
L, B, T                    m     length between perpendiculars, breadth, draught (from particulars)
rho                        kg/m³ water density (particulars; DNV L1 fixes 1026)
rho_air                    kg/m³ air density (default 1.226, DNV-ST-0111)
frontal_wind_area          m²    transverse projected area above the waterline, A_F,wind
lateral_wind_area          m²    longitudinal projected area above the waterline, A_L,wind
x_lateral_wind             m     x of the centroid of the lateral wind area
z_frontal_wind             m     height of the centroid of the frontal area above the waterline (> 0)
z_lateral_wind             m     height of the centroid of the lateral area above the waterline (> 0)
lateral_underwater_area    m²    A_L,current (≈ Lpp·T·0.95 for a ship)
x_lateral_underwater       m     x of its centroid
Los                        m     longitudinal extent of the submerged hull (length overall submerged)
x_Los                      m     x of the middle of Los
bow_angle_deg              deg   half entrance angle of the waterline at the bow (stored as bow_angle, rad)
aft_waterplane_area        m²    waterplane area aft of midship, A_WLaft
=========================  ====  =====================================================================
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from shipid.errors import InputError

__all__ = ["HullData", "resolve_hull", "HULL_KEYS"]

HULL_KEYS = {
    "L", "B", "T", "rho", "rho_air", "frontal_wind_area", "lateral_wind_area", "x_lateral_wind",
    "z_frontal_wind", "z_lateral_wind", "lateral_underwater_area", "x_lateral_underwater", "Los",
    "x_Los", "bow_angle_deg", "aft_waterplane_area", "wind_blocks", "wind_coefficients",
    "current_coefficients", "note", "source",
}


@dataclass(frozen=True)
class HullData:
    """Hull quantities for load formulas; ``get(name)`` raises a clear error when one is missing."""

    values: Mapping[str, Any]
    origin: Mapping[str, str] = field(default_factory=dict)   # key -> where it came from
    where: str = "vessel file particulars.hull or the [hull] table"

    def get(self, name: str, purpose: str = ""):
        if name in self.values and self.values[name] is not None:
            return self.values[name]
        need = f" (needed by {purpose})" if purpose else ""
        raise InputError(
            f"hull quantity '{name}' is missing{need}",
            column=name,
            expected=f"'{name}' in {self.where}",
        )

    def has(self, name: str) -> bool:
        return self.values.get(name) is not None

    def __getattr__(self, name):
        # attribute access for convenience: hull.B, hull.lateral_wind_area
        if name.startswith("_") or name in ("values", "origin", "where"):
            raise AttributeError(name)
        return self.get(name)


def resolve_hull(particulars=None, table: Mapping[str, Any] | None = None, table_file=None) -> HullData:
    """Merge the vessel's particulars (and their ``hull`` dict) with a ``[hull]`` table.

    The vessel file wins where both give a value: it is the fitted, versioned source.  Unknown keys in
    the table are rejected so that a typo does not silently fall back to a default.
    """
    values: dict[str, Any] = {"rho_air": 1.226}
    origin: dict[str, str] = {"rho_air": "default (DNV-ST-0111)"}
    if table:
        for key, value in table.items():
            if key not in HULL_KEYS:
                from shipid.errors import ThrusterFileError

                raise ThrusterFileError(
                    f"unknown key '{key}' in [hull]", file=table_file, column=key,
                    expected="one of " + ", ".join(sorted(HULL_KEYS)),
                )
            values[key] = value
            origin[key] = f"[hull] in {table_file}" if table_file else "[hull] table"
    if particulars is not None:
        for key in ("L", "B", "T", "rho"):
            value = getattr(particulars, key, None)
            if value is not None:
                values[key] = float(value)
                origin[key] = "vessel particulars"
        for key, value in (getattr(particulars, "hull", None) or {}).items():
            if value is not None:
                values[key] = value
                origin[key] = "vessel particulars.hull"
    if "bow_angle_deg" in values and values["bow_angle_deg"] is not None:
        values["bow_angle"] = math.radians(float(values["bow_angle_deg"]))
    return HullData(values=values, origin=origin)

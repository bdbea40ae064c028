"""Hull data needed by the environmental load formulas (areas, centroids, lengths).

Values come from the vessel file (its particulars ``L``, ``B``, ``T``, ``rho`` and its ``particulars.hull``)
and from a ``[hull]`` table next to the thrusters (``pipelines/*.toml``).  Everything is SI and in the
body frame (x forward of the vessel's reference point, z down); angles are given in files as ``*_deg``
and stored in radians.

No silent inputs: :func:`resolve_hull` records where every value came from (``HullData.origin``,
printed by the pipelines and written to their summaries).  Where both files give a quantity the vessel
file wins, but only if they agree: a ``[hull]`` number that differs from the vessel's by more than 5 %
(relative to the larger of the two; for the x positions of centroids, relative to L) — or a table
that differs at all — is a :class:`HullConflictError` unless ``force`` is set (``--force``, pipeline key
``force = true``); then the vessel's value is used and the conflict is recorded in ``HullData.conflicts``.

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

from shipid.environment.constants import RHO_AIR_DNV
from shipid.errors import InputError, ThrusterFileError

__all__ = ["HullData", "HullConflict", "HullConflictError", "resolve_hull", "HULL_KEYS", "HULL_UNITS", "TOLERANCE"]

HULL_KEYS = {
    "L", "B", "T", "rho", "rho_air", "frontal_wind_area", "lateral_wind_area", "x_lateral_wind",
    "z_frontal_wind", "z_lateral_wind", "lateral_underwater_area", "x_lateral_underwater", "Los",
    "x_Los", "bow_angle_deg", "aft_waterplane_area", "wind_blocks", "wind_coefficients",
    "current_coefficients", "note", "source",
}
HULL_UNITS = {"L": "m", "B": "m", "T": "m", "rho": "kg/m³", "rho_air": "kg/m³", "frontal_wind_area": "m²",
              "lateral_wind_area": "m²", "x_lateral_wind": "m", "z_frontal_wind": "m", "z_lateral_wind": "m",
              "lateral_underwater_area": "m²", "x_lateral_underwater": "m", "Los": "m", "x_Los": "m",
              "bow_angle_deg": "deg", "aft_waterplane_area": "m²"}
TOLERANCE = 0.05          # largest relative disagreement between the vessel file and [hull] accepted silently
_TEXT = ("note", "source")


@dataclass(frozen=True)
class HullConflict:
    """A quantity both files give: the vessel's value (used), the [hull] value, and their difference
    (relative, or relative to L for x positions; None for tables that differ)."""

    key: str
    vessel: Any
    table: Any
    difference: float | None
    measure: str = "relative"

    def describe(self) -> str:
        if self.difference is None:
            return f"{self.key}: the vessel file and [hull] give different tables"
        unit = HULL_UNITS.get(self.key, "")
        per = " of L" if self.measure == "of L" else ""
        return (f"{self.key}: vessel file {self.vessel:g} {unit}, [hull] {self.table:g} {unit} "
                f"({100 * self.difference:.1f} %{per} apart)").replace("  ", " ")


class HullConflictError(ThrusterFileError):
    """The thruster file's [hull] disagrees with the vessel file by more than the tolerance."""


@dataclass(frozen=True)
class HullData:
    """Hull quantities for load formulas; ``get(name)`` raises a clear error when one is missing."""

    values: Mapping[str, Any]
    origin: Mapping[str, str] = field(default_factory=dict)   # key -> where it came from
    where: str = "vessel file particulars.hull or the [hull] table"
    conflicts: tuple = ()                                     # HullConflict beyond the tolerance, accepted with force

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
        if name.startswith("_") or name in ("values", "origin", "where", "conflicts"):
            raise AttributeError(name)
        return self.get(name)

    def provenance(self) -> dict:
        """{key: {"value", "unit", "origin"}} for every quantity (tables summarised): for summary.json."""
        out = {}
        for key in sorted(self.origin):
            value = self.values.get(key)
            if isinstance(value, (dict, list)):
                value = f"table ({len(value)} entries)"
            out[key] = {"value": value, "unit": HULL_UNITS.get(key, ""), "origin": self.origin[key]}
        return out

    def origin_text(self) -> str:
        """One line per quantity: name, value with unit, where it came from (the block the run prints)."""
        lines, other = [], []
        for key, item in self.provenance().items():
            if key in _TEXT:
                continue
            if key not in HULL_KEYS:
                other.append(key)                 # vessel hull data the load formulas do not read
                continue
            value = item["value"]
            shown = f"{value:.6g} {item['unit']}".strip() if isinstance(value, (int, float)) else str(value)
            lines.append(f"  {key:24s} {shown:18s} {item['origin']}")
        if other:
            lines.append(f"  (also in the vessel file's particulars.hull, not used by the load formulas: {', '.join(other)})")
        for c in self.conflicts:
            lines.append(f"  CONFLICT accepted with --force: {c.describe()}; the vessel file's value is used")
        return "\n".join(lines)


def _difference(key, a, b, length):
    """(difference, measure) between a vessel value ``a`` and a table value ``b``; None for unequal tables."""
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (a, b))
    if not numeric:
        return (0.0 if a == b else None), "table"
    a, b = float(a), float(b)
    if key.startswith("x_") and length:
        return abs(a - b) / float(length), "of L"
    scale = max(abs(a), abs(b))
    return (abs(a - b) / scale if scale > 0 else 0.0), "relative"


def resolve_hull(particulars=None, table: Mapping[str, Any] | None = None, table_file=None, *, vessel_file=None,
                 force: bool = False, tolerance: float = TOLERANCE) -> HullData:
    """Merge the vessel's particulars (and their ``hull`` dict) with a ``[hull]`` table.

    The vessel file wins where both give a value (it is the fitted, versioned source), after checking
    that the two agree to ``tolerance`` (see the module docstring); ``force`` accepts a disagreement and
    records it.  Unknown keys in the table are rejected so that a typo does not silently fall back to a
    default.  ``origin`` names, for every key, the file (and part of it) the value came from.
    """
    vname = f" ({vessel_file})" if vessel_file else ""
    tname = f"[hull] in {table_file}" if table_file else "[hull] table"
    values: dict[str, Any] = {"rho_air": RHO_AIR_DNV}
    origin: dict[str, str] = {"rho_air": "default (DNV-ST-0111)"}
    from_table: dict[str, Any] = {}
    if table:
        for key, value in table.items():
            if key not in HULL_KEYS:
                raise ThrusterFileError(
                    f"unknown key '{key}' in [hull]", file=table_file, column=key,
                    expected="one of " + ", ".join(sorted(HULL_KEYS)),
                )
            values[key] = value
            origin[key] = tname
            from_table[key] = value
    from_vessel: dict[str, tuple] = {}
    if particulars is not None:
        for key in ("L", "B", "T", "rho"):
            value = getattr(particulars, key, None)
            if value is not None:
                from_vessel[key] = (float(value), f"vessel particulars{vname}")
        for key, value in (getattr(particulars, "hull", None) or {}).items():
            if value is not None:
                from_vessel[key] = (value, f"vessel particulars.hull{vname}")
    length = from_vessel.get("L", (from_table.get("L"),))[0]
    conflicts = []
    for key, (value, where) in from_vessel.items():
        if key in from_table and key not in _TEXT:
            diff, measure = _difference(key, value, from_table[key], length)
            if diff is None or diff > tolerance:
                conflict = HullConflict(key, value, from_table[key], diff, measure)
                if not force:
                    raise HullConflictError(
                        f"[hull] disagrees with the vessel file: {conflict.describe()}", file=table_file, column=key,
                        expected=f"[hull] {key} within {100 * tolerance:g} % of the vessel file's value, or no {key} in "
                                 "[hull] (the vessel file gives it), or --force (pipeline key force = true) to use the "
                                 "vessel file's value anyway")
                conflicts.append(conflict)
                where += f"; [hull] gave {from_table[key]!r}, overruled with --force"
            elif diff > 0:
                where += f"; [hull] {from_table[key]!r} agrees to {100 * diff:.1f} %"
            else:
                where += "; [hull] agrees"
        values[key] = value
        origin[key] = where
    if "bow_angle_deg" in values and values["bow_angle_deg"] is not None:
        values["bow_angle"] = math.radians(float(values["bow_angle_deg"]))
    return HullData(values=values, origin=origin, conflicts=tuple(conflicts))

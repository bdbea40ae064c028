"""Writing a capability result: capability.csv, allocation.csv, loads.csv, summary.json (atomically).

CSV convention (every capability CSV): each numeric column carries its unit in its header, in
brackets — ``max_wind [m/s]``, ``direction_deg [deg]``, ``fx [N]``, ``dp_number [-]`` ([-] for pure
numbers); text and true/false columns (``case``, ``kind``, ``capped``, ``limiting_dof``) carry none.
:func:`read_table` reads such a file back with the plain names (``max_wind``), as the library uses them.

capability.csv, beside the exact limit ``max_wind``:

- dnv-l1: ``dp_number`` and ``dp_wind`` (the Table 2-1 wind of that number, the wind the standard
  reports), ``u_BF1`` … ``u_BF11``: the least peak utilisation u of the thrusters at each Table row tried
  (rows 1, 2, … up to the first that fails; blank beyond), ``capped`` (limit at or above the table's last
  row, 32.6 m/s, which is not extrapolated);
- cppp with the wind sea (Hs = 0.21 V²/g): limits above 32.6 m/s (Beaufort 11, the range of the sea
  relation and of Table 2-1) are capped there, ``capped = true``, with the extrapolated value kept in
  ``max_wind_extrapolated``; allocation.csv and loads.csv stay at the limit the search found;
- with ``[[power]]`` sources: ``max_wind_thrust`` (the limit of the thrust alone), ``power_limited``,
  ``power_ratio`` (largest draw / available power of a power-feasible allocation at the limit; blank
  where no source can be short) and ``power_source`` (that source).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from shipid.atomic import atomic_write_json, atomic_write_text

__all__ = ["write_tables", "read_table", "with_units", "unit_of", "UNITS", "apply_ranges", "add_dp_wind", "order_columns"]

UNITS = {
    "current": "m/s", "direction_deg": "deg", "max_wind": "m/s", "max_wind_upper": "m/s", "max_wind_thrust": "m/s",
    "max_wind_extrapolated": "m/s", "dp_wind": "m/s", "hs": "m", "dp_number": "-", "power_ratio": "-",
    "fx": "N", "fy": "N", "thrust": "N", "thrust_direction_deg": "deg", "utilisation_pct": "%", "power_kw": "kW",
    "dynamic_factor": "-",
}
_TEXT = {"case", "kind", "thruster", "limiting_dof", "limiting_thrusters", "power_source"}
_HEADER = re.compile(r"^(?P<name>.*?) \[(?P<unit>[^\]]*)\]$")


def unit_of(name: str) -> str | None:
    """The unit of a capability CSV column (None for text / boolean columns and unknown names)."""
    if name in UNITS:
        return UNITS[name]
    if re.fullmatch(r"u_BF\d+", name):
        return "-"
    if re.fullmatch(r"[XY]_\w+", name):
        return "N"
    if re.fullmatch(r"N_\w+", name):
        return "N·m"
    if name.endswith("_deg"):
        return "deg"
    if name.endswith("_pct"):
        return "%"
    return None


def with_units(frame: pd.DataFrame) -> pd.DataFrame:
    """The same table with ``name [unit]`` headers for its numeric columns."""
    names = {}
    for col in frame.columns:
        unit = unit_of(col)
        numeric = frame[col].dtype.kind in "iuf" and col not in _TEXT
        names[col] = f"{col} [{unit}]" if unit is not None and numeric else col
    return frame.rename(columns=names)


def read_table(path) -> pd.DataFrame:
    """A capability CSV with plain column names (the unit suffixes removed)."""
    frame = pd.read_csv(path)
    return frame.rename(columns={c: (m.group("name") if (m := _HEADER.match(c)) else c) for c in frame.columns})


def order_columns(cap: pd.DataFrame) -> pd.DataFrame:
    """Identifiers first, the limit and what the standard reports beside it, u at the rows last."""
    first = [c for c in ("case", "kind", "current", "direction_deg", "max_wind", "dp_number", "dp_wind", "capped",
                         "max_wind_extrapolated", "max_wind_thrust", "power_limited", "power_ratio", "power_source")
             if c in cap.columns]
    rows = sorted([c for c in cap.columns if re.fullmatch(r"u_BF\d+", c)], key=lambda c: int(c[4:]))
    rest = [c for c in cap.columns if c not in first and c not in rows]
    return cap[first + rest + rows]


def add_dp_wind(cap: pd.DataFrame) -> pd.DataFrame:
    """``dp_wind``: the Table 2-1 wind (m/s) of each row's DP number."""
    from shipid.capability.dnv_l1 import TABLE_2_1

    if "dp_number" not in cap:
        return cap
    cap = cap.copy()
    cap["dp_wind"] = TABLE_2_1[cap["dp_number"].astype(int).to_numpy(), 1]
    return cap


def apply_ranges(cap: pd.DataFrame, method: str, waves) -> tuple[pd.DataFrame, str | None]:
    """Cap cppp wind-sea limits at Table 2-1's last row (32.6 m/s); returns (table, note or None)."""
    from shipid.capability.dnv_l1 import TABLE_WIND_MAX

    if method != "cppp" or waves != "wind-sea" or "max_wind" not in cap:
        return cap, None
    cap = cap.copy()
    over = cap["max_wind"].to_numpy(float) > TABLE_WIND_MAX + 1e-9
    cap["capped"] = over
    cap["max_wind_extrapolated"] = np.where(over, cap["max_wind"], np.nan)
    cap.loc[over, "max_wind"] = TABLE_WIND_MAX
    if "max_wind_upper" in cap:
        cap.loc[cap["max_wind_upper"] > TABLE_WIND_MAX, "max_wind_upper"] = TABLE_WIND_MAX
    cap = cap.drop(columns=[c for c in ("beyond_range",) if c in cap])
    note = None
    if over.any():
        note = (f"capped = true: the limit is above {TABLE_WIND_MAX} m/s (Beaufort 11, the last row of Table 2-1), where the "
                "wind-sea relation Hs = 0.21 V²/g would be extrapolated: max_wind is capped there, the extrapolated limit "
                "is in max_wind_extrapolated")
    return cap, note


def csv_text(frame) -> str:
    """``frame.to_csv(index=False, float_format="%.6g")``, the same text, ~10× faster on the large tables
    (one C-level ``%`` per row instead of pandas' per-value formatting); NaN is written empty."""
    import io

    cols = list(frame.columns)
    if not len(frame) or not cols:
        return frame.to_csv(index=False, float_format="%.6g")
    parts, data = [], []
    for c in cols:
        v = frame[c]
        if v.dtype.kind == "f" and not v.isna().any():
            parts.append("%.6g")
            data.append(v.to_numpy())
        elif v.dtype.kind in "iub":
            parts.append("%s")
            data.append(v.to_numpy())
        else:
            parts.append("%s")
            if v.dtype.kind == "f":
                data.append(np.array(["" if x != x else "%.6g" % x for x in v.to_numpy()], dtype=object))
            else:
                # few distinct labels (case, thruster, ...): quote each once, then index
                codes, uniques = pd.factorize(v, use_na_sentinel=True)
                fields = np.array([_csv_field(x) for x in uniques] + [""], dtype=object)
                data.append(fields[codes])
    fmt = ",".join(parts)
    buf = io.StringIO()
    buf.write(",".join(_csv_field(str(c)) for c in cols) + "\n")
    buf.write("\n".join(fmt % row for row in zip(*data)))
    buf.write("\n")
    return buf.getvalue()


def _csv_field(x):
    s = str(x)
    if any(ch in s for ch in ',"\n\r'):
        return '"' + s.replace('"', '""') + '"'
    return s


def write_tables(result, out_dir) -> list[Path]:
    """Write the tables of ``result`` into ``out_dir`` (each file atomically, units in the headers);
    returns the paths."""
    out = Path(out_dir)
    paths = []
    for name, frame in (("capability.csv", result.capability), ("allocation.csv", result.allocation),
                        ("loads.csv", result.loads)):
        paths.append(atomic_write_text(out / name, csv_text(with_units(frame))))
    paths.append(atomic_write_json(out / "summary.json", result.summary))
    return paths

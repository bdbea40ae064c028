"""Writing a capability result: capability.csv, allocation.csv, loads.csv, summary.json (atomically)."""
from __future__ import annotations

from pathlib import Path

from shipid.atomic import atomic_write_json, atomic_write_text

__all__ = ["write_tables"]


def write_tables(result, out_dir) -> list[Path]:
    """Write the tables of ``result`` into ``out_dir`` (each file atomically); returns the paths."""
    out = Path(out_dir)
    paths = []
    for name, frame in (("capability.csv", result.capability), ("allocation.csv", result.allocation),
                        ("loads.csv", result.loads)):
        paths.append(atomic_write_text(out / name, frame.to_csv(index=False, float_format="%.6g")))
    paths.append(atomic_write_json(out / "summary.json", result.summary))
    return paths

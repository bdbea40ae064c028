"""Where every benchmark puts its figures: ``record(name, figures)`` merges them into benchmarks/results.json.

``make bench`` (run_all.py) runs every ``bench_*.py`` and prints the table of what they recorded.  Figures are
plain numbers (speed-ups as ratios, times in s, memory in MB) with the key saying the unit, e.g.
``{"fit_lagrangian_s": 0.42, "speedup_vs_baseline": 3.1}``.
"""
from __future__ import annotations

import json
import os
import platform
import tempfile
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results.json"


def record(name: str, figures: dict) -> None:
    """Merge ``figures`` (name -> number, text or small dict) under ``name`` in results.json, atomically."""
    data = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    data[name] = {"figures": figures, "recorded": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                  "machine": {"cpus": os.cpu_count(), "python": platform.python_version()}}
    fd, tmp = tempfile.mkstemp(dir=RESULTS.parent, prefix=".results.", suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(data, fh, indent=1, sort_keys=True, default=float)
        fh.write("\n")
    os.replace(tmp, RESULTS)


def table() -> str:
    """Every recorded figure, one line each: benchmark, figure, value."""
    data = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    rows = []
    for name in sorted(data):
        for key, value in sorted(data[name]["figures"].items()):
            text = f"{value:.4g}" if isinstance(value, float) else json.dumps(value) if isinstance(value, (dict, list)) else str(value)
            rows.append((name, key, text))
    if not rows:
        return "(no benchmark figures recorded)"
    w1, w2 = max(len(r[0]) for r in rows), max(len(r[1]) for r in rows)
    return "\n".join(f"{a:<{w1}}  {b:<{w2}}  {c}" for a, b, c in rows)

"""AHP-K study speed: the full three-mode Barents Sea study (3 × ~32 000 s at 20 Hz) against the issue's
budget of 60 s on one core (≥ 1600× real time), in casadi's virtual machine and compiled.

    PYTHONPATH=. python benchmarks/bench_mooring.py

MoorDyn is not installed by the project; for scale, the research notes measured its four-line HMPE
system at ~430–460× real time (10 segments, 5 ms) — mooring alone, without rig, winches or controllers.
The figures go to benchmarks/results.json (``record("mooring", ...)``, see results.py).
"""
from __future__ import annotations

import os
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from results import record  # noqa: E402


def run(label: str, compile_mode: str | None) -> dict:
    """One full study; returns its figures (simulated s, wall s, build s, real-time factor, µs per step)."""
    from shipid.mooring.pipeline import build_study, table3_row

    if compile_mode:
        os.environ["SHIPID_COMPILE"] = compile_mode
    else:
        os.environ.pop("SHIPID_COMPILE", None)
    cfg = tomllib.loads((ROOT / "pipelines" / "ahpk-barents.toml").read_text())["mooring"]
    t0 = time.perf_counter()
    study = build_study(cfg, ROOT / "pipelines")
    build = time.perf_counter() - t0
    sim = wall = 0.0
    steps = 0
    for mode in cfg["modes"]:
        log, timing = study.run(mode)
        sim += timing["simulated_s"]
        wall += timing["wall_s"]
        steps += timing["steps"]
        row, _ = table3_row(study, log)
        print(f"  {mode:7s} {timing['steps']} steps in {timing['wall_s']:.2f} s ({timing['us_per_step']:.2f} us/step, "
              f"{'compiled' if timing['compiled'] else 'VM'}): MDO {row['mdo_t']:.2f} t, max offset {row['max_offset_m']:.1f} m")
    print(f"{label}: {sim:.0f} s simulated in {wall:.1f} s + {build:.2f} s build -> {sim / wall:.0f}x real time "
          f"({wall / 60.0:.2f} of the 60 s budget; {study.loop.system.n_instructions} instructions per step)")
    return {"simulated_s": sim, "wall_s": wall, "build_s": build, "real_time_factor": sim / wall,
            "us_per_step": 1e6 * wall / max(steps, 1), "budget_fraction": wall / 60.0}


if __name__ == "__main__":
    figures = {}
    for key, label, mode in (("vm", "casadi virtual machine", "never"),
                             ("compiled_first", "compiled (first run includes the C build unless cached)", None),
                             ("compiled_cached", "compiled, cached", None)):
        figures.update({f"{key}_{name}": value for name, value in run(label, mode).items()})
    record("mooring", figures)

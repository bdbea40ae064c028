"""The mooring stage: the AHP-K study of a ``[mooring]`` section (keys in :mod:`shipid.mooring.scenario`,
outputs in :mod:`shipid.mooring.pipeline`), every mode over the same weather, Table 3 and the report.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from shipid.atomic import atomic_directory, plain
from shipid.errors import PipelineError
from shipid.mooring.pipeline import COLUMNS, PAPER_TABLE3, build_study, table3_row

__all__ = ["run_mode", "run_mooring", "run_pipeline"]


def run_mode(study, mode: str, h5_path=None, progress: bool = True) -> tuple:
    """One mode over the whole weather sequence: (1 Hz log, its summary entry: Table 3 row with and without
    the transitions, per-case statistics, timing in s), the log streamed to ``h5_path`` too."""
    bar = None
    if progress and sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=int(round(study.weather.duration / study.options.dt)), desc=f"mooring {mode}",
                   file=sys.stderr, leave=False, unit="step", unit_scale=True)
    try:
        log, timing = study.run(mode, h5_path, bar)
    finally:
        if bar is not None:
            bar.close()
    row, cases = table3_row(study, log)
    row_ex, _ = table3_row(study, log, exclude_transitions=True)
    return log, {"table3": row, "table3_excluding_transitions": row_ex, "cases": cases, "timing": timing}


def run_mooring(opts: dict, base_dir, out_dir, progress: bool = True, source=None) -> dict:
    """Run the study of ``opts`` ([mooring] keys) and write everything into ``out_dir``; returns the summary."""
    import pandas as pd

    from shipid import __version__
    from shipid.report.mooring import write_mooring_outputs

    t_build = time.perf_counter()
    study = build_study(opts, base_dir, source)
    build_s = time.perf_counter() - t_build
    summary = {"shipid_version": __version__, "modes": {}, "build_s": build_s}
    logs = {}
    with atomic_directory(Path(out_dir)) as tmp:
        for mode in study.opts["modes"]:
            logs[mode], summary["modes"][mode] = run_mode(study, mode, tmp / f"timeseries_{mode}.h5", progress)
        modes = summary["modes"]
        table = pd.DataFrame([{"mode": m, **{k: v["table3"][k] for k in COLUMNS}} for m, v in modes.items()])
        table.to_csv(tmp / "table3.csv", index=False, float_format="%.6g")
        pd.DataFrame([{"mode": m, **{k: v["table3_excluding_transitions"][k] for k in COLUMNS}} for m, v in modes.items()]) \
            .to_csv(tmp / "table3_excluding_transitions.csv", index=False, float_format="%.6g")
        paper = pd.DataFrame([{"mode": m, **PAPER_TABLE3[m]} for m in study.opts["modes"]])
        paper.to_csv(tmp / "table3_paper.csv", index=False, float_format="%.6g")
        total_sim = sum(v["timing"]["simulated_s"] for v in modes.values())
        total_wall = sum(v["timing"]["wall_s"] for v in modes.values())
        summary["timing"] = {"simulated_s": total_sim, "wall_s": total_wall,
                             "real_time_factor": total_sim / total_wall if total_wall > 0 else None,
                             "n_instructions": study.loop.system.n_instructions}
        summary["settings"] = {"scenario": study.opts, "layout": study.layout.to_dict(),
                               "winch_gains": study.loop.winch_gains.to_dict(), "dp_gains": study.loop.dp_gains.to_dict(),
                               "cost_model": study.cost.to_dict(), "rig": str(study.rig_path),
                               "weather_duration_s": study.weather.duration}
        write_mooring_outputs(tmp, study, logs, table, paper, summary)
        (tmp / "summary.json").write_text(json.dumps(plain(summary), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    return summary


def run_pipeline(config: dict, base_dir: Path, out_dir: Path, source=None) -> dict:
    """Entry point for ``shipid run``: the ``[mooring]`` section of a pipeline TOML."""
    section = config.get("mooring")
    if not isinstance(section, dict):
        raise PipelineError("no [mooring] section", column="mooring", expected="a [mooring] table")
    return run_mooring(dict(section), base_dir, out_dir, progress=True, source=source)

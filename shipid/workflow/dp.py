"""The DP stages: a station-keeping simulation with its decay tests (dp-sim) and a heading sweep, from the
``[dp]`` options (keys and outputs in :mod:`shipid.dp.options` and :mod:`shipid.dp.pipeline`).

Each stage returns its results; :func:`run_dp` runs both as asked and hands them to the report
(:mod:`shipid.report.dp`), writing the output folder atomically (a failed run leaves nothing).
"""
from __future__ import annotations

import json
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

from shipid.atomic import atomic_directory, plain
from shipid.dp.options import validate_dp_options
from shipid.dp.pipeline import scenario_from_options, simulator_from_options
from shipid.errors import PipelineError

__all__ = ["DPStudy", "station_keeping", "heading_sweep_stage", "run_dp", "run_pipeline"]


@dataclass
class DPStudy:
    """What a DP study computed: the summary for stats.json (lengths in m, angles in deg, fuel in kg), the
    station-keeping run (None when skipped), the decay tests and the heading sweep (None when not asked)."""

    summary: dict
    run: object = None
    decays: list = field(default_factory=list)
    sweep: object = None


def _progress(total, desc, enabled):
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, file=sys.stderr, leave=False, unit="step", unit_scale=True)


def station_keeping(sim, scenario, opts: dict, h5_path=None, progress: bool = True) -> DPStudy:
    """The station-keeping run (streamed to ``h5_path``) when ``opts["station_keeping"]``, and the decay tests
    of ``opts["decay"]`` (DOF names)."""
    from shipid.dp.studies import decay_test

    study = DPStudy(summary={"settings": None})
    if opts["station_keeping"]:
        bar = _progress(int(round(scenario.duration / sim.options.dt)), "dp-sim", progress)
        try:
            study.run = sim.run(scenario, h5_path=h5_path, progress=bar)
        finally:
            if bar is not None:
                bar.close()
        study.summary.update(study.run.stats)
        study.summary["settings"] = study.run.settings
        study.summary["timing"] = study.run.timing
    study.decays = [decay_test(sim, dof) for dof in opts["decay"]]
    if study.decays:
        study.summary["decay"] = {d.dof: d.to_dict() for d in study.decays}
    return study


def heading_sweep_stage(sim, scenario, headings, duration: float):
    """The heading sweep (``headings`` as START:STOP:STEP in deg), each run ``duration`` s long with the
    scenario's environment fixed in the earth frame; returns (sweep, its summary entry)."""
    from shipid.dp.studies import heading_sweep

    sweep = heading_sweep(sim, replace(scenario, duration=duration, failures=scenario.failures), headings)
    return sweep, {"headings_deg": list(map(float, sweep.headings_deg)), "stats": sweep.stats,
                   "drift_off_heading_deg": sweep.drift_off_heading_deg, "timing": sweep.timing}


def run_dp(opts: dict, base_dir, out_dir, progress: bool = True, source=None) -> dict:
    """Run the study of ``opts`` ([dp] keys) and write everything into ``out_dir``; returns the summary."""
    from shipid import __version__
    from shipid.report.dp import write_dp_outputs

    opts = validate_dp_options(opts, file=source)
    sim = simulator_from_options(opts, base_dir)
    scenario = scenario_from_options(opts, sim.thrusters.names)
    with atomic_directory(Path(out_dir)) as tmp:
        study = station_keeping(sim, scenario, opts, tmp / "timeseries.h5", progress)
        summary = study.summary
        if opts["sweep"]:
            study.sweep, summary["sweep"] = heading_sweep_stage(sim, scenario, opts["sweep"], opts["sweep_duration"])
        summary.setdefault("gains", sim.gains.to_dict())
        summary["notes"] = sim.notes
        summary["shipid_version"] = __version__
        write_dp_outputs(tmp, summary, study.run, study.decays, study.sweep, sim,
                         opts.get("title") or f"{sim.vessel.name} — DP simulation")
        (tmp / "stats.json").write_text(json.dumps(plain(summary), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    return summary


def run_pipeline(config: dict, base_dir: Path, out_dir: Path, source=None) -> dict:
    """Entry point for ``shipid run``: the ``[dp]`` section of a pipeline TOML."""
    section = config.get("dp")
    if not isinstance(section, dict):
        raise PipelineError("no [dp] section", column="dp", expected="a [dp] table")
    return run_dp(dict(section), base_dir, out_dir, progress=True, source=source)

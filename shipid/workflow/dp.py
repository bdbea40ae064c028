"""The DP stages: a station-keeping simulation with its decay tests (dp-sim) and a heading sweep, from the
``[dp]`` options (keys and outputs in :mod:`shipid.dp.options` and :mod:`shipid.dp.pipeline`).

Each stage returns its results; :func:`run_dp` runs both as asked and hands them to the report
(:mod:`shipid.report.dp`), writing the output folder atomically (a failed run leaves nothing).
"""
from __future__ import annotations

import json
import sys
from dataclasses import dataclass, field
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


def heading_sweep_stage(opts: dict, base_dir, headings, duration: float, *, scheduler=None, jobs=None, store=None,
                        progress: bool = False):
    """The heading sweep of the validated ``[dp]`` options (``headings`` in deg), each run ``duration`` s long with
    the scenario's environment fixed in the earth frame, one task per heading
    (:func:`shipid.dp.studies.heading_sweep_tasks`: ``scheduler`` / ``jobs``, finished headings in ``store``);
    returns (sweep, its summary entry).  Failed headings are left out and listed under ``failures``."""
    from shipid.dp.studies import heading_sweep_tasks

    sweep = heading_sweep_tasks(opts, base_dir, headings, duration, scheduler=scheduler, jobs=jobs, store=store,
                                progress=progress)
    entry = {"headings_deg": list(map(float, sweep.headings_deg)), "stats": sweep.stats,
             "drift_off_heading_deg": sweep.drift_off_heading_deg, "timing": sweep.timing}
    if sweep.failures:
        entry["failures"] = sweep.failures
    return sweep, entry


def run_dp(opts: dict, base_dir, out_dir, progress: bool = True, source=None, jobs=None, scheduler=None) -> dict:
    """Run the study of ``opts`` ([dp] keys) and write everything into ``out_dir``; returns the summary.

    The heading sweep's runs go through :mod:`shipid.execute` (``jobs`` local processes, or the Dask
    ``scheduler``; default in-process or ``SHIPID_SCHEDULER``); each finished heading is stored in
    ``out_dir/.study/`` as it finishes, and the sweep is consolidated into ``out_dir/study.h5`` at the end.
    An interruption leaves ``.study/`` for the rerun (finished headings are not run again); an error removes
    what this call created, so a failed run writes nothing."""
    import shutil

    from shipid import __version__
    from shipid.dp.studies import share_simulator
    from shipid.execute import StudyStore
    from shipid.report.dp import write_dp_outputs

    opts = validate_dp_options(opts, file=source)
    sim = simulator_from_options(opts, base_dir)
    scenario = scenario_from_options(opts, sim.thrusters.names)
    out = Path(out_dir)
    store = StudyStore(out) if opts["sweep"] else None
    created = [p for p in (out, *((store.cases_dir,) if store else ())) if not p.exists()]
    final_existed = store is not None and store.path.exists()
    try:
        with atomic_directory(out) as tmp:
            study = station_keeping(sim, scenario, opts, tmp / "timeseries.h5", progress)
            summary = study.summary
            if opts["sweep"]:
                share_simulator(opts, base_dir, sim)          # in-process (and forked) runs reuse its loops
                study.sweep, summary["sweep"] = heading_sweep_stage(opts, base_dir, opts["sweep"], opts["sweep_duration"],
                                                                    scheduler=scheduler, jobs=jobs, store=store,
                                                                    progress=progress)
                if study.sweep.failures:
                    summary["task_failures"] = study.sweep.failures
            summary.setdefault("gains", sim.gains.to_dict())
            summary["notes"] = sim.notes
            summary["shipid_version"] = __version__
            write_dp_outputs(tmp, summary, study.run, study.decays, study.sweep, sim,
                             opts.get("title") or f"{sim.vessel.name} — DP simulation")
            (tmp / "stats.json").write_text(json.dumps(plain(summary), indent=1, allow_nan=False) + "\n", encoding="utf-8")
        if store is not None:
            store.finish()
    except Exception:
        for p in created[::-1]:
            shutil.rmtree(p, ignore_errors=True)
        if store is not None and not final_existed and store.path.exists():
            store.path.unlink(missing_ok=True)
        raise
    return summary


def run_pipeline(config: dict, base_dir: Path, out_dir: Path, source=None) -> dict:
    """Entry point for ``shipid run``: the ``[dp]`` section of a pipeline TOML."""
    section = config.get("dp")
    if not isinstance(section, dict):
        raise PipelineError("no [dp] section", column="dp", expected="a [dp] table")
    return run_dp(dict(section), base_dir, out_dir, progress=True, source=source)

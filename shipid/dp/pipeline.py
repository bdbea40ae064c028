"""A DP simulation study from plain options: shared by ``shipid dp-sim`` and ``shipid run`` ([dp]).

Writes into the output folder (atomically: a failed run leaves nothing):

- ``stats.json`` — the station-keeping statistics (``mean_R``, ``sigma_R``, ``max_R``, ``sigma_psi_deg``,
  ``drift_off``, ``mean_utilisation``, ``fuel_kg``, …), decay-test and sweep results, gains, settings,
  timing, shipid version;
- ``timeseries.h5`` — every output of the station-keeping run at the control step (streamed);
  ``timeseries.csv`` — the same at 1 s, with a units line;
- ``offset_heading.png/.svg`` (R and heading traces, as Serraris' Fig. 10), ``thrust.png/.svg``,
  ``decay.png/.svg``, ``sweep_polar.png/.svg`` and ``sweep.csv`` when asked, and ``report.html``.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path


from shipid.atomic import atomic_directory, plain as _plain
from shipid.dp.options import validate_dp_options
from shipid.errors import InputError, PipelineError

__all__ = ["run_dp", "run_pipeline", "scenario_from_options", "simulator_from_options"]


def simulator_from_options(opts: dict, base_dir):
    from shipid.dp.simulator import DPOptions, DPSimulator
    from shipid.thrusters import load_thrusters
    from shipid.vessel import load_vessel

    base = Path(base_dir)
    vessel_path = base / opts["vessel"]
    vessel = load_vessel(vessel_path)
    layout = load_thrusters(base / opts["thrusters"])
    rao = None
    if opts.get("rao"):
        from shipid.environment.rao import load_rao_table

        rao = load_rao_table(base / opts["rao"])
    dp_opts = DPOptions(dt=opts["dt"], excursion=opts["excursion"], heading_excursion_deg=opts["heading_excursion"],
                        stiffness_fraction=opts["stiffness_fraction"], damping_fraction=opts["damping_fraction"],
                        integral=opts["integral"], observer=opts["observer"], wind_feed_forward=opts["feed_forward"],
                        wind=opts["wind_model"], drift=opts["drift"], thruster_effects=opts["thruster_effects"],
                        sfoc=opts["sfoc"], transient=opts["transient"], force=opts["force"], rao=rao,
                        demand_filter_time=opts["demand_filter"])
    return DPSimulator(vessel, layout, options=dp_opts, source=vessel_path)


def scenario_from_options(opts: dict, thruster_names=None):
    from shipid.dp.scenario import DPScenario, Failure

    failures = []
    for name, when in opts.get("fail", []):
        if thruster_names is not None and name not in thruster_names:
            raise PipelineError(f"no thruster named '{name}' to fail", column="fail",
                                expected="one of " + ", ".join(thruster_names))
        failures.append(Failure(name, when, opts["failure_aware"]))
    return DPScenario(heading_deg=opts["heading"], wind_speed=opts["wind"], wind_dir_deg=opts["wind_dir"],
                      gusts=None if opts["gusts"] == "none" else opts["gusts"], current_speed=opts["current"],
                      current_dir_deg=opts["current_dir"], hs=opts["hs"], tp=opts["tp"], wave_dir_deg=opts["wave_dir"],
                      spectrum=opts["spectrum"], gamma=opts["gamma"], duration=opts["duration"], seed=opts["seed"],
                      failures=tuple(failures), position_noise=opts["position_noise"],
                      heading_noise_deg=opts["heading_noise"], noise_time=opts["noise_time"],
                      position_jitter=opts["position_jitter"])


def _progress(total, desc, enabled):
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, file=sys.stderr, leave=False, unit="step", unit_scale=True)


def run_dp(opts: dict, base_dir, out_dir, progress: bool = True, source=None) -> dict:
    """Run the study of ``opts`` ([dp] keys) and write everything into ``out_dir``; returns the summary."""
    from dataclasses import replace

    from shipid.dp.studies import decay_test, heading_sweep
    from shipid.report.dp import write_dp_outputs

    opts = validate_dp_options(opts, file=source)
    sim = simulator_from_options(opts, base_dir)
    scenario = scenario_from_options(opts, sim.thrusters.names)
    out_dir = Path(out_dir)
    summary = {"settings": None}
    with atomic_directory(out_dir) as tmp:
        run = None
        if opts["station_keeping"]:
            n = int(round(scenario.duration / sim.options.dt))
            bar = _progress(n, "dp-sim", progress)
            try:
                run = sim.run(scenario, h5_path=tmp / "timeseries.h5", progress=bar)
            finally:
                if bar is not None:
                    bar.close()
            summary.update(run.stats)
            summary["settings"] = run.settings
            summary["timing"] = run.timing
        decays = [decay_test(sim, dof) for dof in opts["decay"]]
        if decays:
            summary["decay"] = {d.dof: d.to_dict() for d in decays}
        sweep = None
        if opts["sweep"]:
            base = replace(scenario, duration=opts["sweep_duration"], failures=scenario.failures)
            sweep = heading_sweep(sim, base, opts["sweep"])
            summary["sweep"] = {"headings_deg": list(map(float, sweep.headings_deg)), "stats": sweep.stats,
                                "drift_off_heading_deg": sweep.drift_off_heading_deg, "timing": sweep.timing}
        summary.setdefault("gains", sim.gains.to_dict())
        summary["notes"] = sim.notes
        from shipid import __version__

        summary["shipid_version"] = __version__
        write_dp_outputs(tmp, summary, run, decays, sweep, sim, opts.get("title") or f"{sim.vessel.name} — DP simulation")
        (tmp / "stats.json").write_text(json.dumps(_plain(summary), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    return summary

def run_pipeline(config: dict, base_dir: Path, out_dir: Path, source=None) -> dict:
    """Entry point for ``shipid run``: the ``[dp]`` section of a pipeline TOML."""
    section = config.get("dp")
    if not isinstance(section, dict):
        raise PipelineError("no [dp] section", column="dp", expected="a [dp] table")
    try:
        return run_dp(dict(section), base_dir, out_dir, progress=True, source=source)
    except InputError:
        raise

"""The simulator and the scenario of a DP study from its validated options ([dp] keys), for
:mod:`shipid.workflow.dp` (behind ``shipid dp-sim`` and ``shipid run``), which writes into the output folder
(atomically: a failed run leaves nothing):

- ``stats.json`` — the station-keeping statistics (``mean_R``, ``sigma_R``, ``max_R``, ``sigma_psi_deg``,
  ``drift_off``, ``mean_utilisation``, ``fuel_kg``, …), decay-test and sweep results, gains, settings,
  timing, shipid version;
- ``timeseries.h5`` — every output of the station-keeping run at the control step (streamed);
  ``timeseries.csv`` — the same at 1 s, with a units line;
- ``offset_heading.png/.svg`` (R and heading traces, as Serraris' Fig. 10), ``thrust.png/.svg``,
  ``decay.png/.svg``, ``sweep_polar.png/.svg`` and ``sweep.csv`` when asked, and ``report.html``.
"""
from __future__ import annotations

from pathlib import Path

from shipid.errors import PipelineError

__all__ = ["scenario_from_options", "simulator_from_options"]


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

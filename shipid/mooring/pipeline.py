"""The AHP-K study from its scenario file: the rig, lines, weather and loop (:class:`Study`) and Table 3
from a mode's log, for :mod:`shipid.workflow.mooring` (behind ``shipid mooring`` and ``shipid run``).

Every mode runs over the same weather sequence, logged at 1 Hz (as the paper's loggers); the workflow writes
into the output folder (atomically: a failed run leaves nothing):

- ``table3.csv`` — rows ``active``, ``ahpk``, ``dp`` (column ``mode``) with ``mdo_t``, ``cost_usd``,
  ``co2_t``, ``nox_kg``, ``max_offset_m``, ``thruster_active_s``, ``holds_until_wind_mps``,
  ``holds_until_hs_m``; ``table3_excluding_transitions.csv`` the same without the 300 s fades;
  ``table3_paper.csv`` the paper's own numbers beside ours;
- ``summary.json`` (tables, per-case statistics, settings, gains, timing, version);
- ``timeseries_<mode>.h5`` (1 Hz), ``cost_energy.png/.svg`` (Fig. 7 top), ``position.png/.svg`` (Fig. 7
  bottom), ``ahpk.png/.svg`` (Fig. 8), ``report.html``.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from shipid.errors import PipelineError
from shipid.mooring.scenario import validate_scenario

__all__ = ["PAPER_TABLE3", "COLUMNS", "Study", "build_study", "table3_row"]

#: Table 3 of Major et al. (AHP-K paper): their simulation of the same study
PAPER_TABLE3 = {
    "active": {"mdo_t": 0.0, "cost_usd": 0.0, "co2_t": 0.0, "nox_kg": 0.0, "max_offset_m": 150.78,
               "thruster_active_s": 0.0, "holds_until_wind_mps": 15.0, "holds_until_hs_m": 3.0},
    "ahpk": {"mdo_t": 0.96, "cost_usd": 502.0, "co2_t": 3.06, "nox_kg": 48.0, "max_offset_m": 11.52,
             "thruster_active_s": 2173.0, "holds_until_wind_mps": 25.0, "holds_until_hs_m": 7.0},
    "dp": {"mdo_t": 3.52, "cost_usd": 1830.0, "co2_t": 11.16, "nox_kg": 176.0, "max_offset_m": 38.84,
           "thruster_active_s": 7244.0, "holds_until_wind_mps": 20.0, "holds_until_hs_m": 6.0},
}
COLUMNS = ("mdo_t", "cost_usd", "co2_t", "nox_kg", "max_offset_m", "thruster_active_s", "holds_until_wind_mps",
           "holds_until_hs_m")
LOGGED = ("x", "y", "psi", "R", "thrust", "thrust_dir", "power", "thruster_on", "engaged", "gain", "T_max_line",
          "X_wind", "Y_wind", "X_drift", "Y_drift")


class Study:
    """The rig, lines, loads, weather and compiled loop of one scenario."""

    def __init__(self, opts: dict, base_dir, source=None):
        from shipid.environment import PaperWaveDrift, WIND_MODELS
        from shipid.environment.hull import resolve_hull
        from shipid.environment.weather import WeatherCase, WeatherSequence
        from shipid.mooring.costs import CostModel
        from shipid.mooring.lines import MooringLines, layout_from_dict
        from shipid.mooring.study import AhpkLoop, StudyOptions
        from shipid.simulate.plant import Plant, current_velocity_earth
        from shipid.vessel import load_vessel

        self.opts = opts
        base = Path(base_dir)
        self.rig_path = base / opts["rig"]
        self.vessel = load_vessel(self.rig_path)
        if not self.vessel.valid_at_low_speed:
            raise PipelineError("the rig's model is not valid at low speed", file=source, column="rig",
                                expected="a vessel file fitted with a model valid at U → 0 (lagrangian)")
        self.plant = Plant(self.vessel, roll=False, source=self.rig_path)
        if self.plant.ndof != 3:
            raise PipelineError("the rig's model is not 3 DOF", file=source, column="rig", expected="surge, sway, yaw")
        self.layout = layout_from_dict(opts["layout"], file=source)
        self.lines = MooringLines(self.layout)
        hull = resolve_hull(self.vessel.particulars)
        wind = WIND_MODELS[opts["wind_model"]].from_hull(hull)
        drift = PaperWaveDrift.from_hull(hull, g=float(self.vessel.particulars.g or 9.81))
        r2 = opts["drift_reflection"]
        thrusters = thruster_layout = None
        if opts["thruster"] != "perfect":
            from shipid.thrusters import load_thrusters
            from shipid.thrusters.timedomain import ThrusterSystem

            thruster_layout = load_thrusters(base / opts["thruster"])
            thrusters = ThrusterSystem.from_layout(thruster_layout, rho=float(self.vessel.particulars.rho))
        self.cost = CostModel(power_law=opts["power_law"], efficiency=opts["efficiency"],
                              energy_density=opts["energy_density"] * 1e6, price=opts["price"],
                              co2_per_t=opts["co2_per_t"], nox_kg_per_t=opts["nox_kg_per_t"])
        self.options = StudyOptions(dt=opts["dt"], engage_offset=opts["engage_offset"],
                                    disengage_offset=opts["disengage_offset"], gain_ramp=opts["gain_ramp"],
                                    thrust_max=opts["thruster_units"] * self.cost.bollard_thrust,
                                    watch_circle=opts["watch_circle"])
        self.loop = AhpkLoop(self.plant, self.lines, wind.unit, lambda th: r2 * drift.unit(th), self.cost, self.options,
                             thrusters=thrusters, layout=thruster_layout)
        scale = opts["duration_scale"]
        cases = tuple(WeatherCase(hs=c["hs"], wind=c["wind"], duration=c["duration"] * scale, tp=c["tp"],
                                  wind_dir_deg=c["wind_dir"], wave_dir_deg=c["wave_dir"], gamma=c["gamma"], label=c["label"])
                      for c in opts["weather"])
        self.weather = WeatherSequence(cases, transition=opts["transition"], n_components=opts["components"],
                                       seed=opts["seed"])
        self.current = current_velocity_earth(opts["current"], np.radians(opts["current_dir"]))

    def inputs(self, k0, k1):
        t = (k0 + np.arange(k1 - k0)) * self.options.dt
        hs2_out, hs2_in = self.weather.drift_hs2(t)
        dir_out, dir_in = self.weather.wave_directions(t)
        return np.vstack([self.weather.wind(t), self.weather.wind_direction(t), hs2_out, dir_out, hs2_in, dir_in])

    def run(self, mode: str, h5_path=None, progress=None):
        """Run ``mode`` over the whole sequence; returns (1 Hz log as a SimulationResult, timing)."""
        from shipid.simulate.engine import Decimated, HDF5Sink, MemorySink

        system = self.loop.system
        n_steps = int(round(self.weather.duration / self.options.dt))
        memory = MemorySink(system.output_names, system.output_units)
        sinks = [Decimated(memory, self.cost.log_interval)]
        h5 = None
        if h5_path is not None:
            h5 = HDF5Sink(h5_path, system.output_names, system.output_units, {"mode": mode}, dtype="f4")
            sinks.append(Decimated(h5, self.cost.log_interval))
        t0 = time.perf_counter()
        try:
            system.run(self.loop.initial_state(), n_steps, self.inputs, self.loop.params(mode, self.current), 6000,
                       sinks, progress=progress)
        except BaseException:
            if h5 is not None:
                h5.abort()
            raise
        wall = time.perf_counter() - t0
        if h5 is not None:
            h5.close()
        timing = {"steps": n_steps, "wall_s": wall, "simulated_s": n_steps * self.options.dt,
                  "real_time_factor": n_steps * self.options.dt / wall if wall > 0 else None,
                  "us_per_step": 1e6 * wall / n_steps, "compiled": system.is_compiled}
        return memory.result({"mode": mode}), timing


def build_study(opts: dict, base_dir, source=None) -> Study:
    return Study(validate_scenario(opts, file=source), base_dir, source)


def table3_row(study: Study, log, exclude_transitions: bool = False) -> tuple[dict, list]:
    """One row of Table 3 from a mode's 1 Hz log, and the per-case statistics."""
    t, R = log.t, log["R"]
    mask = ~study.weather.in_transition(t) if exclude_transitions else np.ones_like(t, bool)
    energy = study.cost.energy(t, log["power"], mask)
    row = study.cost.account(energy)
    row["max_offset_m"] = float(R[mask].max())
    row["thruster_active_s"] = float((log["thruster_on"][mask] > 0.5).sum() * study.cost.log_interval)
    cases, held = [], True
    last_wind = last_hs = 0.0
    for case, a, b in study.weather.case_windows(exclude_transitions=True):
        sel = (t >= a) & (t < b)
        peak = float(R[sel].max()) if sel.any() else float("nan")
        ok = bool(peak <= study.options.watch_circle)
        cases.append({"case": case.label, "hs_m": case.hs, "wind_mps": case.wind, "max_offset_m": peak,
                      "mean_offset_m": float(R[sel].mean()) if sel.any() else None, "held": ok,
                      "thruster_active_s": float((log["thruster_on"][sel] > 0.5).sum() * study.cost.log_interval),
                      "max_line_tension_kN": float(log["T_max_line"][sel].max() / 1e3) if sel.any() else None})
        if held and ok:
            last_wind, last_hs = case.wind, case.hs
        held = held and ok
    row["holds_until_wind_mps"], row["holds_until_hs_m"] = last_wind, last_hs
    return row, cases

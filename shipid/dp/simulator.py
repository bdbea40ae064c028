"""A DP simulator for one vessel file and thruster layout: builds (and caches) the compiled loop per
scenario structure and runs scenarios, streaming their outputs.

    sim = DPSimulator.from_files("models/x.vessel.json", "pipelines/x_thrusters.toml")
    run = sim.run(DPScenario(wind_speed=15, hs=3, current_speed=0.5, duration=3 * 3600))
    run.stats["sigma_R"], run.result.to_pandas()

The vessel's identified model gives the hull forces (current included, at the relative velocity);
wind and mean wave drift use the same load models as the capability pipeline (``wind`` = dnv | blocks
| coefficients, ``drift`` = paper | dnv), hull data from the vessel file and the layout's ``[hull]``.
A model that is not valid at low speed (an Abkowitz expansion about U0) is refused unless ``force``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from shipid.control.pid import rule_of_thumb_gains
from shipid.dp.loop import DPLoop, LoopOptions
from shipid.dp.scenario import DPScenario, ScenarioSignals
from shipid.dp.stats import DEFAULT_SFOC, StationKeepingStats
from shipid.errors import InputError
from shipid.simulate.engine import HDF5Sink, MemorySink
from shipid.simulate.plant import Plant, current_velocity_earth
from shipid.thrusters.capacity import max_force_per_dof

__all__ = ["DPOptions", "DPSimulator", "DPRun", "max_force_per_dof"]


@dataclass
class DPOptions:
    """Settings of the simulator (defaults: the paper's rules of thumb and typical values)."""

    dt: float = 0.1
    excursion: float = 10.0                  # m, allowed horizontal excursion R_max for the gains
    heading_excursion_deg: float = 5.0
    stiffness_fraction: float = 0.6          # F_max reached at 60 % of R_max (eq. 10)
    damping_fraction: float = 0.6            # 60 % of critical (eq. 11)
    integral: bool = True
    gains: dict | None = None                # explicit {"P": [..3], "D": [..3], "I": [..3]}
    observer: str = "passive"                # passive | ekf
    wind_feed_forward: bool = True
    demand_filter_time: float = 0.0          # s, first-order filter on the thrust demand (0: none)
    wind: str = "dnv"                        # wind load model, as capability
    drift: str = "paper"                     # mean drift formula, as capability: paper | dnv
    thruster_effects: bool = True            # current, hull and thruster–thruster interaction
    hull_loss: float | None = None           # None: the layout's hull_loss, else 0.96 (4 %)
    azimuth_rate_deg_s: float = 12.0         # 360° in 30 s
    azimuth_reverse: bool = True             # azimuths run astern rather than slew half a turn
    thrust_rate: float | None = None         # fraction of T_max per s (None: the thruster system's default)
    sfoc: float = DEFAULT_SFOC               # g/kWh
    transient: float | None = None           # s excluded from the statistics (None: min(600, duration/5))
    drift_off_factor: float = 5.0            # drift-off at R > factor · excursion (or heading error > factor · heading excursion)
    warm_start: bool = True                  # start on station in the mean load
    roll: bool | None = None                 # integrate roll when the vessel has it
    chunk: int = 6000
    force: bool = False                      # run a model not valid at low speed anyway
    rao: object = None                       # an RAO table (shipid.environment.rao) or None: the simple model
    allocation: dict | None = None           # options of the time-domain allocation (shipid.thrusters.allocation_td)


@dataclass
class DPRun:
    """What one run gives: ``stats`` (dict), decimated ``traces``, settings, and the full result when kept."""

    stats: dict
    traces: dict
    settings: dict
    result: object = None
    timing: dict = field(default_factory=dict)


class DPSimulator:
    """Plant + thrusters + loads + gains for one vessel and layout; :meth:`run` a :class:`DPScenario`."""

    def __init__(self, vessel, layout, hull=None, options: DPOptions | None = None, source=None):
        from shipid.environment.hull import resolve_hull

        self.options = opts = options or DPOptions()
        self.vessel, self.layout, self.source = vessel, layout, source
        if not vessel.valid_at_low_speed and not opts.force:
            raise InputError(
                f"the {vessel.model_kind} model of this vessel file is not valid at low speed (its validity envelope "
                "excludes U → 0: a Taylor expansion about the service speed divides by U), so its forces at DP speeds "
                "would be extrapolation", file=source, column="envelope.valid_at_low_speed",
                expected="a vessel file whose model is valid at U → 0 (e.g. the lagrangian fit), or --force to run it anyway")
        self.hull = hull if hull is not None else resolve_hull(vessel.particulars, layout.hull, layout.source)
        self.plant = Plant(vessel, roll=opts.roll, source=source)
        self._wind_model()                       # a missing hull quantity is named before anything runs
        self.thrusters = self._thruster_system()
        F_max = max_force_per_dof(layout)
        given = opts.gains or {}
        mass = np.diag(self.plant.horizontal_mass)
        self.gains = rule_of_thumb_gains(mass, F_max, opts.excursion, np.deg2rad(opts.heading_excursion_deg),
                                         opts.stiffness_fraction, opts.damping_fraction, opts.integral,
                                         given.get("P"), given.get("D"), given.get("I"))
        self._loops = {}
        self.notes = list(getattr(self.thrusters, "notes", []))

    @classmethod
    def from_files(cls, vessel_path, thrusters_path, options: DPOptions | None = None):
        from shipid.thrusters import load_thrusters
        from shipid.vessel import load_vessel

        return cls(load_vessel(vessel_path), load_thrusters(thrusters_path), options=options, source=vessel_path)

    def _thruster_system(self):
        from shipid.thrusters.timedomain import ThrusterSystem

        opts = self.options
        kw = {"rho": float(self.vessel.particulars.rho), "azimuth_rate_deg_s": opts.azimuth_rate_deg_s,
              "azimuth_reverse": opts.azimuth_reverse,
              "current_interaction": opts.thruster_effects, "thruster_interaction": opts.thruster_effects}
        if opts.thrust_rate is not None:
            kw["thrust_rate"] = opts.thrust_rate
        if opts.allocation:
            kw.update(opts.allocation)
        if opts.hull_loss is not None:
            kw["hull_loss"] = opts.hull_loss
        elif not opts.thruster_effects:
            kw["hull_loss"] = 1.0
        return ThrusterSystem.from_layout(self.layout, **kw)

    # --- environment -----------------------------------------------------------------------------
    def load_models(self, scenario: DPScenario):
        """(wind unit load θ -> [X, Y, N] per (m/s)², mean drift θ -> [X, Y, N] or None) for the scenario."""
        g = float(self.vessel.particulars.g or 9.81)
        wind = self._wind_model()
        drift = None
        if scenario.hs > 0:
            model = self._drift_model(g)
            hs, tp = float(scenario.hs), float(scenario.peak_period(g))
            drift = lambda th: model.load(th, np.full(np.shape(th), hs), np.full(np.shape(th), tp))  # noqa: E731
        return wind.unit, drift

    def _wind_model(self):
        from shipid.environment import WIND_MODELS

        if self.options.wind not in WIND_MODELS:
            raise InputError(f"unknown wind model '{self.options.wind}'", column="wind", expected=" | ".join(WIND_MODELS))
        return WIND_MODELS[self.options.wind].from_hull(self.hull)

    def _drift_model(self, g):
        from shipid.environment import DnvWaveDrift, PaperWaveDrift

        if self.options.drift == "paper":
            return PaperWaveDrift.from_hull(self.hull, g=g)
        if self.options.drift == "dnv":
            return DnvWaveDrift.from_hull(self.hull, g=g)
        raise InputError(f"unknown drift formula '{self.options.drift}'", column="drift", expected="paper | dnv")

    def mean_load(self, scenario: DPScenario) -> np.ndarray:
        """Mean environmental load [X, Y, N] (body frame) at the set-point: wind, mean drift, current."""
        wind, drift = self.load_models(scenario)
        tau = scenario.wind_speed**2 * np.asarray(wind(np.deg2rad(scenario.wind_dir_deg)), float)
        if drift is not None:
            tau = tau + np.asarray(drift(np.deg2rad(scenario.wave_dir_deg)), float)
        if scenario.current_speed > 0:
            th = np.deg2rad(scenario.current_dir_deg)
            nu_r = np.array([scenario.current_speed * np.cos(th), scenario.current_speed * np.sin(th), 0.0, 0.0])
            f = self.vessel.forces(nu_r)
            tau = tau + f[[0, 1, 3]]
        return tau

    # --- runs ------------------------------------------------------------------------------------
    def loop(self, scenario: DPScenario, known=frozenset()) -> DPLoop:
        """The compiled loop for the scenario's structure and the failures the allocation knows of (cached
        by sea state and failure set)."""
        known = frozenset(known)
        key = (scenario.hs, scenario.peak_period(), known)
        loop = self._loops.get(key)
        if loop is None:
            opts = self.options
            wind, drift = self.load_models(scenario)
            from shipid.control.observers import ObserverSettings

            tp = scenario.peak_period()
            obs = ObserverSettings(wave_frequency=2 * np.pi / tp if tp else 0.8,
                                   position_noise=max(scenario.position_noise, 1e-3),
                                   heading_noise=max(np.deg2rad(scenario.heading_noise_deg), 1e-5))
            lopts = LoopOptions(dt=opts.dt, observer=opts.observer, observer_settings=obs,
                                wind_feed_forward=opts.wind_feed_forward, known_failed=known,
                                demand_filter_time=opts.demand_filter_time)
            z_wind = float(self.hull.values.get("z_lateral_wind", 0.0) or 0.0)
            loop = self._loops[key] = DPLoop(self.plant, self.thrusters, wind, drift, self.gains, lopts, wind_height=z_wind)
        return loop

    def _segments(self, scenario: DPScenario, n_steps: int) -> list:
        """[(first step, loop)]: the intact allocation, then from each aware failure's step the loop whose
        allocation leaves out every failure known by then."""
        times = sorted({int(np.ceil(f.time / self.options.dt - 1e-9)) for f in scenario.failures if f.aware})
        out = [(0, self.loop(scenario, frozenset(f.name for f in scenario.failures if f.aware and f.time <= 0)))]
        for k in times:
            if 0 < k < n_steps:
                known = frozenset(f.name for f in scenario.failures
                                  if f.aware and int(np.ceil(f.time / self.options.dt - 1e-9)) <= k)
                out.append((k, self.loop(scenario, known)))
        return out

    def _rao(self):
        if self.options.rao is not None:
            return self.options.rao
        from shipid.environment.rao import SimpleRAO

        p = self.vessel.particulars
        # a ship's yaw radius of gyration about 0.25 L (added inertia included), not the box of water
        return SimpleRAO(float(p.L), float(p.B), float(p.T), r_z=0.25 * float(p.L))

    def params(self, scenario: DPScenario) -> np.ndarray:
        vc = current_velocity_earth(scenario.current_speed, scenario.earth_direction(scenario.current_dir_deg))
        return np.array([vc[0], vc[1], scenario.earth_direction(scenario.wind_dir_deg),
                         scenario.earth_direction(scenario.wave_dir_deg), scenario.setpoint_xy[0], scenario.setpoint_xy[1],
                         scenario.heading])

    def run(self, scenario: DPScenario, h5_path=None, keep: bool = False, progress=None, stop_on_drift_off=True) -> DPRun:
        """Run one scenario.  ``h5_path``: stream every output to this HDF5 file; ``keep``: also keep the
        full result in memory (``run.result``)."""
        opts = self.options
        n_steps = int(round(scenario.duration / opts.dt))
        t0 = time.perf_counter()
        segments = self._segments(scenario, n_steps)     # [(first step, loop)], a new one per failure learnt
        loop = segments[0][1]
        t_build = time.perf_counter() - t0
        signals = ScenarioSignals(scenario, tuple(self.thrusters.names), opts.dt, self._rao(), roll=self.plant.ndof == 4)
        offset = np.array([scenario.offset[0], scenario.offset[1], np.deg2rad(scenario.offset[2])])
        sp = np.array([scenario.setpoint_xy[0], scenario.setpoint_xy[1], scenario.heading])
        tau_env = self.mean_load(scenario) if opts.warm_start else None
        x0 = loop.initial_state(sp, offset, tau_env, scenario.wind_speed, np.deg2rad(scenario.wind_dir_deg))
        transient = opts.transient if opts.transient is not None else min(600.0, scenario.duration / 5.0)
        system = loop.system
        stats = StationKeepingStats(system.output_names, opts.dt, self.thrusters.names, transient,
                                    opts.drift_off_factor * opts.excursion,
                                    np.deg2rad(opts.drift_off_factor * opts.heading_excursion_deg), opts.sfoc,
                                    decimate=max(1, int(round(1.0 / opts.dt))), stop_on_drift_off=stop_on_drift_off,
                                    azimuths=[t.name for t in self.layout.thrusters if t.kind == "azimuth"])
        sinks = [stats]
        settings = self.settings(scenario, transient)
        h5 = None
        if h5_path is not None:
            h5 = HDF5Sink(h5_path, system.output_names, system.output_units, settings, dtype="f4")
            sinks.append(h5)
        mem = MemorySink(system.output_names, system.output_units) if keep else None
        if mem is not None:
            sinks.append(mem)
        t1 = time.perf_counter()
        x, steps = x0, 0
        try:
            for i, (k0, seg) in enumerate(segments):
                k1 = segments[i + 1][0] if i + 1 < len(segments) else n_steps
                shifted = (lambda a, b, k0=k0: signals(a + k0, b + k0))
                x = seg.system.run(x, k1 - k0, shifted, self.params(scenario), opts.chunk, sinks, t0=k0 * opts.dt,
                                   progress=progress, stop=stats.stop)
                steps += seg.system.last_step_count
                if seg.system.last_step_count < k1 - k0:
                    break
        except BaseException:
            if h5 is not None:
                h5.abort()
            raise
        t_run = time.perf_counter() - t1
        summary = stats.summary()
        summary["drift_off"] = bool(summary["drift_off"])
        simulated = steps * opts.dt
        timing = {"build_s": t_build, "run_s": t_run, "steps": steps, "us_per_step": 1e6 * t_run / max(steps, 1),
                  "real_time_factor": simulated / t_run if t_run > 0 else None, "n_instructions": system.n_instructions,
                  "compiled": all(seg.system.is_compiled for _, seg in segments), "loops": len(segments)}
        settings["timing"] = timing
        if h5 is not None:
            h5.set_settings({**settings, "stats": summary})
            h5.close()
        return DPRun(summary, stats.traces(), settings, mem.result(settings) if mem else None, timing)

    def settings(self, scenario: DPScenario, transient: float) -> dict:
        from shipid import __version__

        opts = self.options
        return {"scenario": scenario.to_dict(), "options": {k: (v if not hasattr(v, "transfer") else type(v).__name__)
                                                              for k, v in opts.__dict__.items()},
                "gains": self.gains.to_dict(), "vessel": self.vessel.name, "vessel_file": str(self.source) if self.source else None,
                "model": self.vessel.model_kind, "thrusters": self.layout.source, "thruster_names": list(self.thrusters.names),
                "plant_dofs": self.plant.ndof, "transient_s": transient, "notes": self.notes, "shipid_version": __version__}

    def with_options(self, **changes) -> "DPSimulator":
        return DPSimulator(self.vessel, self.layout, self.hull, replace(self.options, **changes), self.source)

    def decay_variant(self) -> "DPSimulator":
        """The same simulator without the integral term (cached): what decay tests analyse."""
        if getattr(self, "_decay", None) is None:
            self._decay = self.with_options(integral=False)
        return self._decay

"""DP studies on top of :class:`~shipid.dp.simulator.DPSimulator`: decay tests, station keeping and the
heading sweep of Serraris (2009).

- :func:`decay_test`: calm water, released from an offset in surge, sway or yaw; the response
  non-dimensionalised by the natural period T_P = 2π√((M + a)/P) (the paper's Fig. 2), with the period
  and damping ratio fitted to the response and compared with the linearised loop
  (M + a) q̈ + (D + d_hull) q̇ + P q = 0.
- :func:`heading_sweep`: the environment fixed in the earth frame, the set-point heading stepped away
  from it (the paper's Fig. 11: σ(R) and σ(ψ) against the set-point heading), with the first heading
  at which the vessel drifts off or saturates persistently.
- :func:`heading_sweep_tasks`: the same sweep from the validated ``[dp]`` options, each heading one task of
  plain data (:func:`heading_task`) run through :func:`shipid.execute.run_tasks`, so it runs in-process, on
  local processes or on a Dask cluster with the same bits, and resumes from its study store.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from shipid.dp.scenario import DPScenario

__all__ = ["decay_test", "DecayResult", "heading_sweep", "SweepResult", "DECAY_DOFS", "heading_task",
           "heading_sweep_tasks", "share_simulator"]

DECAY_DOFS = {"surge": 0, "sway": 1, "yaw": 2}


@dataclass
class DecayResult:
    dof: str
    t: np.ndarray                    # s
    response: np.ndarray             # offset in the DOF (m or rad), body axes of the set-point
    thrust: np.ndarray               # delivered force or moment in that DOF (N, N·m)
    amplitude: float
    predicted: dict                  # natural_period_s, damping_ratio, damped_period_s of the linearised loop
    measured: dict                   # the same, fitted to the response
    force_max: float                 # the thrusters' largest force in that DOF (the paper's N·T_ow)

    def to_dict(self) -> dict:
        return {"dof": self.dof, "amplitude": self.amplitude, "predicted": self.predicted, "measured": self.measured,
                "force_max": self.force_max}


def _fit_decay(t, q, q0, omega_guess, zeta_guess):
    """Fit q(t) = q0·e^(−ζωt)(cos ω_d t + ζω/ω_d sin ω_d t) (release from rest, ζ < 1) or its
    overdamped counterpart; returns (ω_n, ζ)."""
    from scipy.optimize import least_squares

    def model(params):
        w, z = params
        if z < 1.0:
            wd = w * np.sqrt(1 - z * z)
            return q0 * np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))
        z = max(z, 1.0 + 1e-6)
        r1, r2 = -w * (z - np.sqrt(z * z - 1)), -w * (z + np.sqrt(z * z - 1))
        return q0 * (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r2 - r1)

    fit = least_squares(lambda p: model(p) - q, x0=[omega_guess, min(max(zeta_guess, 0.05), 0.95)],
                        bounds=([1e-4, 0.0], [10.0, 3.0]), x_scale=[omega_guess, 0.5])
    return float(fit.x[0]), float(fit.x[1])


def decay_test(sim, dof: str, amplitude: float | None = None, periods: float = 2.5) -> DecayResult:
    """Release the vessel from an offset ``amplitude`` (m, or deg for yaw; default 40 % of the allowed
    excursion) in ``dof`` in calm water with a perfect position reference, and analyse the decay.

    As in the paper, the decay test analyses P and D: the integral term is off.  The thrusters start
    set for the controller's demand at the offset.  The prediction is the linear loop with instant
    thrust; thrust and azimuth rate limits slow the real loop and lower its damping (the fitted values
    show by how much)."""
    if dof not in DECAY_DOFS:
        raise ValueError(f"decay test dof must be one of {', '.join(DECAY_DOFS)}")
    if sim.options.integral:
        sim = sim.decay_variant()
    k = DECAY_DOFS[dof]
    g = sim.gains
    opts = sim.options
    if amplitude is None:
        amplitude = 0.4 * (opts.excursion if k < 2 else opts.heading_excursion_deg)
    T_P = float(g.natural_period[k])
    D = sim.plant.linear_damping()
    idx = [0, 1, 2] if sim.plant.ndof == 3 else [0, 1, 3]
    d_hull = float(D[idx[k], idx[k]])
    m = float(g.mass[k])
    zeta = (float(g.D[k]) + d_hull) / (2 * np.sqrt(m * g.P[k]))
    wn = 2 * np.pi / T_P
    predicted = {"natural_period_s": T_P, "damping_ratio": zeta,
                 "damped_period_s": T_P / np.sqrt(1 - zeta**2) if zeta < 1 else None,
                 "controller_damping_ratio": float(g.damping_ratio[k]), "hull_damping": d_hull}
    offset = [0.0, 0.0, 0.0]
    offset[k] = amplitude
    scenario = DPScenario(duration=periods * T_P, position_noise=0.0, heading_noise_deg=0.0, gusts=None,
                          offset=tuple(offset))
    run = sim.run(scenario, keep=True, stop_on_drift_off=False)
    res = run.result
    t = res.t
    if k == 0:
        q, thrust = res["x"], res["X_thr"]
    elif k == 1:
        q, thrust = res["y"], res["Y_thr"]
    else:
        q, thrust = np.rad2deg(res["psi"]), res["N_thr"]
    w_fit, z_fit = _fit_decay(t, q, amplitude, wn, zeta)
    measured = {"natural_period_s": 2 * np.pi / w_fit, "damping_ratio": z_fit,
                "damped_period_s": 2 * np.pi / (w_fit * np.sqrt(1 - z_fit**2)) if z_fit < 1 else None,
                "overshoot": float(-q.min() / amplitude) if amplitude > 0 else None}
    from shipid.dp.simulator import max_force_per_dof

    return DecayResult(dof, t, q, thrust, float(amplitude), predicted, measured, float(max_force_per_dof(sim.layout)[k]))


@dataclass
class SweepResult:
    headings_deg: np.ndarray
    stats: list                       # one stats dict per heading
    drift_off_heading_deg: float | None
    timing: dict
    failures: list = field(default_factory=list)    # headings whose run failed (plain dicts), left out above

    def table(self):
        import pandas as pd

        rows = []
        for h, s in zip(self.headings_deg, self.stats):
            rows.append({"heading_deg": h, **{k: s.get(k) for k in ("mean_R", "sigma_R", "max_R", "sigma_psi_deg",
                                                                      "max_abs_psi_deg", "mean_utilisation", "fuel_kg",
                                                                      "saturated_fraction", "drift_off", "persistent_saturation")}})
        return pd.DataFrame(rows)


def _rotated(base: DPScenario, heading: float) -> DPScenario:
    """The base scenario's environment (fixed in the earth frame) seen from set-point heading ``heading``."""
    turn = heading - base.heading_deg
    return replace(base, heading_deg=heading, wind_dir_deg=base.wind_dir_deg - turn,
                   current_dir_deg=base.current_dir_deg - turn, wave_dir_deg=base.wave_dir_deg - turn)


def heading_sweep(sim, base: DPScenario, headings_deg, progress=None) -> SweepResult:
    """Run ``base`` at each set-point heading (deg), the environment fixed in the earth frame."""
    headings = np.asarray(list(headings_deg), float)
    t0 = time.perf_counter()
    stats, simulated = [], 0.0
    for h in headings:
        run = sim.run(_rotated(base, float(h)))
        stats.append(run.stats)
        simulated += run.timing["steps"] * sim.options.dt
        if progress is not None:
            progress.update(1)
    wall = time.perf_counter() - t0
    off = [h for h, s in zip(headings, stats) if s["drift_off"] or s["persistent_saturation"]]
    timing = {"wall_s": wall, "simulated_s": simulated, "real_time_factor": simulated / wall if wall > 0 else None}
    return SweepResult(headings, stats, float(min(off, key=lambda h: abs(h - base.heading_deg))) if off else None, timing)


_SIMULATORS: dict = {}          # per process: task_key of (options, base_dir, input file hashes) -> DPSimulator


def _simulator_key(opts: dict, base_dir: str, files: dict | None) -> str:
    """The cache key of a simulator: its options, folder and the SHA-256 of the files it reads, so that a
    process that built one (a long-lived Dask worker, a forked pool) never reuses it after a file changed."""
    from shipid.execute import task_key

    files = _input_hashes(opts, base_dir) if files is None else files
    return task_key({"options": opts, "base_dir": base_dir, "files": files})


def _simulator(opts: dict, base_dir: str, files: dict | None = None):
    """The simulator of ``opts`` (plain options, see :func:`_plain_options`) in this process, built once per
    options and input files (a sweep's headings share it, and its compiled loops).  ``files``: the input
    hashes (:func:`_input_hashes`) when the caller has them."""
    from shipid.dp.pipeline import simulator_from_options

    key = _simulator_key(opts, base_dir, files)
    sim = _SIMULATORS.get(key)
    if sim is None:
        if len(_SIMULATORS) >= 4:             # a worker serving many studies keeps the last few only
            _SIMULATORS.pop(next(iter(_SIMULATORS)))
        sim = _SIMULATORS[key] = simulator_from_options(opts, base_dir)
    return sim


def share_simulator(opts: dict, base_dir, sim) -> None:
    """Let the heading tasks of this process (and of workers forked from it) use ``sim``, already built from
    ``opts`` and the files as they are now, instead of building their own."""
    plain_opts, base_dir = _plain_options(opts), str(base_dir)
    _SIMULATORS[_simulator_key(plain_opts, base_dir, None)] = sim


def heading_task(task: dict) -> dict:
    """One heading of a sweep, from plain data: ``task`` = {"options": validated [dp] options, "base_dir": str,
    "heading": set-point heading (deg), "duration": s, "seed": int, optional "files": the input hashes}.
    Returns {"stats": the run's statistics (plain data, lengths in m, angles in deg), "steps": control steps
    simulated, "wall_s": the simulation's wall time in the process that ran it}.  Everything random comes from the task's seed, so the bits of the
    statistics do not depend on the process it runs in."""
    from shipid.dp.pipeline import scenario_from_options
    from shipid.execute import single_threaded_blas

    opts, base_dir = task["options"], task["base_dir"]
    sim = _simulator(opts, base_dir, task.get("files"))
    base = scenario_from_options({**opts, "duration": float(task["duration"]), "seed": int(task["seed"])},
                                 sim.thrusters.names)
    t0 = time.perf_counter()
    with single_threaded_blas():
        run = sim.run(_rotated(base, float(task["heading"])))
    return {"stats": run.stats, "steps": int(run.timing["steps"]), "wall_s": time.perf_counter() - t0}


def _plain_options(opts: dict) -> dict:
    """The validated options as JSON-able plain data (tuples as lists), the same in every process."""
    import json

    from shipid.atomic import plain

    keep = {k: v for k, v in opts.items() if k not in _NOT_IN_A_HEADING_RUN}
    return json.loads(json.dumps(plain(keep), sort_keys=True))


# options that do not change a heading's run: left out of the task (and so of its key)
_NOT_IN_A_HEADING_RUN = ("title", "decay", "station_keeping", "sweep", "sweep_duration", "duration")


def heading_sweep_tasks(opts: dict, base_dir, headings_deg, duration: float, *, seed=None, scheduler=None,
                        jobs=None, store=None, progress: bool = False, retries: int = 2) -> SweepResult:
    """The heading sweep of the validated ``[dp]`` options ``opts`` (paths relative to ``base_dir``): one
    :func:`heading_task` per set-point heading (deg), each ``duration`` s long with the options' seed (or
    ``seed``), run by :func:`shipid.execute.run_tasks` (``scheduler`` / ``jobs``; finished headings kept in
    ``store`` as they finish).  A heading that fails is left out and listed in ``failures``; when all fail
    :class:`shipid.execute.TaskError` is raised."""
    from shipid.execute import TaskFailure, failures_of, run_tasks, task_key

    plain_opts = _plain_options(opts)
    base_dir = str(base_dir)
    seed = int(plain_opts.get("seed", 0) if seed is None else seed)
    headings = [float(h) for h in headings_deg]
    files = _input_hashes(plain_opts, base_dir)          # the workers' simulators are keyed on them too
    tasks = [{"options": plain_opts, "base_dir": base_dir, "heading": h, "duration": float(duration), "seed": seed,
              "files": files} for h in headings]
    keys = labels = None
    if store is not None:
        study = task_key({"options": plain_opts, "files": files, "code": _code_hash(), "stage": "dp heading sweep/1"})
        keys = [task_key({"study": study, "heading": repr(h), "duration": repr(float(duration)), "seed": seed})
                for h in headings]
    labels = [{"stage": "dp heading sweep", "heading_deg": h, "duration_s": float(duration), "seed": seed}
              for h in headings]
    t0 = time.perf_counter()
    results = run_tasks(heading_task, tasks, scheduler=scheduler, jobs=jobs, store=store, keys=keys, labels=labels,
                        progress=progress, desc="headings", retries=retries)
    wall = time.perf_counter() - t0
    ok = [(h, r) for h, r in zip(headings, results) if not isinstance(r, TaskFailure)]
    if headings and not ok:
        from shipid.execute import TaskError

        lost = [r for r in results if isinstance(r, TaskFailure)]
        raise TaskError(f"every one of the {len(headings)} headings of the sweep failed; first: {lost[0].error}", lost)
    dt = float(plain_opts.get("dt", 0.1))
    simulated = sum(r["steps"] for _, r in ok) * dt
    stats = [r["stats"] for _, r in ok]
    hs = np.asarray([h for h, _ in ok], float)
    off = [h for h, s in zip(hs, stats) if s["drift_off"] or s["persistent_saturation"]]
    ref = float(plain_opts.get("heading", 0.0))
    # task_wall_s: the simulations' own wall time summed over headings (a stored heading counts what it took
    # when it ran); wall_s against it is what running them cost beyond the simulations
    timing = {"wall_s": wall, "simulated_s": simulated, "real_time_factor": simulated / wall if wall > 0 else None,
              "task_wall_s": sum(float(r.get("wall_s", 0.0)) for _, r in ok)}
    return SweepResult(hs, stats, float(min(off, key=lambda h: abs(h - ref))) if off else None, timing,
                       failures_of(results))


def _input_hashes(opts: dict, base_dir: str) -> dict:
    """SHA-256 of the files a sweep reads (vessel, thrusters, RAO table): a changed file is recomputed."""
    import hashlib
    from pathlib import Path

    out = {}
    for role in ("vessel", "thrusters", "rao"):
        if opts.get(role):
            path = Path(base_dir) / opts[role]
            try:
                out[role] = hashlib.sha256(path.read_bytes()).hexdigest()
            except OSError:
                out[role] = None
    return out


def _code_hash() -> str:
    """The shipid version and the hash of the code a DP run's numbers come from: a resumed sweep never mixes
    results of two versions."""
    import hashlib
    from pathlib import Path

    import shipid

    root = Path(shipid.__file__).resolve().parent
    h = hashlib.sha256(shipid.__version__.encode())
    for part in ("dp", "simulate", "thrusters", "environment", "control", "models"):
        for path in sorted((root / part).glob("*.py")):
            h.update(path.read_bytes())
    h.update((root / "vessel.py").read_bytes())
    return h.hexdigest()

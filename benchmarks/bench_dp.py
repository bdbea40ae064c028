"""DP simulation speed: real-time factors, µs per step and per allocation, memory, and the side-by-side
with Fossen's PythonVehicleSimulator (PVS) on its supply-vessel DP scenario.

    PYTHONPATH=. python benchmarks/bench_dp.py [--pvs PATH_TO_PVS_REPO] [--hours 3]

1. A 3-hour station-keeping run of the bundled container (in casadi's virtual machine; compiled the
   first time, with the compile in the wall time; compiled from the cache) (passive observer, allocation with forbidden
   zones, thruster effects, JONSWAP waves with slow drift and wave-frequency motion, gusts) at a 0.1 s
   step, streamed to HDF5: wall time, real-time factor, µs per step, peak memory.
2. The same with the EKF.
3. A heading sweep (9 headings × 1 h): aggregate real-time factor.
4. µs per allocation: the compiled allocation alone over 10⁵ random demands (mapaccum), and per call
   from Python (what a modelling layer with per-call overhead would pay at best).
5. PVS's supply vessel scenario (linear 3-DOF M, D; current 0.5 m/s towards 20°; set-point (4 m, 4 m,
   50°); its pole-placement PID gains; dt 0.02 s; 3 h): PVS's own functions in a tight loop (timed on a
   part of the run and reported per step) against shipid's compiled loop with the same model, gains and
   layout (shipid allocates with saturation instead of a pseudo-inverse).  The PVS row is skipped with a
   message when its repository is absent (bring it with the search tool's fetch, never vendor it).
The main figures go to benchmarks/results.json (``record("dp", ...)``, see results.py).
"""
from __future__ import annotations

import argparse
import math
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from results import record  # noqa: E402

PVS_DEFAULT = Path("/work/.mirror/cybergalactic+PythonVehicleSimulator/repo")


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def station_keeping(hours: float, observer: str = "passive", label: str = ""):
    from shipid.dp import DPOptions, DPScenario, DPSimulator

    sim = DPSimulator.from_files(ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json",
                                 ROOT / "pipelines" / "container_thrusters.toml", DPOptions(observer=observer))
    sc = DPScenario(wind_speed=12.0, wind_dir_deg=20.0, current_speed=0.5, current_dir_deg=20.0, hs=2.5, tp=8.0,
                    wave_dir_deg=20.0, duration=hours * 3600.0)
    rss0 = _rss_mb()
    with tempfile.TemporaryDirectory() as tmp:
        run = sim.run(sc, h5_path=Path(tmp) / "run.h5")
        size = (Path(tmp) / "run.h5").stat().st_size / 1e6
    t = run.timing
    how = "compiled" if sim.loop(sc).system.is_compiled else "casadi VM"
    print(f"{observer:8s} {label:18s} {hours:g} h ({how}): {t['steps']} steps in {t['run_s']:.2f} s (+{t['build_s']:.2f} s build): "
          f"{t['us_per_step']:.1f} us/step, {t['real_time_factor']:.0f}x real time; {t['n_instructions']} instructions; "
          f"peak RSS +{_rss_mb() - rss0:.0f} MB (HDF5 {size:.0f} MB on disk); sigma_R {run.stats['sigma_R']:.2f} m")
    figures = {"us_per_step": t["us_per_step"], "real_time_factor": t["real_time_factor"], "run_s": t["run_s"],
               "build_s": t["build_s"], "peak_rss_increase_MB": _rss_mb() - rss0, "hdf5_MB": size}
    return sim, run, figures


def sweep(sim, hours: float):
    from shipid.dp import DPScenario
    from shipid.dp.studies import heading_sweep

    base = DPScenario(wind_speed=12.0, current_speed=0.5, hs=2.5, tp=8.0, duration=hours * 3600.0)
    res = heading_sweep(sim, base, np.arange(0.0, 41.0, 5.0))
    t = res.timing
    print(f"heading sweep 9 x {hours:g} h: {t['simulated_s']:.0f} s simulated in {t['wall_s']:.2f} s, "
          f"aggregate {t['real_time_factor']:.0f}x real time")
    return {"sweep_wall_s": t["wall_s"], "sweep_real_time_factor": t["real_time_factor"]}


def allocation(sim):
    import casadi as ca

    thr = sim.thrusters
    tau = ca.SX.sym("tau", 3)
    a, T, _ = thr.allocate(tau)
    f = ca.Function("alloc", [tau], [ca.vertcat(a, T)])
    rng = np.random.default_rng(0)
    F = sim.gains.F_max
    demands = (rng.uniform(-1.2, 1.2, (3, 100000)) * F[:, None])
    acc = ca.Function("acc", [ca.SX.sym("d", 0), tau], [ca.SX.zeros(0), ca.vertcat(a, T)]).mapaccum(100000)
    t0 = time.perf_counter()
    acc(np.zeros(0), demands)
    mapped = (time.perf_counter() - t0) / 1e5
    t0 = time.perf_counter()
    for k in range(2000):
        f(demands[:, k])
    per_call = (time.perf_counter() - t0) / 2000
    print(f"allocation ({thr.n} thrusters, {f.n_instructions()} instructions): {1e6 * mapped:.2f} us in casadi's virtual machine (mapaccum), "
          f"loop, {1e6 * per_call:.1f} us per call from Python")
    return {"allocation_vm_us": 1e6 * mapped, "allocation_python_call_us": 1e6 * per_call}


def _pvs_tree(pvs: Path) -> Path | None:
    """A work tree of PVS: the path itself, or an export of it when it is a bare git directory (what
    the search tool's fetch brings)."""
    if (pvs / "src" / "python_vehicle_simulator").is_dir():
        return pvs
    if not pvs.exists():
        return None
    import subprocess

    tmp = Path(tempfile.mkdtemp(prefix="pvs-"))
    try:
        archive = subprocess.run(["git", f"--git-dir={pvs}", "archive", "HEAD"], capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(tmp)], input=archive, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return tmp if (tmp / "src" / "python_vehicle_simulator").is_dir() else None


def _pvs_supply(pvs: Path):
    sys.path.insert(0, str(pvs / "src"))
    from python_vehicle_simulator.lib.gnc import attitudeEuler
    from python_vehicle_simulator.vehicles.supply import supply

    return supply, attitudeEuler


def pvs_row(pvs: Path, hours: float, pvs_steps: int = 20000):
    dt = 0.02
    n = int(round(hours * 3600 / dt))
    tree = _pvs_tree(pvs)
    if tree is None:
        print(f"PVS comparison skipped: no PythonVehicleSimulator repository at {pvs} "
              "(fetch github:cybergalactic/PythonVehicleSimulator and pass --pvs PATH)")
        return {}
    pvs = tree
    supply, attitudeEuler = _pvs_supply(pvs)
    vehicle = supply("DPcontrol", 4.0, 4.0, 50.0, 0.5, 20.0)
    eta = np.zeros(6)
    nu = vehicle.nu.copy()
    u_actual = vehicle.u_actual.copy()
    t0 = time.perf_counter()
    for _ in range(pvs_steps):
        u_control = vehicle.DPcontrol(eta, nu, dt)
        nu, u_actual = vehicle.dynamics(eta, nu, u_actual, u_control, dt)
        eta = attitudeEuler(eta, nu, dt)
    pvs_us = 1e6 * (time.perf_counter() - t0) / pvs_steps
    # shipid: the same vessel, current, gains and set-point
    from shipid.control.pid import PIDGains
    from shipid.dp.loop import DPLoop, LoopOptions
    from shipid.dp.scenario import DPScenario, ScenarioSignals
    from shipid.dp.stats import StationKeepingStats
    from shipid.simulate.plant import LinearPlant
    from shipid.thrusters import load_thrusters
    from shipid.thrusters.timedomain import ThrusterSystem

    plant = LinearPlant(vehicle.M3, vehicle.D3, "Fossen supply vessel")
    layout = load_thrusters(ROOT / "benchmarks" / "data" / "supply_thrusters.toml")
    thr = ThrusterSystem.from_layout(layout, current_interaction=False, thruster_interaction=False, hull_loss=1.0)
    M, D = np.diag(np.diag(vehicle.M3)), np.diag(np.diag(vehicle.D3))
    wn, zeta = np.diag(vehicle.wn), np.diag(vehicle.zeta)
    Kp = wn**2 * np.diag(M)
    gains = PIDGains(Kp, 2 * zeta * wn * np.diag(M) - np.diag(D), wn / 10 * Kp, np.array([1.6e6, 8e5, 2e7]), np.diag(M))
    loop = DPLoop(plant, thr, lambda th: np.zeros(np.shape(th) + (3,)), None, gains,
                  LoopOptions(dt=dt, observer="none", wind_feed_forward=False))
    sc = DPScenario(current_speed=0.5, duration=hours * 3600, position_noise=0.0, heading_noise_deg=0.0, gusts=None)
    signals = ScenarioSignals(sc, tuple(thr.names), dt)
    params = np.array([0.5 * math.cos(math.radians(20)), 0.5 * math.sin(math.radians(20)), 0, 0, 4.0, 4.0,
                       math.radians(50.0)])
    x0 = loop.initial_state(np.array([0.0, 0.0, 0.0]))
    figures = {"pvs_us_per_step": pvs_us}
    for label in ("first run", "second run"):
        stats = StationKeepingStats(loop.system.output_names, dt, thr.names)
        t0 = time.perf_counter()
        x = loop.system.run(x0, n, signals, params, 6000, (stats,))
        wall = time.perf_counter() - t0
        us = 1e6 * wall / n
        how = "compiled" if loop.system.is_compiled else "casadi VM"
        print(f"PVS supply DP (linear 3-DOF, current only, dt {dt} s), {label} ({how}): PVS {pvs_us:.1f} us/step "
              f"({dt * 1e6 / pvs_us:.0f}x real time, timed on {pvs_steps} steps); shipid {us:.2f} us/step over {n} steps "
              f"({hours * 3600 / wall:.0f}x real time, {loop.system.n_instructions} instructions) -> {pvs_us / us:.1f}x faster; "
              f"final position ({x[3]:.2f} m, {x[4]:.2f} m, {math.degrees(x[5]):.2f} deg), set-point (4, 4, 50)")
        key = label.replace(" ", "_")
        figures[f"pvs_shipid_{key}_us_per_step"] = us
        figures[f"pvs_over_shipid_{key}"] = pvs_us / us
    return figures


def allocation_compiled(sim):
    import casadi as ca

    from shipid.simulate.engine import compiled_function

    tau = ca.SX.sym("tau", 3)
    a, T, _ = sim.thrusters.allocate(tau)
    f = ca.Function("alloc_bench", [ca.SX.sym("d", 0), tau], [ca.SX.zeros(0), ca.vertcat(a, T)])
    fc = compiled_function(f)
    if fc is None:
        print("allocation compiled: no C compiler")
        return {}
    demands = np.random.default_rng(0).uniform(-1.2, 1.2, (3, 100000)) * sim.gains.F_max[:, None]
    acc = fc.mapaccum(100000)
    t0 = time.perf_counter()
    acc(np.zeros(0), demands)
    us = 1e6 * (time.perf_counter() - t0) / 1e5
    print(f"allocation compiled: {us:.2f} us per allocation")
    return {"allocation_compiled_us": us}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pvs", default=os.environ.get("PVS_REPO", str(PVS_DEFAULT)))
    parser.add_argument("--hours", type=float, default=3.0)
    args = parser.parse_args(argv)
    figures = {"hours": args.hours}

    def keep(prefix, found):
        figures.update({f"{prefix}_{key}": value for key, value in found.items()})

    os.environ["SHIPID_COMPILE"] = "never"
    keep("passive_vm", station_keeping(args.hours, "passive", "virtual machine")[2])
    del os.environ["SHIPID_COMPILE"]
    sim, _, found = station_keeping(args.hours, "passive", "first (compiles)")
    keep("passive_first", found)
    keep("passive_cached", station_keeping(args.hours, "passive", "library cached")[2])
    keep("ekf_first", station_keeping(args.hours, "ekf", "first (compiles)")[2])
    figures.update(sweep(sim, 1.0))
    figures.update(allocation(sim))
    figures.update(allocation_compiled(sim))
    figures.update(pvs_row(Path(args.pvs), args.hours))
    record("dp", figures)


if __name__ == "__main__":
    main()

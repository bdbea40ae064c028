"""Execution layer speed: 64 independent DP simulations (a heading sweep of the bundled container DP case,
pipelines/dp_container.toml) in-process, on 2 local processes and on a Dask LocalCluster of 2 workers.

    PYTHONPATH=. python benchmarks/bench_execute.py [--tasks 64] [--task-seconds 1.2]

The sweep duration is calibrated so that one simulation takes about ``--task-seconds`` of wall time here
(≥ 1 s: the per-task overhead of the Dask path is judged for tasks of a second or more).  Every run is in
casadi's virtual machine (``SHIPID_COMPILE=never``), so that a compile of the step (which happens once a
process has run enough steps, or at once when the library is cached) does not land in one of the timings.
All three paths run warm: the simulator is built in this process before the local runs (the pool's forked
workers inherit it, as in ``run_dp``), and the Dask workers build theirs in a warm-up of 2 tasks.  Figures:

- ``jobs2_vs_jobs1_speedup``: wall time with jobs=1 over wall time with jobs=2 (target ≥ 1.8 on 2 free cores);
- ``dask_overhead_pct_per_task``: what a task costs on Dask beyond its compute against what it costs in the
  local pool, each path's cost being its wall time × 2 workers / the sum of its tasks' own wall times
  (measured inside the tasks, in the same run: the shared machine's speed drifts between runs by more than
  the overhead being measured); the cluster warm (its workers have imported shipid and built the simulator
  once, as a running cluster would have);
- ``dask_wall_overhead_pct``: the plain (Dask wall − local-pool wall) / local-pool wall × 100, and
  ``dask_cold_overhead_pct`` the same with the workers' first import and build;
- ``task_s`` (mean task wall time in-process), ``tasks``, the wall times, and the load average before the runs
  (the machine may be shared: a load above the number of cores slows the parallel runs).

The figures go to benchmarks/results.json (``record("execute", ...)``, see results.py).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))


def _options():
    from shipid.dp.options import validate_dp_options

    section = tomllib.loads((ROOT / "pipelines" / "dp_container.toml").read_text())["dp"]
    return validate_dp_options(section), ROOT / "pipelines"


def _calibrate(opts, base, seconds: float) -> float:
    """A sweep duration (s, whole minutes) for which one simulation takes about ``seconds`` here: the wall
    time of a simulation is a fixed cost (its set-up and start-up phase) plus a cost per simulated second,
    both measured (the fastest of 3 runs of 600 s and of 1800 s), as the mean over 4 headings (the cost
    depends on the heading: head-on takes twice the mean here)."""
    from shipid.dp.studies import heading_sweep_tasks

    heading_sweep_tasks(opts, base, [0.0], 60.0)                      # build the simulator and its loop

    def wall(duration):
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            heading_sweep_tasks(opts, base, [0.0, 90.0, 180.0, 270.0], duration)
            times.append((time.perf_counter() - t0) / 4.0)
        return min(times)

    short, long = wall(600.0), wall(1800.0)
    per_second = max((long - short) / 1200.0, 1e-9)
    fixed = max(short - 600.0 * per_second, 0.0)
    return float(max(60.0, 60.0 * round((seconds - fixed) / per_second / 60.0)))


def _timed(opts, base, headings, duration, **where) -> tuple[float, object]:
    from shipid.dp.studies import heading_sweep_tasks

    t0 = time.perf_counter()
    res = heading_sweep_tasks(opts, base, headings, duration, **where)
    return time.perf_counter() - t0, res


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", type=int, default=64)
    ap.add_argument("--task-seconds", type=float, default=1.2)
    args = ap.parse_args()
    import json

    from results import record

    os.environ["SHIPID_COMPILE"] = "never"          # inherited by the forked and the Dask workers
    opts, base = _options()
    duration = _calibrate(opts, base, args.task_seconds)
    headings = [360.0 * k / args.tasks for k in range(args.tasks)]
    load = os.getloadavg()
    print(f"{args.tasks} DP simulations of {duration:g} s simulated each; load average {load[0]:.2f} "
          f"on {os.cpu_count()} cores", flush=True)
    wall1, one = _timed(opts, base, headings, duration, jobs=1)
    task_s = wall1 / args.tasks
    print(f"jobs=1 (in-process)      {wall1:8.2f} s   {task_s:.3f} s per task", flush=True)
    wall2, two = _timed(opts, base, headings, duration, jobs=2)
    print(f"jobs=2 (local processes) {wall2:8.2f} s   speed-up {wall1 / wall2:.2f}x", flush=True)
    same_local = json.dumps(one.stats, sort_keys=True) == json.dumps(two.stats, sort_keys=True)

    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        cold, _ = _timed(opts, base, headings[:2], duration, scheduler=address)     # imports + simulator build
        wall_d, dsk = _timed(opts, base, headings, duration, scheduler=address)
    cold_total = cold + wall_d * (args.tasks - 2) / args.tasks
    overhead = 100.0 * (wall_d / wall2 - 1.0)
    overhead_cold = 100.0 * (cold_total / wall2 - 1.0)
    # The machine's speed drifts between the runs (a shared host: identical tasks differ by 10-40 % minutes
    # apart), so each path is also judged against its own tasks' compute, measured inside the tasks in the
    # same run: cost = wall x workers / sum of task wall times; the Dask overhead per task is the ratio of the
    # two paths' costs.
    cost2 = wall2 * 2 / two.timing["task_wall_s"]
    cost_d = wall_d * 2 / dsk.timing["task_wall_s"]
    overhead_norm = 100.0 * (cost_d / cost2 - 1.0)
    same_dask = json.dumps(one.stats, sort_keys=True) == json.dumps(dsk.stats, sort_keys=True)
    print(f"Dask LocalCluster 2 w.   {wall_d:8.2f} s   overhead vs local pool {overhead:+.1f} % (warm), "
          f"{overhead_cold:+.1f} % with the workers' first import and build ({cold:.2f} s for 2 tasks)")
    print(f"against each run's own task compute: local pool {100 * (cost2 - 1):+.1f} %, Dask {100 * (cost_d - 1):+.1f} %; "
          f"Dask per-task overhead vs local {overhead_norm:+.1f} % (mean task {dsk.timing['task_wall_s'] / args.tasks:.2f} s "
          f"on Dask, {two.timing['task_wall_s'] / args.tasks:.2f} s in the pool)")
    print(f"same bits: local pool {same_local}, Dask {same_dask}; load average after {os.getloadavg()[0]:.2f}")
    record("execute", {"jobs2_vs_jobs1_speedup": wall1 / wall2, "dask_overhead_pct_per_task": overhead_norm,
                       "dask_wall_overhead_pct": overhead, "dask_cold_overhead_pct": overhead_cold,
                       "pool_cost_over_compute": cost2, "dask_cost_over_compute": cost_d, "task_s": task_s,
                       "tasks": args.tasks, "sweep_duration_s": duration, "jobs1_wall_s": wall1, "jobs2_wall_s": wall2,
                       "dask_wall_s": wall_d, "load_average_before": load[0], "same_bits": same_local and same_dask})


if __name__ == "__main__":
    main()

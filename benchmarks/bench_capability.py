"""Capability speed against the number of thrusters and azimuths (3 to 8), as ratios to brute force.

    PYTHONPATH=. python benchmarks/bench_capability.py

Workload of issue 9: 360 headings at 1°, currents 0, 0.5, 1 m/s, the wind-sea relation (Hs = 0.21 V²/g,
the paper's drift), intact + every single failure + every redundancy group, on one core.  For every
layout the table gives

- ``limits``: the path solver (primal-dual rows, the barrier for the rows it leaves, branch and bound)
  over the whole workload, and µs per limit;
- ``kernel``: of that, the compiled kernels' µs per row (headings × currents × nodes of the branch and
  bound, plus the V = 0 checks), Newton steps per row, the fraction of rows handed on to the barrier, and
  ``barrier/pd``: the same limits with the barrier kernel alone, as a ratio of times;
- ``sweep``: the same with the allocation and load tables at every limit (what ``shipid capability``
  computes before writing files);
- ``brute``: the paper's search (1-knot steps, one LP per piece combination until one holds, scipy HiGHS)
  on 6 headings of the intact case with the same waves setting, extrapolated per limit;
- ``H-form``: the previous exact method (facets of every piece combination) where it builds in < 60 s;
- the ratio brute / limits per limit, and the peak resident memory.

Every row's figures go to benchmarks/results.json (``record("capability", ...)``, keys ``<layout>_<figure>``).
"""
from __future__ import annotations

import resource
import sys
import time
from pathlib import Path

import numpy as np

from shipid.capability import exits
from shipid.capability.loads import build_environment
from shipid.capability.oracle import incremental_limit
from shipid.capability.sweep import CapabilityStudy, run_study
from shipid.environment.hull import resolve_hull
from shipid.thrusters import load_thrusters, path_kernel, path_limit, path_pd
from shipid.thrusters.cases import Case, case_shapes, failure_cases

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from results import record  # noqa: E402

LAYOUTS = [ROOT / "pipelines" / "container_thrusters.toml"] + sorted((ROOT / "tests" / "capability" / "data").glob("l*.toml"))


class _KernelCount:
    """Wraps both kernels' entries: rows (each row enters the primal-dual kernel first, or the barrier where it
    is switched off), the rows handed on to the barrier, seconds and Newton steps over the calls made while
    active."""

    def __init__(self):
        self.rows, self.fallback, self.seconds, self.steps = 0, 0, 0.0, 0

    def __enter__(self):
        self._orig = (path_kernel.barrier_rows, path_pd.pd_rows)

        def wrap(fn, module, first):
            def counted(A, *args, **kw):
                t0 = time.perf_counter()
                out = fn(A, *args, **kw)
                self.seconds += time.perf_counter() - t0
                if first or not path_limit.USE_PD:
                    self.rows += A.shape[0]
                else:
                    self.fallback += A.shape[0]
                self.steps += int(module.last_steps.sum())
                return out
            return counted

        path_kernel.barrier_rows = wrap(self._orig[0], path_kernel, False)
        path_pd.pd_rows = wrap(self._orig[1], path_pd, True)
        return self

    def __exit__(self, *exc):
        path_kernel.barrier_rows, path_pd.pd_rows = self._orig


def _limits(layout, env, theta, currents, cases):
    paths = [env.path(theta, vc) for vc in currents]
    c, w, d = (np.concatenate([p[i] for p in paths]) for i in range(3))
    n = 0
    with _KernelCount() as kc:
        t0 = time.perf_counter()
        for case in cases:
            shapes = case_shapes(layout, case, "cppp", 128)
            _, lim = exits.polynomial_limits(shapes, c, w, d, 60.0)
            n += lim.v.size
        t = time.perf_counter() - t0
    return t, n, kc


def _brute(layout, env, n_headings=6):
    from shipid.thrusters.allocation import combinations

    shapes = case_shapes(layout, Case("intact"), "cppp", 64)
    choices = combinations(shapes)
    t0 = time.perf_counter()
    for th in np.radians(np.linspace(0.0, 360.0, n_headings, endpoint=False)):
        incremental_limit(shapes, choices, lambda v, th=th: -env.loads_at(np.array([th]), 0.5, np.array([v]))[0])
    return (time.perf_counter() - t0) / n_headings, len(choices)


def _hform(layout, env, theta, currents, cases, budget=60.0):
    from shipid.capability.limits import solve_polynomial
    from shipid.thrusters.attainable import AttainableSet

    shapes = case_shapes(layout, Case("intact"), "cppp", 128)
    if np.prod([len(s.pieces) for s in shapes]) > 16:
        return None                                  # hundreds of combinations: builds for minutes, or not at all
    t0 = time.perf_counter()
    AttainableSet(shapes)
    if time.perf_counter() - t0 > budget / 10:
        return None
    paths = [env.path(theta, vc) for vc in currents]
    t0 = time.perf_counter()
    for case in cases:
        solve_polynomial(layout, case, "cppp", paths)
        if time.perf_counter() - t0 > budget:
            return None
    return time.perf_counter() - t0


def main():
    theta = np.radians(np.arange(0.0, 360.0, 1.0))
    currents = (0.0, 0.5, 1.0)
    print(f"{'layout':34s} {'thr':>3s} {'az':>3s} {'combos':>6s} {'cases':>5s} {'limits s':>8s} {'us/limit':>8s} "
          f"{'kern us/row':>11s} {'steps/row':>9s} {'fallback':>8s} {'barrier/pd':>10s} {'sweep s':>7s} {'brute s/limit':>13s} {'brute/ours':>10s} {'H-form s':>8s} {'maxrss MB':>9s}")
    figures = {"workload": "360 headings x currents 0, 0.5, 1 m/s x every failure case, one core"}
    for path in LAYOUTS:
        layout = load_thrusters(path)
        hull = resolve_hull(None, layout.hull)
        env = build_environment(hull, current="dnv", waves="wind-sea", drift="paper")
        cases = failure_cases(layout)
        shapes = case_shapes(layout, Case("intact"), "cppp", 128)
        n_az = sum(1 for t in layout.thrusters if t.kind == "azimuth")
        combos = int(np.prod([len(s.pieces) for s in shapes]))
        exits.polynomial_limits(shapes, *env.path(theta[:4], 0.5), 60.0)          # compile / load the kernel
        t_lim, n, kc = _limits(layout, env, theta, currents, cases)
        # the same workload on the barrier kernel alone (the method before the primal-dual one): its ratio
        path_limit.USE_PD = False
        try:
            t_bar, _, kb = _limits(layout, env, theta, currents, cases)
        finally:
            path_limit.USE_PD = True
        study = CapabilityStudy(layout, env, "cppp", currents, 1.0, True, 0.01, 60.0, float(hull.get("L")), True)
        t0 = time.perf_counter()
        run_study(study, progress=False)
        t_sweep = time.perf_counter() - t0
        brute, _ = _brute(layout, env)
        hform = _hform(layout, env, theta, currents, cases)
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        print(f"{path.name:34s} {len(layout.thrusters):3d} {n_az:3d} {combos:6d} {len(cases):5d} {t_lim:8.2f} "
              f"{1e6 * t_lim / n:8.0f} {1e6 * kc.seconds / max(kc.rows, 1):11.1f} {kc.steps / max(kc.rows, 1):9.1f} {kc.fallback / max(kc.rows, 1):8.2%} {t_bar / t_lim:9.2f}x {t_sweep:7.2f} {brute:13.3f} {brute / (t_lim / n):9.0f}x "
              f"{'—' if hform is None else f'{hform:.1f}':>8s} {rss:9.0f}", flush=True)
        row = {"thrusters": len(layout.thrusters), "cases": len(cases), "limits_s": t_lim, "us_per_limit": 1e6 * t_lim / n,
               "kernel_us_per_row": 1e6 * kc.seconds / max(kc.rows, 1), "newton_steps_per_row": kc.steps / max(kc.rows, 1),
               "fallback_rows_fraction": kc.fallback / max(kc.rows, 1), "barrier_only_limits_s": t_bar,
               "barrier_only_steps_per_row": kb.steps / max(kb.rows, 1), "barrier_over_pd": t_bar / t_lim,
               "sweep_s": t_sweep, "brute_s_per_limit": brute, "brute_over_ours": brute / (t_lim / n), "maxrss_MB": rss}
        if hform is not None:
            row["hform_s"] = hform
        figures.update({f"{path.stem}_{key}": value for key, value in row.items()})
    print("brute/ours: per limit, the brute force at 1-knot (0.51 m/s) resolution, ours exact to 0.01 m/s; "
          "H-form '—': not attempted (more than 16 piece combinations) or over its budget")
    record("capability", figures)


if __name__ == "__main__":
    from shipid.execute import single_threaded_blas

    with single_threaded_blas():          # "on one core": no BLAS thread pool either
        main()

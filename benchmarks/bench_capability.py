"""Capability speed: exact limits vs the paper's brute-force 1-knot search (ratios, time per solve).

    PYTHONPATH=. python benchmarks/bench_capability.py

Workload of the issue: 360 headings at 1°, 3 currents, intact + every single failure, bundled layout.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from shipid.capability.limits import solve_polynomial
from shipid.capability.loads import build_environment
from shipid.capability.oracle import feasible, incremental_limit
from shipid.environment.hull import resolve_hull
from shipid.thrusters import load_thrusters
from shipid.thrusters.attainable import AttainableSet
from shipid.thrusters.cases import Case, case_shapes

ROOT = Path(__file__).resolve().parents[1]


def main():
    layout = load_thrusters(ROOT / "pipelines" / "container_thrusters.toml")
    hull = resolve_hull(None, layout.hull)
    theta = np.radians(np.arange(0.0, 360.0, 1.0))
    currents = (0.0, 0.5, 1.0)
    cases = [Case("intact")] + [Case(f"fail {t.name}", frozenset([t.name]), "single") for t in layout.thrusters]
    per_limit = {}
    for waves in ("none", "wind-sea"):
        env = build_environment(hull, current="dnv", waves=waves, drift="paper")
        paths = [env.path(theta, vc) for vc in currents]
        solve_polynomial(layout, cases[0], "cppp", paths)            # warm-up
        t0 = time.perf_counter()
        n_points = 0
        for case in cases:
            _, aset, v_in, v_out, _ = solve_polynomial(layout, case, "cppp", paths)
            n_points += v_in.size
        dt = time.perf_counter() - t0
        per_limit[waves] = dt / n_points
        print(f"waves={waves:9s}: {len(cases)} cases x {len(currents)} currents x 360 headings = {n_points} limits "
              f"in {dt:.3f} s ({1e6 * dt / n_points:.1f} us per limit, incl. polytope build and the outer bracket)")
    # limit kernel alone (polytope built), and the brute-force baseline on a subset
    env = build_environment(hull, current="dnv", waves="wind-sea", drift="paper")
    shapes = case_shapes(layout, Case("intact"), "cppp", 128)
    aset = AttainableSet(shapes)
    c, w, d = env.path(theta, 0.5)
    t0 = time.perf_counter()
    for _ in range(5):
        aset.limit(-c, -w, -d)
    kern = (time.perf_counter() - t0) / 5 / len(theta)
    print(f"limit kernel: {1e6 * kern:.1f} us per heading ({len(aset.combos)} piece combinations, {aset.n_facets} facets)")
    tau = -env.loads_at(theta, 0.5, np.full(len(theta), 10.0))
    t0 = time.perf_counter()
    for _ in range(20):
        aset.contains(tau)
    feas = (time.perf_counter() - t0) / 20 / len(theta)
    print(f"feasibility check (facet form, vectorised over 360 loads): {1e6 * feas:.1f} us per load")
    sub = theta[::30]
    t0 = time.perf_counter()
    n_lp = 0
    for th in sub:
        def demand(v, th=th):
            return -env.loads_at(np.array([th]), 0.5, np.array([v]))[0]
        v = incremental_limit(shapes, aset.combo_choice, demand)
        n_lp += int(round(v / (1852 / 3600))) + 2
    brute = (time.perf_counter() - t0) / len(sub)
    t0 = time.perf_counter()
    for _ in range(20):
        feasible(shapes, aset.combo_choice, -env.loads_at(theta[:1], 0.5, np.array([10.0]))[0])
    lp = (time.perf_counter() - t0) / 20
    print(f"brute-force 1-knot search: {1e3 * brute:.1f} ms per heading ({lp * 1e3:.2f} ms per LP feasibility check, "
          f"~{n_lp / len(sub):.0f} steps per heading)")
    for waves, t in per_limit.items():
        print(f"ratio brute-force / exact sweep (waves={waves}): {brute / t:.0f}x per heading, "
              f"with 0.01 m/s instead of 1-knot (0.51 m/s) resolution")
    full_brute = brute * 360 * 3 * len(cases)
    print(f"full workload by brute force (extrapolated): {full_brute:.0f} s; "
          f"one LP feasibility solve {lp * 1e3:.2f} ms vs {1e6 * kern:.0f} us for a whole exact limit")
    details_benchmark(layout, hull)


def details_benchmark(layout, hull):
    """Allocation tables at the limit (``--failures --step 1``): binding-facet read-off vs the two-pass LP."""
    from shipid.capability import limits
    from shipid.capability.sweep import CapabilityStudy, run_study

    env = build_environment(hull, current="dnv", waves="wind-sea", drift="paper")
    study = CapabilityStudy(layout, env, "cppp", (0.0, 0.5, 1.0), 1.0, True, 0.01, 60.0, float(hull.get("L")), True)
    times = {}
    real = limits.facet_allocation
    for label, fn in (("facet read-off (LP only where needed)", real), ("two-pass LP everywhere", lambda *a, **k: None)):
        limits.facet_allocation = fn
        try:
            t0 = time.perf_counter()
            run_study(study, progress=False)
            times[label] = time.perf_counter() - t0
        finally:
            limits.facet_allocation = real
    for label, t in times.items():
        print(f"sweep with allocation tables, --failures --step 1, 3 currents: {t:.1f} s ({label})")


if __name__ == "__main__":
    from shipid.execute import single_threaded_blas

    with single_threaded_blas():          # "on one core": no BLAS thread pool either
        main()

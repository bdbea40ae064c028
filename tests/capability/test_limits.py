"""Capability limits: oracle agreement, exactness against an SOCP, symmetry, failures, current, thrust scaling."""
import numpy as np
import pytest

from shipid.capability.loads import build_environment
from shipid.capability.oracle import KNOT, incremental_limit
from shipid.capability.sweep import CapabilityStudy, run_study
from shipid.thrusters import parse_thrusters
from shipid.thrusters.attainable import AttainableSet
from shipid.thrusters.cases import Case, case_shapes

from conftest import symmetric_layout_dict


def _study(layout, hull, currents=(0.0, 0.5, 1.0), waves="wind-sea", failures=False, step=10.0, details=False):
    env = build_environment(hull, current="dnv", waves=waves, drift="paper")
    return CapabilityStudy(layout, env, "cppp", currents, step, failures, 0.01, 60.0, float(hull.get("L")), details)


def test_agrees_with_brute_force_oracle(container_layout, container_hull):
    """The exact limit lies in [oracle, oracle + 1 knot): the paper's search stops one knot short at most."""
    st = _study(container_layout, container_hull, currents=(0.5,), step=30.0)
    res = run_study(st, progress=False).capability
    env = st.environment
    shapes = case_shapes(container_layout, Case("intact"), "cppp", 64)
    choices = AttainableSet(shapes).combo_choice
    for _, row in res.iterrows():
        th = np.radians(row["direction_deg"])
        oracle = incremental_limit(shapes, choices, lambda v: -env.loads_at(np.array([th]), 0.5, np.array([v]))[0])
        assert oracle - 1e-9 <= row["max_wind"] < oracle + KNOT + 0.01, row["direction_deg"]


def _lp_feasible(shapes, choices, tau):
    """Independent of the facet construction: is ``tau`` a sum of points of one piece per thruster?  (LP)"""
    from scipy.optimize import linprog

    scale = np.array([1e5, 1e5, 1e7])
    for choice in choices:
        gens = [sh.pieces[i] @ sh.generalised().T for sh, i in zip(shapes, choice)]
        a_eq = np.hstack([g.T for g in gens]) / scale[:, None]
        a_ub = np.zeros((len(gens), a_eq.shape[1]))
        off = 0
        for k, g in enumerate(gens):
            a_ub[k, off:off + len(g)] = 1.0
            off += len(g)
        res = linprog(np.zeros(a_eq.shape[1]), A_ub=a_ub, b_ub=np.ones(len(gens)), A_eq=a_eq, b_eq=tau / scale,
                      bounds=(0, None), method="highs")
        if res.status == 0:
            return True
    return False


def _lp_limit(shapes, demand, v_max=60.0, step=2.0, tol=2e-4):
    """First wind speed where the LP says no: a scan of ``step`` m/s, then bisection to ``tol``."""
    choices = AttainableSet(shapes).combo_choice
    if not _lp_feasible(shapes, choices, demand(0.0)):
        return -1.0
    lo = 0.0
    while lo + step <= v_max and _lp_feasible(shapes, choices, demand(lo + step)):
        lo += step
    if lo + step > v_max:
        return v_max
    hi = lo + step
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _lp_feasible(shapes, choices, demand(mid)) else (lo, mid)
    return lo


def test_exact_limit_matches_lp_bisection_with_failures(container_layout, container_hull):
    """Intact and every failure case (forbidden sectors between the azimuths, dead-flushing notches): the
    reported limit lies within [true − tol − 1e-3, true + 1e-3], the true limit from LP bisection on
    near-exact polygons (256 segments: within 1e-3 m/s of the true discs below 60 m/s)."""
    st = _study(container_layout, container_hull, currents=(0.5,), step=60.0, failures=True)
    res = run_study(st, progress=False).capability
    env = st.environment
    checked = 0
    for case in st.cases():
        shapes = case_shapes(container_layout, case, "cppp", 256)
        for _, row in res[res["case"] == case.name].iterrows():
            th = np.radians(row["direction_deg"])
            v_lp = _lp_limit(shapes, lambda v: -env.loads_at(np.array([th]), 0.5, np.array([v]))[0])
            got = row["max_wind"] if row["holds_without_wind"] else -1.0
            assert v_lp - st.tol - 1e-3 <= got <= v_lp + 1e-3, (case.name, row["direction_deg"], got, v_lp)
            checked += 1
    assert checked == 6 * len(st.cases())


def test_exact_against_socp_with_true_discs():
    """Azimuth discs as second-order cones (cvxpy/Clarabel): our limit is within 0.01 m/s of it."""
    cp = pytest.importorskip("cvxpy")
    data = symmetric_layout_dict()
    data["settings"]["interaction"] = "none"
    layout = parse_thrusters(data)
    from shipid.environment.hull import resolve_hull

    hull = resolve_hull(None, layout.hull)
    st = _study(layout, hull, currents=(0.5,), waves="none", step=45.0)
    res = run_study(st, progress=False).capability
    for _, row in res.iterrows():
        th = np.radians(row["direction_deg"])
        c, w, _ = st.environment.path(np.array([th]), 0.5)
        s = cp.Variable()
        f = {t.name: cp.Variable(2) if t.kind == "azimuth" else cp.Variable() for t in layout.thrusters}
        tx = sum(f[t.name][0] for t in layout.thrusters if t.kind == "azimuth")
        ty = sum(f[t.name][1] if t.kind == "azimuth" else f[t.name] for t in layout.thrusters)
        tn = sum((t.x * f[t.name][1] - t.y * f[t.name][0]) if t.kind == "azimuth" else t.x * f[t.name] for t in layout.thrusters)
        sc = 1e5
        cons = [cp.norm(f[t.name]) <= t.max_thrust / sc if t.kind == "azimuth" else cp.abs(f[t.name]) <= t.max_thrust / sc
                for t in layout.thrusters]
        cons += [tx == -(c[0, 0] + s * w[0, 0]) / sc, ty == -(c[0, 1] + s * w[0, 1]) / sc,
                 tn / 100 == -(c[0, 2] + s * w[0, 2]) / sc / 100, s <= 3600]
        cp.Problem(cp.Maximize(s), cons).solve()
        v_exact = float(np.sqrt(s.value))
        assert row["max_wind"] <= v_exact + 1e-3
        assert v_exact - row["max_wind"] <= 0.01, (row["direction_deg"], v_exact, row["max_wind"])


def test_symmetric_layout_gives_symmetric_polar(symmetric_layout, symmetric_hull):
    res = run_study(_study(symmetric_layout, symmetric_hull, step=10.0, failures=False), progress=False).capability
    for vc, g in res.groupby("current"):
        v = g.set_index("direction_deg")["max_wind"]
        for th in v.index:
            assert v[th] == pytest.approx(v[(360.0 - th) % 360.0], abs=0.011), (vc, th)


def test_failure_never_beats_intact(container_layout, container_hull):
    res = run_study(_study(container_layout, container_hull, step=15.0, failures=True), progress=False).capability
    intact = res[res["case"] == "intact"].set_index(["current", "direction_deg"])["max_wind"]
    for case, g in res[res["case"] != "intact"].groupby("case"):
        fail = g.set_index(["current", "direction_deg"])["max_wind"]
        assert (fail <= intact.loc[fail.index] + 0.011).all(), case
    # every failure case is really weaker somewhere (by more than the tolerance), not only below the best heading
    for case, g in res[res["case"] != "intact"].groupby("case"):
        fail = g.set_index(["current", "direction_deg"])["max_wind"]
        assert (fail < intact.loc[fail.index] - 0.05).any(), case


def test_more_current_means_no_more_wind(container_layout, container_hull):
    res = run_study(_study(container_layout, container_hull, currents=(0.0, 0.5, 1.0, 1.5), step=10.0),
                    progress=False).capability
    table = res.pivot(index="direction_deg", columns="current", values="max_wind")
    assert (table.diff(axis=1).iloc[:, 1:] <= 0.011).all().all()
    assert (table[1.5] < table[0.0]).any()


def test_doubling_thrust_scales_wind_only_limit_by_sqrt2(container_layout, container_hull):
    base = run_study(_study(container_layout, container_hull, currents=(0.0,), waves="none", step=20.0), progress=False)
    double = run_study(_study(container_layout.scaled(2.0), container_hull, currents=(0.0,), waves="none", step=20.0),
                       progress=False)
    v1, v2 = base.capability["max_wind"].to_numpy(), double.capability["max_wind"].to_numpy()
    mask = v2 < 59.9
    assert mask.sum() >= 10
    np.testing.assert_allclose(v2[mask], np.sqrt(2.0) * v1[mask], atol=0.015)


def test_allocation_at_limit_balances_and_saturates(container_layout, container_hull):
    st = _study(container_layout, container_hull, currents=(0.5,), step=45.0, details=True)
    res = run_study(st, progress=False)
    for (_, th), g in res.allocation.groupby(["current", "direction_deg"]):
        row = res.capability[(res.capability["direction_deg"] == th)].iloc[0]
        tau = -st.environment.loads_at(np.array([np.radians(th)]), 0.5, np.array([row["max_wind"]]))[0]
        x = {t.name: t for t in container_layout.thrusters}
        got = np.zeros(3)
        for _, a in g.iterrows():
            t = x[a["thruster"]]
            got += [a["fx"], a["fy"], t.x * a["fy"] - t.y * a["fx"]]
        np.testing.assert_allclose(got, tau, rtol=1e-5, atol=1e-3 * np.abs(tau).max())
        assert g["utilisation_pct"].max() == pytest.approx(100.0, abs=0.2)
        assert (g["utilisation_pct"] <= 100.05).all()
    assert set(res.loads.columns) >= {"X_wind", "Y_wave", "N_current", "X_total"}

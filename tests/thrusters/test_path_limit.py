"""The batched barrier + branch-and-bound path solver against independent references.

References: the H-form polytopes of :mod:`shipid.thrusters.attainable` (inner and outer polygons, closed-form
exits) on layouts they can handle, and per-combination LPs (scipy HiGHS) over every piece combination of a
six-azimuth layout with DNV forbidden sectors, where the H-form cannot be built.
"""
from pathlib import Path

import numpy as np
import pytest

from shipid.capability import exits
from shipid.thrusters import load_thrusters
from shipid.thrusters.attainable import AttainableSet
from shipid.thrusters.cases import case_shapes, failure_cases
from shipid.thrusters.convex_pieces import piece_tables

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "capability" / "data"


def _paths(m, seed, curved):
    rng = np.random.default_rng(seed)
    th = np.radians(np.linspace(0.0, 360.0, m, endpoint=False))
    w = np.stack([np.cos(th), np.sin(th), 40.0 * np.sin(2 * th)], 1) * 900.0        # N per (m/s)²
    c = rng.normal(size=(m, 3)) * np.array([3e4, 3e4, 1e6])
    d = (np.stack([np.cos(th), 0.6 * np.sin(th), 10.0 * np.sin(th)], 1) * 0.3) if curved else np.zeros((m, 3))
    return c, w, d


@pytest.mark.parametrize("layout_file, curved", [
    (ROOT / "pipelines" / "container_thrusters.toml", False),
    (ROOT / "pipelines" / "container_thrusters.toml", True),
    (DATA / "l5_symmetric.toml", True),
    (DATA / "l3_tunnel_two_azimuths.toml", False),
])
def test_limits_agree_with_the_polytope_bracket(layout_file, curved):
    layout = load_thrusters(layout_file)
    for case in failure_cases(layout)[:3]:
        c, w, d = _paths(72, 1, curved)
        shapes = case_shapes(layout, case, "cppp", 128)
        _, lim = exits.polynomial_limits(shapes, c, w, d, 60.0)
        aset = AttainableSet(shapes)
        dd = d if curved else None
        s_in, _, _ = aset.limit(-c, -w, None if dd is None else -dd, s_max=3599.0)
        s_out, _, _ = aset.limit(-c, -w, None if dd is None else -dd, outer=True, s_max=3599.0)
        v_in = np.where(s_in >= 0, np.sqrt(np.maximum(s_in, 0)), -1.0)
        v_out = np.where(s_out >= 0, np.sqrt(np.maximum(s_out, 0)), -1.0)
        held = v_in > 0
        assert np.array_equal(lim.v >= 0, v_in >= 0), case.name
        assert np.all(lim.v[held] >= v_in[held] - 2e-3), case.name
        assert np.all(lim.v[held] <= v_out[held] + 2e-3), case.name


def _lp_limit(shapes, choice, c, w):
    """max s with c + s w = Σ B_i f_i, f_i in polygon piece choice[i] (scipy HiGHS)."""
    from scipy.optimize import linprog

    scale = np.array([1e5, 1e5, 1e7])
    gens = [sh.pieces[i] @ sh.generalised().T for sh, i in zip(shapes, choice)]
    nv = sum(len(g) for g in gens)
    # variables: convex weights per piece vertex, then s
    a_eq = np.zeros((3 + len(gens), nv + 1))
    col = 0
    for k, g in enumerate(gens):
        a_eq[:3, col:col + len(g)] = g.T / scale[:, None]
        a_eq[3 + k, col:col + len(g)] = 1.0
        col += len(g)
    a_eq[:3, -1] = -w / scale
    b_eq = np.concatenate([c / scale, np.ones(len(gens))])
    cost = np.zeros(nv + 1)
    cost[-1] = -1.0
    res = linprog(cost, A_eq=a_eq, b_eq=b_eq, bounds=[(0, None)] * nv + [(-1e4, 1e4)], method="highs")
    return res.x[-1] if res.status == 0 else -np.inf


def test_six_azimuths_with_forbidden_sectors_match_enumerated_lps():
    """l6_drillship: 6 azimuths, each with DNV forbidden sectors (hundreds of piece combinations)."""
    import itertools

    layout = load_thrusters(DATA / "l6_drillship.toml")
    case = failure_cases(layout)[0]
    shapes = case_shapes(layout, case, "cppp", 48)
    assert np.prod([len(sh.pieces) for sh in shapes]) >= 64
    th = np.radians([0.0, 35.0, 90.0, 200.0])
    w = np.stack([np.cos(th), np.sin(th), 30.0 * np.sin(th)], 1) * 2000.0
    c = np.zeros_like(w)
    _, lim = exits.polynomial_limits(shapes, c, w, np.zeros_like(w), 60.0)
    for k in range(len(th)):
        best = max(_lp_limit(shapes, ch, -c[k], -w[k]) for ch in itertools.product(*[range(len(sh.pieces)) for sh in shapes]))
        v_ref = np.sqrt(min(best, 3600.0))
        # the LP uses the 48-segment inner polygons; the solver's arcs are exact (bracket ≈ 0.1 %)
        assert v_ref - 1e-3 <= lim.v[k] <= v_ref * 1.003 + 1e-3, k


def test_allocation_at_the_limit_is_feasible_and_balances_the_load():
    layout = load_thrusters(DATA / "l6_drillship.toml")
    shapes = case_shapes(layout, failure_cases(layout)[1], "cppp", 128)
    c, w, d = _paths(90, 3, True)
    _, lim = exits.polynomial_limits(shapes, c * 0.2, w, d, 60.0)
    held = (lim.v > 0) & (lim.v < 60.0)
    s = lim.v[held] ** 2
    load = -(c[held] * 0.2 + s[:, None] * w[held] + (s ** 2)[:, None] * d[held])
    total = np.einsum("ij,mtj->mi", np.zeros((3, 2)), lim.forces[held])
    for t, sh in enumerate(shapes):
        total += lim.forces[held, t] @ sh.generalised().T
        u = sh.utilisation(lim.forces[held, t])
        assert np.all(u <= 1.0 + 1e-5), (sh.name, u.max(), np.degrees(np.arctan2(*lim.forces[held, t][np.argmax(u)][::-1])))
    # 1e-4 of the largest thrust in X and Y; in yaw, times the largest lever arm (N·m, not N)
    arm = max(np.hypot(sh.x, sh.y) for sh in shapes)
    tol = 1e-4 * max(sh.t_forward for sh in shapes) * np.array([1.0, 1.0, arm])
    assert np.all(np.abs(total - load) <= tol), np.abs(total - load).max(axis=0)


def test_holds_is_the_union_membership():
    layout = load_thrusters(ROOT / "pipelines" / "container_thrusters.toml")
    for case in failure_cases(layout)[:4]:
        shapes = case_shapes(layout, case, "cppp", 256)
        tab = piece_tables(shapes)
        rng = np.random.default_rng(7)
        tau = rng.normal(size=(200, 3)) * np.array([4e5, 4e5, 3e7])
        ref = AttainableSet(shapes).margin(tau)
        got = exits.holds(tab, tau)
        clear = np.abs(ref) > 1e-3 * tab.scale            # away from the boundary (polygon vs arcs)
        assert np.array_equal(got[clear], ref[clear] <= 0), case.name


def test_compiled_kernel_matches_the_numpy_reference(monkeypatch):
    from shipid.thrusters import path_kernel, path_limit

    if not path_kernel.AVAILABLE:
        pytest.skip("numba not installed")
    layout = load_thrusters(DATA / "l5_symmetric.toml")
    shapes = case_shapes(layout, failure_cases(layout)[1], "cppp", 128)
    c, w, d = _paths(48, 5, True)
    _, fast = exits.polynomial_limits(shapes, c, w, d, 60.0)
    monkeypatch.setattr(path_limit, "USE_KERNEL", False)
    _, ref = exits.polynomial_limits(shapes, c, w, d, 60.0)
    np.testing.assert_allclose(fast.v, ref.v, atol=2e-3)


def test_mirror_symmetric_layout_gives_mirror_symmetric_limits():
    """l5_symmetric is symmetric about the centre plane: a load mirrored in Y and N has the same limit."""
    layout = load_thrusters(DATA / "l5_symmetric.toml")
    shapes = case_shapes(layout, failure_cases(layout)[0], "cppp", 128)
    pos = sorted((t.x, t.y) for t in layout.thrusters)
    assert pos == sorted((x, -y) for x, y in pos)                       # the layout is mirror-symmetric
    c, w, d = _paths(60, 11, True)
    mirror = np.array([1.0, -1.0, -1.0])
    _, lim = exits.polynomial_limits(shapes, c, w, d, 60.0)
    _, lim_m = exits.polynomial_limits(shapes, c * mirror, w * mirror, d * mirror, 60.0)
    np.testing.assert_allclose(lim.v, lim_m.v, atol=2e-3)


def test_more_thrust_never_lowers_a_limit():
    layout = load_thrusters(ROOT / "pipelines" / "container_thrusters.toml")
    case = failure_cases(layout)[0]
    shapes = case_shapes(layout, case, "cppp", 128)
    c, w, d = _paths(60, 13, True)
    _, base = exits.polynomial_limits(shapes, c, w, d, 60.0)
    from dataclasses import replace

    stronger = [replace(sh, pieces=[p * 1.2 for p in sh.pieces], t_forward=sh.t_forward * 1.2,
                        t_reverse=sh.t_reverse * 1.2,
                        radius_fn=(lambda phi, fn=sh.radius_fn: 1.2 * fn(phi))) for sh in shapes]
    _, more = exits.polynomial_limits(stronger, c, w, d, 60.0)
    held = base.v >= 0
    assert np.all(more.v[held] >= base.v[held] - 2e-3)
    assert np.mean(more.v[held] > base.v[held] + 1e-3) > 0.5          # and mostly raises it


@pytest.mark.parametrize("name", ["l6_drillship.toml", "l6_semisub.toml"])
def test_the_yes_no_search_agrees_with_the_exact_gauge(name):
    """``holds`` asks only whether a load is deliverable: its branch and bound stops a row at the first leaf
    that delivers the load and does not branch nodes that cannot; the answer is the exact gauge's, on loads
    spread over every direction and scaled to straddle each one's limit (forbidden sectors, many pieces)."""
    layout = load_thrusters(DATA / name)
    shapes = case_shapes(layout, failure_cases(layout)[0], "cppp", 128)
    tab = piece_tables(shapes)
    rng = np.random.default_rng(11)
    unit = rng.normal(size=(240, 3)) * np.array([1.0, 1.0, 40.0]) * 2e5          # N, N·m
    g = exits.gauge(tab, unit, box=100.0)                   # the largest multiple of each load that holds
    assert (g > 0.05).all() and (g < 100.0).all()
    scale = g * rng.choice([0.9, 0.99, 0.999, 1.001, 1.01, 1.1], size=g.size)
    got = exits.holds(tab, unit * scale[:, None])
    assert np.array_equal(got, scale <= g), np.flatnonzero(got != (scale <= g))

"""The primal-dual path kernel (:mod:`shipid.thrusters.path_pd`): the barrier's answers, the LP's answers on
layouts with forbidden sectors, and the hand-over of the rows it does not close."""
from pathlib import Path

import numpy as np
import pytest

from shipid.capability import exits
from shipid.thrusters import load_thrusters, path_kernel, path_limit, path_pd
from shipid.thrusters.attainable import AttainableSet
from shipid.thrusters.cases import case_shapes, failure_cases
from shipid.thrusters.convex_pieces import piece_tables
from shipid.thrusters.path_limit import PolyPath

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "capability" / "data"

pytestmark = pytest.mark.skipif(not path_pd.AVAILABLE, reason="numba not installed")


def _rows(tab, m, seed, curved):
    """m rows of the root relaxation on paths c + x w + x² d in every direction (solver units)."""
    rng = np.random.default_rng(seed)
    th = np.linspace(0.0, 2 * np.pi, m, endpoint=False)
    w = np.stack([np.cos(th), np.sin(th), 0.3 * np.sin(2 * th)], 1) * 3.0
    c = rng.normal(size=(m, 3)) * 0.2
    d = np.stack([np.cos(th), 0.6 * np.sin(th), 0.1 * np.sin(th)], 1) * (0.5 if curved else 0.0)
    pid = np.zeros((m, len(tab.n_pieces)), dtype=np.int64)
    A, b, R, G, _, z0 = path_limit._gather(tab, pid, False)
    return A, b, R, G, z0, np.arange(m), PolyPath(c, w, d, np.ones((m, len(tab.n_pieces))))


@pytest.mark.parametrize("name, curved", [("l6_drillship.toml", True), ("l6_semisub.toml", False),
                                          ("l8_four_azimuths_four_tunnels.toml", True)])
def test_converged_rows_give_the_barriers_x_within_the_gap(name, curved):
    layout = load_thrusters(DATA / name)
    tab = piece_tables(case_shapes(layout, failure_cases(layout)[0], "cppp", 128))
    A, b, R, G, z0, prow, path = _rows(tab, 180, 3, curved)
    nu = float((np.abs(A).sum(axis=-1) > 0).sum(axis=(1, 2)).max() + (R > 0).sum(axis=1).max() + 2)
    xb, _, _, okb = path_kernel.barrier_rows(A, b, R, G, z0, prow, path, 1.25, path_limit.GAP,
                                             max(1.0, 0.01 * nu / path_limit.GAP ** 0.5), 30, 25.0)
    xp, yp, _, okp = path_pd.pd_rows(A, b, R, G, z0, prow, path, 1.25, path_limit.GAP)
    both = okb & okp
    assert okp.mean() > 0.95                                  # the fallback is the exception
    assert both.sum() > 0.9 * len(xb)
    # both are within the gap below the same maximum
    assert np.all(np.abs(xp[both] - xb[both]) <= 2.0 * path_limit.GAP), np.abs(xp - xb)[both].max()
    # fewer Newton steps than the barrier: the point of the kernel
    steps_pd = path_pd.last_steps[okp].mean()
    assert steps_pd < 0.6 * path_kernel.last_steps.mean()
    # the point it returns balances the path's load
    tau, _, beta, _ = path(prow, xp)
    delivered = np.einsum("rtik,rtk->ri", G * beta[..., None, None], yp)
    assert np.abs(delivered - tau)[okp].max() <= 1e-8 + 1e-7 * np.abs(tau).max()


def _lp_gauge(shapes, choices, tau):
    """The largest x with x·τ a sum of one polygon point per thruster, over every piece combination (HiGHS)."""
    from scipy.optimize import linprog

    scale = np.array([1e5, 1e5, 1e7])
    best = -np.inf
    for choice in choices:
        gens = [sh.pieces[i] @ sh.generalised().T for sh, i in zip(shapes, choice)]
        a_eq = np.hstack([np.hstack([g.T for g in gens]) / scale[:, None], -(tau / scale)[:, None]])
        nv = a_eq.shape[1] - 1
        a_ub = np.zeros((len(gens), nv + 1))
        off = 0
        for k, g in enumerate(gens):
            a_ub[k, off:off + len(g)] = 1.0
            off += len(g)
        cost = np.zeros(nv + 1)
        cost[-1] = -1.0
        res = linprog(cost, A_ub=a_ub, b_ub=np.ones(len(gens)), A_eq=a_eq, b_eq=np.zeros(3),
                      bounds=[(0, None)] * nv + [(0, 1e3)], method="highs")
        if res.status == 0:
            best = max(best, res.x[-1])
    return best


def test_gauges_with_forbidden_sectors_agree_with_lp_over_every_combination():
    """The five-azimuth layout with AZ4 failed (forbidden sectors: 36 piece combinations): each gauge of 60
    loads from the beam sector is the LP's over every combination on 1024-gons (within 1e-5 of the true
    discs), to 1e-4.  The barrier alone was 1 % pessimistic on two of them (its branch and bound lost the
    best leaf; DNV u 1.009 against the LP's 1.0006 on the Level 1 sweep)."""
    layout = load_thrusters(DATA / "l7_five_azimuths_two_tunnels.toml")
    case = [c for c in failure_cases(layout) if c.name == "fail AZ4"][0]
    fine = case_shapes(layout, case, "dnv-l1", 1024)
    choices = AttainableSet(case_shapes(layout, case, "dnv-l1", 64)).combo_choice
    assert len(choices) == 36
    tab = piece_tables(case_shapes(layout, case, "dnv-l1", 128))
    rng = np.random.default_rng(5)
    th = np.radians(np.linspace(60.0, 130.0, 60))
    tau = np.stack([np.cos(th), np.sin(th), 30.0 * rng.normal(size=th.size)], 1) * 4e5
    got = exits.gauge(tab, tau, box=1e3)
    want = np.array([_lp_gauge(fine, choices, t) for t in tau])
    np.testing.assert_allclose(got, want, rtol=1e-4)


def test_a_row_it_cannot_close_is_left_to_the_barrier():
    """A lone tunnel thruster and a surge load on every point of the path: no x balances it.  The
    primal-dual kernel reports the rows as not converged and the solver's answer is the barrier's own."""
    layout = load_thrusters(DATA / "l3_tunnel_two_azimuths.toml")
    shapes = [sh for sh in case_shapes(layout, failure_cases(layout)[0], "cppp", 128) if sh.kind != "azimuth"][:1]
    tab = piece_tables(shapes)
    m = 3
    c = np.array([[0.5, 0.0, 0.0], [0.5, 0.1, 0.0], [0.2, 0.0, 0.01]])
    w = np.array([[0.1, 0.0, 0.0], [0.1, 1e-3, 0.0], [0.05, 0.0, 1e-3]])      # x = −5 would be needed: outside the box
    path = PolyPath(c, w, np.zeros((m, 3)), np.ones((m, 1)))
    pid = np.ones((m, 1), dtype=np.int64)
    A, b, R, G, _, z0 = path_limit._gather(tab, pid, False)
    _, _, _, ok = path_pd.pd_rows(A, b, R, G, z0, np.arange(m), path, 1.25, path_limit.GAP)
    assert not ok.any()
    x, _, _, ok_solver = path_limit._barrier(tab, pid, path, np.arange(m), 1.25)
    nu = float((np.abs(A).sum(axis=-1) > 0).sum(axis=(1, 2)).max() + (R > 0).sum(axis=1).max() + 2)
    xb, _, _, okb = path_kernel.barrier_rows(A, b, R, G, z0, np.arange(m), path, 1.25, path_limit.GAP,
                                             max(1.0, 0.01 * nu / path_limit.GAP ** 0.5), 30, 25.0)
    assert not ok_solver.any() and not okb.any()
    np.testing.assert_array_equal(x, xb)


def test_a_path_nearly_parallel_to_a_face_is_within_the_gap_or_handed_on():
    """A square piece |y₀|, |y₁| ≤ 1 and the path τ = (x, 1 − θ/2 + θx, 0): the maximum is x* = 0.5 exactly,
    and for small θ the equality's multiplier ν grows like 1/θ, so a force balance of 1e-8 alone moves x by
    |νᵀE| ≫ the gap.  Each row is within the gap of x* or not converged (and then the barrier's)."""
    th = np.array([1e-2, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5])
    m = th.size
    A = np.zeros((m, 1, 4, 2))
    A[:, 0] = [[0, 1], [0, -1], [1, 0], [-1, 0]]
    b, R, z0 = np.ones((m, 1, 4)), np.zeros((m, 1)), np.zeros((m, 1, 2))
    G = np.zeros((m, 1, 3, 2))
    G[:, 0, 0, 0] = G[:, 0, 1, 1] = 1.0
    c = np.zeros((m, 3))
    c[:, 1] = 1.0 - 0.5 * th
    w = np.zeros((m, 3))
    w[:, 0], w[:, 1] = 1.0, th
    path = PolyPath(c, w, np.zeros((m, 3)), np.ones((m, 1)))
    x, _, _, ok = path_pd.pd_rows(A, b, R, G, z0, np.arange(m), path, 1.25, path_limit.GAP)
    assert ok[:2].all()                                     # the ordinary ones converge
    assert np.all(~ok | (np.abs(x - 0.5) <= path_limit.GAP)), (x - 0.5, ok)


def test_a_tabulated_path_gives_the_polynomial_paths_limit():
    """Level 1's paths are tables (kind 1, linear between nodes): a straight path tabulated exactly gives the
    same x as the same path as a polynomial, to the gap, on the semi-sub's root nodes."""
    layout = load_thrusters(DATA / "l6_semisub.toml")
    tab = piece_tables(case_shapes(layout, failure_cases(layout)[0], "dnv-l1", 128))
    A, b, R, G, z0, prow, poly = _rows(tab, 120, 9, curved=False)
    nodes = 41
    xs = np.linspace(0.0, 1.25, nodes)
    tau = poly.c[:, None, :] + xs[None, :, None] * poly.w[:, None, :]
    table = path_limit.TablePath(tau, np.ones((len(prow), 1, len(tab.n_pieces))), 1.25)
    xp, _, _, okp = path_pd.pd_rows(A, b, R, G, z0, prow, poly, 1.25, path_limit.GAP)
    xt, _, _, okt = path_pd.pd_rows(A, b, R, G, z0, prow, table, 1.25, path_limit.GAP)
    both = okp & okt
    assert both.mean() > 0.95
    assert np.all(np.abs(xt[both] - xp[both]) <= 2.0 * path_limit.GAP)

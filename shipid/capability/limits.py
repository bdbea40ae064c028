"""Limiting wind speed per heading for one thruster case: exact (bracketed) limits and the allocation there.

Polynomial paths (loads c + s w + s² d in s = V²) are solved in closed form on the polygonal inner and
outer sets (:mod:`shipid.thrusters.attainable`): the true limit lies between the two, and the polygons
are refined until the bracket is narrower than ``tol`` (m/s).  Other paths (DNV Level 1's tabulated
environment, period-dependent drift tied to the wind) use a vectorised scan and bisection on the same
membership test.  The reported ``max_wind`` is the inner value: a wind the thrusters can certainly hold.
"""
from __future__ import annotations

import numpy as np

from shipid.thrusters.allocation import allocate
from shipid.thrusters.attainable import AttainableSet
from shipid.thrusters.cases import case_shapes

__all__ = ["solve_polynomial", "solve_scan", "limiting_details", "DOF_NAMES"]

DOF_NAMES = ("surge", "sway", "yaw")


def solve_polynomial(layout, case, method, paths, tol=0.01, v_max=60.0, n_seg=128, max_seg=1024):
    """Limits for each (c, w, d) environmental path (each (M, 3)); returns (shapes, aset, V_in, V_out, combo).

    The thrusters must deliver −L(s): the path handed to the attainable set is the negated load.
    V_in, V_out: (n_paths, M) m/s; −1 where the load at zero wind is already too much.
    """
    c = np.concatenate([-p[0] for p in paths])
    w = np.concatenate([-p[1] for p in paths])
    d = np.concatenate([-p[2] for p in paths])
    s_max = v_max ** 2
    seg = n_seg
    todo = np.arange(len(c))
    v_in = np.empty(len(c))
    v_out = np.empty(len(c))
    combo = np.empty(len(c), dtype=np.int64)
    while True:
        shapes = case_shapes(layout, case, method, seg)
        aset = AttainableSet(shapes)
        # only the points whose bracket is still too wide are recomputed: the polygons of a doubled
        # resolution contain the coarser ones, so the values stay consistent
        s_in, cb, _ = aset.limit(c[todo], w[todo], d[todo], s_max=s_max)
        s_out, _, _ = aset.limit(c[todo], w[todo], d[todo], outer=True, s_max=s_max)
        v_in[todo] = np.where(s_in >= 0, np.sqrt(np.maximum(s_in, 0.0)), -1.0)
        v_out[todo] = np.where(s_out >= 0, np.sqrt(np.maximum(s_out, 0.0)), -1.0)
        combo[todo] = cb
        gap = np.where((v_in[todo] >= 0) & (v_in[todo] < v_max), v_out[todo] - v_in[todo], 0.0)
        if gap.max(initial=0.0) <= tol or seg >= max_seg:
            break
        todo = todo[gap > tol]
        seg *= 2
    # combination indices are the same at every resolution (the pieces depend on sectors, not on seg)
    shape = (len(paths), -1)
    return shapes, aset, v_in.reshape(shape), v_out.reshape(shape), combo.reshape(shape)


def solve_scan(aset, demand, m, tol=0.01, v_max=60.0, dv=0.5, outer=False):
    """First wind speed where ``demand(V) -> (tau (M, 3), beta (M, T))`` is no longer deliverable.

    Scans V on a ``dv`` grid (vectorised over the M headings), then bisects the failing step to ``tol``.
    Returns V (M,) in m/s (−1 if not even V = 0 holds, ``v_max`` if never limited).
    """
    grid = np.arange(0.0, v_max + 1e-9, dv)
    ok_prev = None
    lo = np.full(m, np.nan)
    hi = np.full(m, np.nan)
    for k, v in enumerate(grid):
        tau, beta = demand(np.full(m, v))
        ok = aset.contains(tau, beta, outer=outer)
        if k == 0:
            lo = np.where(ok, 0.0, -1.0)
            hi = np.where(ok, np.nan, -1.0)
        else:
            newly = ok_prev & ~ok & np.isnan(hi)
            hi = np.where(newly, v, hi)
            lo = np.where(newly, grid[k - 1], lo)
        ok_prev = ok & np.isnan(hi) if k else ok
        if not np.isnan(hi).any():
            break
    never = np.isnan(hi)
    lo = np.where(never, v_max, lo)
    hi = np.where(never, v_max, hi)
    todo = (hi > lo) & (lo >= 0)
    while todo.any() and (hi - lo)[todo].max() > tol:
        mid = 0.5 * (lo + hi)
        tau, beta = demand(mid)
        ok = aset.contains(tau, beta, outer=outer)
        lo = np.where(todo & ok, mid, lo)
        hi = np.where(todo & ~ok, mid, hi)
    return lo


def limiting_details(shapes, aset, tau, beta=None, length=1.0, combo=None):
    """Allocation at a load ``tau`` (3,) at the limit: (forces (T, 2), utilisation (T,), limiting DOF, combo).

    The limiting DOF is the dominant component of the violated facet normal just past the limit, in
    force-equivalent units (yaw divided by ``length``).
    """
    beta = np.ones(len(shapes)) if beta is None else np.asarray(beta, float)
    best = None
    # the combination that reached the limit first; else those that contain the load
    order = [combo] if combo is not None and combo >= 0 else []
    order += [j for j in range(len(aset.combos)) if j not in order]
    for j in order:
        forces, u = allocate(shapes, aset.combo_choice[j], tau, beta)
        if forces is not None and (best is None or u < best[1]):
            best = (forces, u, j)
        if best is not None and best[1] <= 1.0 + 1e-4:
            break
    if best is None:
        return None, None, "", -1
    forces, u, j = best
    util = np.array([sh.utilisation(f) / b for sh, f, b in zip(shapes, forces, beta)])
    combo = aset.combos[j]
    h = combo.offsets(beta)
    g = combo.normals @ (np.asarray(tau) * 1.001) - h
    n = combo.normals[int(np.argmax(g))] * np.array([1.0, 1.0, length])
    return forces, util, DOF_NAMES[int(np.argmax(np.abs(n)))], j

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

__all__ = ["solve_polynomial", "solve_scan", "limiting_details", "facet_allocation", "DOF_NAMES"]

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


def solve_scan(aset, demand, theta, tol=0.01, v_max=60.0, dv=0.5, outer=False, block=24):
    """First wind speed where ``demand(V, θ) -> (tau (M, 3), beta (M, T) or None)`` is no longer deliverable.

    For paths that are not polynomial in V² (DNV Level 1: Hs, Tp and current interpolated in Table 2-1,
    period-dependent drift, ventilation losses).  The headings × a ``dv`` grid of wind speeds are checked
    in a few batched membership tests (``block`` speeds at a time, stopping once every heading has failed),
    then the failing step is closed by safeguarded regula falsi (Illinois) on the continuous margin of the
    union of pieces, to ``tol``/10 — the same first exit as a bisection, in a handful of evaluations.
    Returns V (M,) in m/s: the feasible end of the final bracket (−1 if not even V = 0 holds, ``v_max`` if
    never limited).
    """
    theta = np.asarray(theta, float)
    m = len(theta)
    grid = np.arange(0.0, v_max + 1e-9, dv)
    tol_in = 1e-9 * aset.scale

    def margin(v, th):
        tau, beta = demand(v, th)
        return aset.margin(tau, beta, outer=outer) - tol_in

    lo = np.full(m, np.nan)
    hi = np.full(m, np.nan)
    g_lo = np.zeros(m)
    g_hi = np.zeros(m)
    prev_ok = None
    for start in range(0, len(grid), block):
        todo = np.flatnonzero(np.isnan(hi))
        if todo.size == 0:
            break
        speeds = grid[start:start + block]
        vv = np.repeat(speeds[None, :], todo.size, axis=0)                   # (todo, B)
        tt = np.repeat(theta[todo, None], speeds.size, axis=1)
        g = margin(vv.ravel(), tt.ravel()).reshape(todo.size, speeds.size)
        ok = g <= 0.0
        if start == 0:
            bad0 = ~ok[:, 0]
            lo[todo[bad0]] = -1.0
            hi[todo[bad0]] = -1.0
            prev_ok = np.zeros(m, bool)
            prev_g = np.zeros(m)
            prev_ok[todo] = ok[:, 0]
            prev_g[todo] = g[:, 0]
        # first failing grid speed in this block, for headings that held at the previous one
        fail = ~ok
        first = np.where(fail.any(axis=1), fail.argmax(axis=1), -1)
        for r, k in enumerate(todo):
            if not np.isnan(hi[k]):
                continue
            j = first[r]
            if j < 0:
                prev_g[k] = g[r, -1]
                continue
            if start + j == 0:
                continue
            lo[k] = grid[start + j - 1]
            hi[k] = grid[start + j]
            g_lo[k] = g[r, j - 1] if j > 0 else prev_g[k]
            g_hi[k] = g[r, j]
            # every speed below held: the walk only ever needs the first failing step
        prev_g[todo] = g[:, -1]
    never = np.isnan(hi)
    lo[never] = v_max
    hi[never] = v_max
    active = (hi > lo) & (lo >= 0)
    side = np.zeros(m, int)                                                   # Illinois: which end stayed
    for _ in range(60):
        idx = np.flatnonzero(active & (hi - lo > 0.1 * tol))
        if idx.size == 0:
            break
        a, b, fa, fb = lo[idx], hi[idx], g_lo[idx], g_hi[idx]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = b - fb * (b - a) / (fb - fa)
        width = b - a
        unsafe = ~np.isfinite(x) | (x <= a + 0.01 * width) | (x >= b - 0.01 * width)
        x = np.where(unsafe, 0.5 * (a + b), x)
        gx = margin(x, theta[idx])
        ok = gx <= 0.0
        # update the bracket; halve the function value at an end that is kept twice (Illinois)
        keep_hi = ok
        lo[idx[ok]], g_lo[idx[ok]] = x[ok], gx[ok]
        hi[idx[~ok]], g_hi[idx[~ok]] = x[~ok], gx[~ok]
        s_new = np.where(keep_hi, 1, -1)
        again = side[idx] == s_new
        g_hi[idx[again & keep_hi]] *= 0.5
        g_lo[idx[again & ~keep_hi]] *= 0.5
        side[idx] = s_new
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
    if order:
        fast = facet_allocation(shapes, aset, order[0], tau, beta)
        if fast is not None and fast[1] <= 1.0 + 1e-4:
            best = (fast[0], fast[1], order[0])
            order = []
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


def facet_allocation(shapes, aset, j, tau, beta=None):
    """The allocation of a load ``tau`` on (or next to) the boundary of piece combination ``j``, read off
    the binding facet instead of an LP: on a facet with normal n every thruster's force lies on its
    piece's face in direction n (a vertex, or an edge); with exactly two edges the point is
    u·(Σ vertices + t₁e₁ + t₂e₂) = τ, a 3×3 linear system in (u, u·t₁, u·t₂).  u is the gauge of τ (the
    LP's least peak utilisation), and the decomposition is the LP's unique optimum.  Returns
    (forces (T, 2), u), or None where the facet is not of that kind (the caller then solves the LP).
    """
    beta = np.ones(len(shapes)) if beta is None else np.asarray(beta, float)
    combo = aset.combos[j]
    h = combo.offsets(beta)
    tau = np.asarray(tau, float)
    k = int(np.argmax(combo.normals @ tau - h))
    if h[k] <= 1e-9 * combo.scale:
        return None
    n = combo.normals[k]
    base3, parts, cols = np.zeros(3), [], []            # parts: (thruster, kind, data); cols: free directions
    for t, (sh, i) in enumerate(zip(shapes, aset.combo_choice[j])):
        v2 = sh.pieces[i] * beta[t]
        v3 = v2 @ sh.generalised().T
        proj = v3 @ n
        face = np.flatnonzero(proj >= proj.max() - 1e-9 * combo.scale)
        if len(face) == 1:                                # a vertex: fixed force
            base3 += v3[face[0]]
            parts.append(("vertex", v2[face[0]], None))
        elif len(face) == 2:                              # an edge: v_a + t (v_b − v_a), 0 ≤ t ≤ 1
            a, b = face
            base3 += v3[a]
            parts.append(("edge", v2[a], (len(cols), v2[b] - v2[a])))
            cols.append(v3[b] - v3[a])
        elif len(face) == len(v2) and len(v2) >= 3:      # the whole polygon: any force f in it
            parts.append(("polygon", v2, len(cols)))
            B = sh.generalised()
            cols.extend([B[:, 0], B[:, 1]])
        else:
            return None
    if len(cols) != 2:
        return None
    m = np.column_stack([base3, cols[0], cols[1]])
    scale = np.array([1.0, 1.0, max(1.0, max(abs(sh.x) for sh in shapes))])
    try:
        sol = np.linalg.solve(m / scale[:, None], tau / scale)
    except np.linalg.LinAlgError:
        return None
    u = float(sol[0])
    if not np.isfinite(u) or u <= 0:
        return None
    free = sol[1:] / u
    forces = []
    for kind, v, data in parts:
        if kind == "vertex":
            f = v
        elif kind == "edge":
            t = free[data[0]]
            if not -1e-9 <= t <= 1 + 1e-9:
                return None
            f = v + min(max(t, 0.0), 1.0) * data[1]
        else:
            f = free[data:data + 2]
            if not _in_polygon(v, f):
                return None
        forces.append(u * np.asarray(f, float))
    forces = np.array(forces)
    return forces, u


def _in_polygon(verts, point, rel=1e-9) -> bool:
    """Is ``point`` in the convex polygon ``verts`` (ordered, either orientation), within ``rel`` of its size?"""
    e = np.roll(verts, -1, axis=0) - verts
    cr = e[:, 0] * (point[1] - verts[:, 1]) - e[:, 1] * (point[0] - verts[:, 0])
    tol = rel * float(np.abs(verts).max()) ** 2
    return bool((cr >= -tol).all() or (cr <= tol).all())

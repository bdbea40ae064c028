"""Where a load path leaves one convex attainable set Σ_i β_i B_i P_i, from support functions only.

No H-form is built: each piece P_i is a :class:`~shipid.thrusters.support.PieceTable` entry (exact arcs,
corners, straight edges; SOFT chords for other curves), and the exit is the root of the optimality
system of the exit point.  At the exit v* of the path τ(v) with outward normal n,

    Σ_i β_i(v) B_i f_i(n) = τ(v),      f_i(n) = the point of P_i that maximises (B_iᵀn)·f,

where a thruster whose direction B_iᵀn is normal to a straight edge ("kink": tunnels, the sides of a
sector, the chord over a forbidden zone) contributes a free point of that edge, f = a + λe with
0 ≤ λ ≤ 1 and the constraint (B_i e)·n = 0.  The system is solved by Newton's method in (n, v, λ),
vectorised over paths, with an active set for the kinks: a step that carries a thruster's direction over
a kink stops there and makes it a constraint; a λ that leaves [0, 1] drops it again (the thruster sits at
that corner).  Arcs have the exact curvature R/|q|, so a few iterations suffice from a nearby normal.

Every converged row carries its own bracket: the inner value is the root itself (its point is a sum of
points of the pieces), the outer one is the first root of n·τ(v) = Σ β_i k_i h_i(B_iᵀn), the half-space
of the outer support (k_i ≥ 1 only for SOFT chords) that contains the true set.
"""
from __future__ import annotations

import numpy as np

from shipid.thrusters.support import ARC, SOFT

__all__ = ["PathSolution", "PolyPath", "solve_exit", "KMAX", "outer_exit"]

KMAX = 4            # kink slots per path (more is degenerate: the rows fail and are handled elsewhere)
MAXIT = 40
_DEBUG = False
_EPS_REG = 1e-11    # regularisation of the kink rows (several concurrent, parallel kinks stay solvable)


class PathSolution:
    """Result rows: v (M,) the exit (inner), n (M, 3), forces (M, T, 2) in the thrusters' frames,
    ok (M,) converged, exit (M,) outward crossing (False: the path enters there: it started outside),
    kink (M, T) thrusters on a straight edge, iterations."""

    def __init__(self, m, t):
        self.v = np.full(m, np.nan)
        self.n = np.zeros((m, 3))
        self.forces = np.zeros((m, t, 2))
        self.ok = np.zeros(m, bool)
        self.exit = np.zeros(m, bool)
        self.kink = np.zeros((m, t), bool)
        self.iterations = 0


def _unit(x):
    return x / np.maximum(np.linalg.norm(x, axis=-1, keepdims=True), 1e-300)


def _state_forces(table, pidc, present, bt, n, onkink, kbase, kedge, lam):
    q = np.einsum("tij,mj->mti", bt, n)
    f, rho, h, j, psi = table.evaluate(pidc, q)
    f = np.where(onkink[..., None], kbase + lam[..., None] * kedge, f)
    f = np.where(present[..., None], f, 0.0)
    h = np.where(present, h, 0.0)
    return q, f, rho, h, j, psi


def merit(table, pidc, present, bt, path, rows, n):
    """r(n): the first v ≥ 0 where the path leaves the half-space n·x ≤ Σ β_i h_i(B_iᵀn) (exact supports of
    the pieces): an upper bound of the exit, equal to it at the exit normal; 0 where τ(0) is outside."""
    q = np.einsum("tij,mj->mti", bt, n)
    h = np.where(present, table.support(pidc, q), 0.0)
    return path.halfspace_exit(rows, n, h, 0.0), h


def solve_exit(table, pid, bmat, path, n0, maxit=MAXIT):
    """Exit of the paths from the convex sets with pieces ``pid`` (M, T) (−1: no thruster).

    bmat (T, 3, 2): the generalised maps (scaled coordinates); ``path`` a :class:`PolyPath` (or an object
    with the same methods); n0 (M, 3) starting normals (e.g. a coarse polytope's binding facets).  The
    iteration is a descent on r(n) (:func:`merit`): Newton directions of the optimality system, a step
    that stops at the first kink it would cross when that is better, and a projected step along a kink
    when the Newton step crosses it at once.
    """
    pid = np.asarray(pid)
    m, t = pid.shape
    out = PathSolution(m, t)
    present = pid >= 0
    pidc = np.where(present, pid, 0)
    n = _unit(np.asarray(n0, float).copy())
    kslot = np.full((m, KMAX), -1, dtype=np.int64)          # thruster on a kink in each slot
    kbase = np.zeros((m, t, 2))
    kedge = np.zeros((m, t, 2))
    lam = np.zeros((m, t))
    onkink = np.zeros((m, t), bool)
    rows_all = np.arange(m)
    bt = np.transpose(bmat, (0, 2, 1))                        # (T, 2, 3): q = B_iᵀ n
    _seed_kinks(table, pidc, present, bt, n, kslot, onkink, kbase, kedge, lam)
    r_cur, _ = merit(table, pidc, present, bt, path, rows_all, n)
    active = np.isfinite(r_cur) & (r_cur > 0)
    done = np.zeros(m, bool)
    stall = np.zeros(m, np.int64)
    for it in range(maxit):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        out.iterations = it + 1
        nn, vv = n[idx], r_cur[idx]
        k = idx.size
        q, f, rho, _, j, psi = _state_forces(table, pidc[idx], present[idx], bt, nn, onkink[idx], kbase[idx],
                                             kedge[idx], lam[idx])
        ok_t = present[idx]
        kin = onkink[idx]
        tau, dtau, beta, dbeta = path(idx, vv)
        beta = np.where(ok_t, beta, 0.0)
        dbeta = np.where(ok_t, dbeta, 0.0)
        bf = np.einsum("tij,mtj->mti", bmat, f)               # (k, T, 3): B_i f_i
        res = np.einsum("mt,mti->mi", beta, bf) - tau          # (k, 3)
        qn = np.hypot(q[..., 0], q[..., 1])
        smooth = ok_t & ~kin & (rho > 0)
        tang = np.stack([-np.sin(psi), np.cos(psi)], axis=-1)
        bt3 = np.einsum("tij,mtj->mti", bmat, tang)            # (k, T, 3)
        wgt = np.where(smooth, beta * rho / np.maximum(qn, 1e-300), 0.0)
        jn = np.einsum("mt,mti,mtj->mij", wgt, bt3, bt3)       # (k, 3, 3)
        jv = np.einsum("mt,mti->mi", dbeta, bf) - dtau         # (k, 3)
        ks = kslot[idx]
        has = ks >= 0
        ksc = np.where(has, ks, 0)
        ke = np.take_along_axis(kedge[idx], ksc[..., None], axis=1)                 # (k, KMAX, 2)
        kb = np.take_along_axis(beta, ksc, axis=1)
        e3 = np.einsum("mkij,mkj->mki", bmat[ksc], ke)                               # B e (k, KMAX, 3)
        size = 4 + KMAX
        a = np.zeros((k, size, size))
        rhs = np.zeros((k, size))
        a[:, :3, :3] = jn + (1e-9 * (np.trace(jn, axis1=1, axis2=2) + 1e-3))[:, None, None] * np.eye(3)
        a[:, :3, 3] = jv
        a[:, :3, 4:] = np.where(has[:, None, :], (kb[..., None] * e3).transpose(0, 2, 1), 0.0)
        rhs[:, :3] = -res
        a[:, 3, :3] = nn                                       # n·Δn = 0 (unit normal)
        for s in range(KMAX):
            a[:, 4 + s, :3] = np.where(has[:, s, None], e3[:, s], 0.0)
            a[:, 4 + s, 4 + s] = np.where(has[:, s], -_EPS_REG * (np.linalg.norm(e3[:, s], axis=1) + 1.0), 1.0)
            rhs[:, 4 + s] = np.where(has[:, s], -np.einsum("mi,mi->m", e3[:, s], nn), 0.0)
        step = np.linalg.solve(a, rhs[..., None])[..., 0]
        dn, dl = step[:, :3], step[:, 4:]
        bad = ~np.all(np.isfinite(step), axis=1)
        dn[bad] = 0.0
        dl[bad] = 0.0
        rot = np.linalg.norm(dn, axis=1)
        alpha = np.minimum(1.0, 0.35 / np.maximum(rot, 1e-300))
        # first kink crossed by a thruster that is not on one, along n + α dn
        dq = np.einsum("tij,mj->mti", bt, dn)
        q_new = q + alpha[:, None, None] * dq
        psi_new = np.arctan2(q_new[..., 1], q_new[..., 0])
        dpsi = np.mod(psi_new - psi + np.pi, 2.0 * np.pi) - np.pi
        rel = np.mod(psi - table.start[pidc[idx]], 2.0 * np.pi)
        cand = ok_t & ~kin
        cross_f = cand & (dpsi > 0) & (dpsi >= table.next_kink[j] - rel)
        cross_b = cand & (dpsi < 0) & (-dpsi >= rel - table.prev_kink[j])
        krow = np.where(cross_f, table.next_kink_row[j], np.where(cross_b, table.prev_kink_row[j], -1))
        crossing = krow >= 0
        kre = table.kedge[np.maximum(krow, 0)]
        qe = np.einsum("mti,mti->mt", q, kre)
        dqe = np.einsum("mti,mti->mt", dq, kre)
        with np.errstate(divide="ignore", invalid="ignore"):
            frac = np.where(crossing & (np.abs(dqe) > 0), -qe / dqe, np.inf)
        frac = np.where(crossing, np.clip(frac, 0.0, np.inf), np.inf)
        ti = np.argmin(frac, axis=1)
        fc = frac[np.arange(k), ti]
        # λ of a kink leaving [0, 1]
        lam_k = np.take_along_axis(lam[idx], ksc, axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            lf = np.minimum(np.where(has & (dl > 0), (1.0 - lam_k) / dl, np.inf),
                            np.where(has & (dl < 0), -lam_k / dl, np.inf))
        si = np.argmin(lf, axis=1)
        fl = lf[np.arange(k), si]
        # candidate steps: (0) full, (1) to the first kink crossing, (2) to the first λ bound, (3) the full
        # step projected along the crossed kink (when it is crossed at once)
        alphas = np.stack([alpha, np.minimum(fc, alpha), np.minimum(fl, alpha)], axis=1)
        dirs = [dn, dn, dn]
        e_c = np.einsum("mij,mj->mi", bmat[ti], kre[np.arange(k), ti])
        dn_proj = dn - (np.einsum("mi,mi->m", dn, e_c) / np.maximum(np.einsum("mi,mi->m", e_c, e_c), 1e-300))[:, None] * e_c
        alphas = np.concatenate([alphas, np.minimum(1.0, 0.35 / np.maximum(np.linalg.norm(dn_proj, axis=1), 1e-300))[:, None]], axis=1)
        dirs.append(dn_proj)
        merits = np.full((k, 4), np.inf)
        cands = []
        for c in range(4):
            valid = (alphas[:, c] > 0) & np.isfinite(alphas[:, c])
            if c == 1:
                valid &= np.isfinite(fc) & (fc < alpha)
            if c == 2:
                valid &= np.isfinite(fl) & (fl < alpha)
            if c == 3:
                valid &= np.isfinite(fc) & (fc <= 1e-9)
            nc = _unit(nn + alphas[:, c, None] * dirs[c])
            cands.append(nc)
            sub = np.flatnonzero(valid)
            if sub.size:
                merits[sub, c] = merit(table, pidc[idx[sub]], present[idx[sub]], bt, path, idx[sub], nc[sub])[0]
        best = np.argmin(merits, axis=1)
        if _DEBUG:
            print("it", it, "r", vv, "merits", merits - vv[:, None], "fc", fc, "fl", fl, "alpha", alpha, "res", np.linalg.norm(res, axis=1), "kinks", ks, "lam", lam_k, "dl", dl)
        r_best = merits[np.arange(k), best]
        improve = r_best <= vv * (1.0 + 1e-13) + 1e-300
        # apply the chosen steps; λ does not enter r(n): where n stays, λ still takes its Newton step
        n_new = nn.copy()
        lam_new = lam[idx].copy()
        a_lam = np.where(improve, alphas[np.arange(k), np.minimum(best, 2)], 1.0)
        a_lam = np.where(improve & (best == 3), 0.0, a_lam)
        rr, ss = np.nonzero(has)
        lam_new[rr, ks[rr, ss]] = lam_k[rr, ss] + a_lam[rr] * dl[rr, ss]
        for c in range(4):
            rows = np.flatnonzero(improve & (best == c))
            if rows.size:
                n_new[rows] = cands[c][rows]
        # activations (stopped at a crossing, or projected along it)
        act = improve & ((best == 1) | (best == 3))
        free_slot = np.argmax(~has, axis=1)
        slot_ok = (~has).any(axis=1)
        for r in np.flatnonzero(act & slot_ok):
            g = idx[r]
            tt = ti[r]
            row = krow[r, tt]
            kslot[g, free_slot[r]] = tt
            onkink[g, tt] = True
            kedge[g, tt] = table.kedge[row]
            kbase[g, tt] = table.a[row] - table.kedge[row]
            lam_new[r, tt] = 0.0 if cross_f[r, tt] else 1.0
        # drop a kink whose λ reached a bound (the thruster stays at that corner): nudge n to that side
        dropl = improve & (best == 2)
        for r in np.flatnonzero(dropl):
            g = idx[r]
            s = si[r]
            tt = kslot[g, s]
            hi_side = lam_new[r, tt] > 0.5
            kslot[g, s] = -1
            onkink[g, tt] = False
            e3v = bmat[tt] @ kedge[g, tt]
            n_new[r] = _unit(n_new[r] + (1.0 if hi_side else -1.0) * 1e-10 * e3v / max(np.linalg.norm(e3v), 1e-300))
        lam[idx] = np.clip(lam_new, 0.0, 1.0)
        n[idx] = n_new
        r_new = np.where(improve, np.minimum(r_best, vv), vv)
        gain = vv - r_new
        r_cur[idx] = r_new
        rnorm = np.linalg.norm(res, axis=1)
        stall[idx] = np.where(gain <= 1e-15 * np.maximum(vv, 1e-300), stall[idx] + 1, 0)
        conv = ((rnorm <= 1e-11) & (gain <= 1e-14 * np.maximum(vv, 1e-300))) | (stall[idx] >= 3) \
            | (r_new <= 0.0) | ~np.isfinite(r_new)
        done[idx[conv]] = True
        active[idx[conv]] = False
    # final state: forces, exit direction, residual
    q, f, _, _, _, _ = _state_forces(table, pidc, present, bt, n, onkink, kbase, kedge, lam)
    v = r_cur
    vfin = np.where(np.isfinite(v), v, 0.0)
    tau, dtau, beta, dbeta = path(rows_all, vfin)
    beta = np.where(present, beta, 0.0)
    dbeta = np.where(present, dbeta, 0.0)
    bf = np.einsum("tij,mtj->mti", bmat, f)
    res = np.linalg.norm(np.einsum("mt,mti->mi", beta, bf) - tau, axis=1)
    drift = np.einsum("mi,mi->m", n, dtau - np.einsum("mt,mti->mi", dbeta, bf))
    out.v = v
    out.n = n
    out.forces = f * beta[..., None]
    out.residual = res
    out.ok = res <= 1e-9
    out.exit = drift > 0
    out.kink = onkink
    return out


def _seed_kinks(table, pidc, present, bt, n, kslot, onkink, kbase, kedge, lam, rel_tol=1e-9):
    """Thrusters whose starting direction lies on a kink (e.g. a coarse facet's own edges) start on it."""
    q = np.einsum("tij,mj->mti", bt, n)
    psi = np.arctan2(q[..., 1], q[..., 0])
    j, rel = table.lookup(pidc, psi)
    qn = np.hypot(q[..., 0], q[..., 1])
    for row in (np.where(table.kink[j], j, -1), table.next_kink_row[j], table.prev_kink_row[j]):
        valid = present & (row >= 0) & ~onkink
        e = table.kedge[np.maximum(row, 0)]
        on = valid & (np.abs(np.einsum("mti,mti->mt", q, e)) <= rel_tol * qn * np.hypot(e[..., 0], e[..., 1]))
        for r, tt in zip(*np.nonzero(on)):
            free = np.flatnonzero(kslot[r] < 0)
            if free.size == 0 or onkink[r, tt]:
                continue
            kslot[r, free[0]] = tt
            onkink[r, tt] = True
            kedge[r, tt] = table.kedge[row[r, tt]]
            kbase[r, tt] = table.a[row[r, tt]] - table.kedge[row[r, tt]]
            lam[r, tt] = 0.5


class PolyPath:
    """τ(v) = c + v w + v² d with constant thrust factors β (M, T): the CPPP load paths (v = V²/v_scale)."""

    polynomial = True

    def __init__(self, c, w, d, beta):
        self.c, self.w, self.d = (np.asarray(x, float) for x in (c, w, d))
        self.beta = np.asarray(beta, float)

    def __call__(self, rows, v):
        v = np.asarray(v, float)[:, None]
        c, w, d = self.c[rows], self.w[rows], self.d[rows]
        return c + v * w + v * v * d, w + 2.0 * v * d, self.beta[rows], np.zeros_like(self.beta[rows])

    def shifted(self, rows, v0):
        """The same paths restarted at v0: τ(v0 + u) as a path in u."""
        v0 = np.asarray(v0, float)[:, None]
        c, w, d = self.c[rows], self.w[rows], self.d[rows]
        return PolyPath(c + v0 * w + v0 * v0 * d, w + 2.0 * v0 * d, d, self.beta[rows])

    def halfspace_exit(self, rows, n, h, v_from):
        """First root ≥ v_from of n·τ(v) = Σ_i β_i h_i (the exit from that half-space); inf if none."""
        hsum = np.sum(self.beta[rows] * h, axis=1)
        a = np.einsum("mi,mi->m", n, self.d[rows])
        b = np.einsum("mi,mi->m", n, self.w[rows])
        g = np.einsum("mi,mi->m", n, self.c[rows]) - hsum
        return _first_root(a, b, g, v_from)


def _first_root(a, b, c, x0):
    """Smallest root ≥ x0 of a x² + b x + c (inf if none; x0 where the value at x0 is already ≥ 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4.0 * a * c
        sq = np.sqrt(np.maximum(disc, 0.0))
        # numerically stable pair of roots
        qv = -0.5 * (b + np.where(b >= 0, sq, -sq))
        r1 = np.where(qv != 0, c / qv, np.inf)
        r2 = np.where(a != 0, qv / a, np.where(b != 0, -c / b, np.inf))
    lo, hi = np.minimum(r1, r2), np.maximum(r1, r2)
    lo = np.where(disc < 0, np.inf, lo)
    hi = np.where(disc < 0, np.inf, hi)
    val0 = a * x0 * x0 + b * x0 + c
    out = np.where(lo >= x0, lo, np.where(hi >= x0, hi, np.inf))
    return np.where(val0 >= 0, x0, out)


def outer_exit(table, pid, bmat, path, rows, n, v, beta_outer=None):
    """The outer bound of the exit: first root after ``v`` of n·τ(v') = Σ β_i k_i h_i(B_iᵀn), the
    half-space of the outer support in the converged direction n (it contains the true set)."""
    pid = np.asarray(pid)
    present = pid >= 0
    pidc = np.where(present, pid, 0)
    bt = np.transpose(bmat, (0, 2, 1))
    q = np.einsum("tij,mj->mti", bt, n)
    h = np.where(present, table.support(pidc, q) * table.outer[pidc], 0.0)
    if beta_outer is not None:
        h = h * beta_outer
    if getattr(path, "polynomial", False):
        return path.halfspace_exit(rows, n, h, v)
    x = v.copy()
    for _ in range(8):                      # scalar Newton on g(x) = n·τ(x) − Σ β(x) k h
        tau, dtau, beta, dbeta = path(rows, x)
        g = np.einsum("mi,mi->m", n, tau) - np.sum(np.where(present, beta, 0.0) * h, axis=1)
        dg = np.einsum("mi,mi->m", n, dtau) - np.sum(np.where(present, dbeta, 0.0) * h, axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            stepx = np.where((dg > 0) & (g < 0), -g / dg, 0.0)
        x = x + stepx
    return x

"""The largest point of a load path a thruster layout can hold: a batched barrier method with branch and bound.

For one choice of convex piece per thruster (:mod:`.convex_pieces`) the problem

    maximise x   subject to   Σ_t β_t(x) G_t y_t = τ(x),   y_t in piece t,

is solved for many paths at once (headings × currents × cases as rows), first by a primal-dual
interior-point kernel (Mehrotra's predictor-corrector, :mod:`.path_pd`: about a third of the Newton steps),
and for the rows it does not close by an infeasible-start Newton method on the logarithmic barrier (Boyd &
Vandenberghe, §10.3 and §11.3; :mod:`.path_kernel`, and its numpy version here).  The per-thruster blocks are
2×2, so each Newton step reduces to one 3×3 system per row: the cost grows linearly with the number of
thrusters and nothing is built whose size grows with the resolution or with combinations of pieces.
Arcs are exact (a disc constraint), so there is no polygon error to bracket except for curved edges that
are neither circles nor straight (``PieceTables.soft``).

Forbidden sectors make a thruster's set a union of pieces.  The search starts from the convex hull of
each union and branches only where the optimum puts a thruster's force outside all of its pieces
(typically a thruster on the chord across a forbidden sector): children fix that thruster to each of its
pieces, a node whose bound is below the best feasible value of its row is dropped.  The answer is the
exact maximum over piece combinations, found with a handful of combinations per row instead of all.
"""
from __future__ import annotations

import logging

import numpy as np

from shipid.errors import InputError
from shipid.thrusters import path_kernel, path_pd

__all__ = ["PathSolution", "PolyPath", "TablePath", "solve_paths", "MAX_NODES"]

MAX_NODES = 400_000         # live branch-and-bound nodes at one level (memory bound: ~ 2 kB per node)
_MU = 25.0
_T0 = 1.0
_NEWTON = 30                # Newton steps per stage at most
GAP = 3e-6                  # barrier duality gap on x at the end (x is scaled to about 1 at the search's top)
USE_KERNEL = True           # the compiled row loop (numba) when available; the numpy version otherwise
USE_PD = True               # with the kernel: the primal-dual rows first (:mod:`.path_pd`), the barrier for the rest
_DEBUG = False              # trace the barrier's iterations on the logger shipid.thrusters.path_limit (DEBUG)
_log = logging.getLogger(__name__)
_TRACE = None
_MEMBER_TOL = 2e-6          # force units: a force this close to a piece counts as in it


class PolyPath:
    """τ(x) = c + x w + x² d (each (M, 3), solver units) with constant thrust factors β (M, T)."""

    kind = 0

    def __init__(self, c, w, d, beta):
        self.c, self.w, self.d = (np.ascontiguousarray(a, dtype=float) for a in (c, w, d))
        self.beta = np.ascontiguousarray(beta, dtype=float)

    def __call__(self, rows, x):
        xx = x[:, None]
        return (self.c[rows] + xx * self.w[rows] + xx * xx * self.d[rows], self.w[rows] + 2.0 * xx * self.d[rows],
                self.beta[rows], np.zeros_like(self.beta[rows]))


class TablePath:
    """τ (M, N, 3) and β (M, N, T) (or (M, 1, T): constant) on the uniform grid x = 0 … ``top`` (N nodes),
    linear in between (the first and last segments extended outside)."""

    kind = 1

    def __init__(self, tau, beta, top):
        self.tau = np.ascontiguousarray(tau, dtype=float)
        self.beta = np.ascontiguousarray(beta, dtype=float)
        self.top = float(top)

    def __call__(self, rows, x):
        n = self.tau.shape[1]
        h = self.top / (n - 1)
        j = np.clip(np.floor(x / h).astype(np.int64), 0, n - 2)
        f = (x / h - j)[:, None]
        t0, t1 = self.tau[rows, j], self.tau[rows, j + 1]
        if self.beta.shape[1] == 1:
            b = self.beta[rows, 0]
            return t0 + f * (t1 - t0), (t1 - t0) / h, b, np.zeros_like(b)
        b0, b1 = self.beta[rows, j], self.beta[rows, j + 1]
        return t0 + f * (t1 - t0), (t1 - t0) / h, b0 + f * (b1 - b0), (b1 - b0) / h


class PathSolution:
    """Per path row: ``x`` (the largest holdable point of the path; nan where no point is held),
    ``forces`` (M, T, 2) in N in each thruster's frame, ``normal`` (M, 3) the dual direction (X, Y, N per
    unit force), ``assignment`` (M, T) the pieces (0: hull of a single-piece thruster), ``nodes`` the
    number of barrier problems solved."""

    def __init__(self, m, t):
        self.x = np.full(m, np.nan)
        self.forces = np.zeros((m, t, 2))
        self.normal = np.zeros((m, 3))
        self.assignment = np.zeros((m, t), dtype=np.int64)
        self.nodes = 0
        self.levels = 0


def _gather(tab, pid, outer):
    ti = np.arange(pid.shape[1])[None, :]
    A = tab.A[ti, pid]
    b = tab.b[ti, pid]
    if outer:
        b = b * tab.outer[ti, pid][..., None]
    return A, b, tab.R[ti, pid], tab.G[ti, pid], tab.P[ti, pid], tab.z0[ti, pid].copy()


def _barrier(tab, pid, path, prow, xbox, outer=False, gap=GAP, gap_root=0.0):
    """Barrier solution for nodes with pieces ``pid`` (N, T) on path rows ``prow`` (N,); the duality gap
    on x at the end is max(``gap``, ``gap_root``·√x) with the kernel (``gap`` in the numpy version).

    Returns (x (N,), y (N, T, 2), lam (N, 3), ok (N,)).  The 2-vectors are kept as separate component
    arrays: with inner dimensions of 2 and 3, elementwise arithmetic is several times faster than einsum.
    """
    A, b, R, G, _, y = _gather(tab, pid, outer)
    n, t = pid.shape
    nu_max = float(np.count_nonzero(np.abs(A).sum(axis=-1) > 0, axis=(1, 2)).max(initial=0)
                   + (R > 0).sum(axis=1).max(initial=0) + 2)
    if USE_KERNEL and path_kernel.AVAILABLE and hasattr(path, "kind"):
        t0_main = max(_T0, 0.01 * nu_max / gap ** 0.5)
        if not USE_PD:
            return path_kernel.barrier_rows(A, b, R, G, y, prow, path, xbox, gap, t0_main, _NEWTON, _MU, gap_root)
        x, yy, lam, ok = path_pd.pd_rows(A, b, R, G, y, prow, path, xbox, gap, gap_root)
        redo = np.flatnonzero(~ok)
        if redo.size:
            # rows the primal-dual kernel did not close (an infeasible node, or ill-conditioning at the end):
            # the barrier decides them
            xr, yr, lr, okr = path_kernel.barrier_rows(A[redo], b[redo], R[redo], G[redo], y[redo], prow[redo], path,
                                                       xbox, gap, t0_main, _NEWTON, _MU, gap_root)
            x[redo], yy[redo], lam[redo], ok[redo] = xr, yr, lr, okr
        return x, yy, lam, ok
    A0, A1 = A[..., 0], A[..., 1]                     # (n, T, K)
    G0, G1 = G[..., 0], G[..., 1]                     # (n, T, 3)
    y0, y1 = y[..., 0].copy(), y[..., 1].copy()
    disc = R > 0
    x = np.zeros(n)
    lam = np.zeros((n, 3))
    nu = float(np.count_nonzero(np.abs(A).sum(axis=-1) > 0, axis=(1, 2)).max(initial=0) + disc.sum(axis=1).max(initial=0) + 2)
    X = float(xbox)

    def slacks(idx, u0, u1):
        sl = b[idx] - A0[idx] * u0[..., None] - A1[idx] * u1[..., None]
        nr = np.sqrt(u0 * u0 + u1 * u1)
        q = np.where(disc[idx], (R[idx] - nr) * (R[idx] + nr), 1.0)
        return sl, q

    def equality(idx, u0, u1, xx):
        tau, dtau, beta, dbeta = path(prow[idx], xx)
        g0, g1 = G0[idx], G1[idx]
        gy = g0 * u0[..., None] + g1 * u1[..., None]                    # (m, T, 3)
        E = (beta[..., None] * gy).sum(axis=1) - tau
        equality.tau_size = np.abs(tau).max(axis=1)
        return E, beta, (dbeta[..., None] * gy).sum(axis=1) - dtau

    # phase I: with a negligible objective and x held back, the Newton steps find a point that meets the
    # equality near the analytic centre before the objective pulls
    t_main = max(_T0, 0.01 * nu / gap ** 0.5)
    tpar = 1e-3
    phase1 = True
    ok = np.ones(n, bool)
    iterations = 0
    last = False
    # the last iterate of each row that met the equality: large t makes the 3×3 systems ill-conditioned
    # (a thruster pinned in a wedge's apex), and a drifting row falls back to it
    ck = [y0.copy(), y1.copy(), np.full(n, np.nan), lam.copy()]
    stopped = np.zeros(n, bool)
    while True:
        active = np.flatnonzero(ok & ~stopped)
        for _ in range(12 if phase1 else _NEWTON):
            if active.size == 0:
                break
            idx = active
            iterations += 1
            if _TRACE is not None:
                _TRACE.append((tpar, idx.size))
            u0, u1, xx, ll = y0[idx], y1[idx], x[idx], lam[idx]
            a0, a1 = A0[idx], A1[idx]
            dsc = disc[idx]
            sl, q = slacks(idx, u0, u1)
            isl = 1.0 / sl
            dq = np.where(dsc, 2.0 / q, 0.0)
            E, beta, jx = equality(idx, u0, u1, xx)
            met = np.abs(E).max(axis=1) <= np.minimum(1e-6, 1e-12 + 1e-3 * equality.tau_size)
            for arr, val in zip(ck, (u0, u1, xx, ll)):
                arr[idx[met]] = val[met]
            J0, J1 = beta[..., None] * G0[idx], beta[..., None] * G1[idx]   # (m, T, 3)
            gx = -tpar + 1.0 / (X - xx) - 1.0 / (X + xx)
            ry0 = (a0 * isl).sum(axis=2) + dq * u0 + (J0 * ll[:, None, :]).sum(axis=2)
            ry1 = (a1 * isl).sum(axis=2) + dq * u1 + (J1 * ll[:, None, :]).sum(axis=2)
            rx = gx + (jx * ll).sum(axis=1)
            w = isl * isl
            dd = np.where(dsc, 4.0 / (q * q), 0.0)
            h00 = (a0 * a0 * w).sum(axis=2) + dq + dd * u0 * u0
            h01 = (a0 * a1 * w).sum(axis=2) + dd * u0 * u1
            h11 = (a1 * a1 * w).sum(axis=2) + dq + dd * u1 * u1
            det = h00 * h11 - h01 * h01
            sane = (np.isfinite(det) & (det > 0)).all(axis=1) & (q > 0).all(axis=1)
            det = np.where(det > 0, det, 1.0)
            i00, i01, i11 = h11 / det, -h01 / det, h00 / det
            hx = 1.0 / (X - xx) ** 2 + 1.0 / (X + xx) ** 2
            if phase1:
                hx = hx + 1e3          # x nearly held: the path's curvature is not in the Newton model
            K0 = J0 * i00[..., None] + J1 * i01[..., None]
            K1 = J0 * i01[..., None] + J1 * i11[..., None]
            S = np.matmul(K0.transpose(0, 2, 1), J0) + np.matmul(K1.transpose(0, 2, 1), J1) \
                + jx[:, :, None] * jx[:, None, :] / hx[:, None, None]
            S += (1e-13 * np.trace(S, axis1=1, axis2=2) + 1e-300)[:, None, None] * np.eye(3)
            rhs = E - (K0 * ry0[..., None] + K1 * ry1[..., None]).sum(axis=1) - jx * (rx / hx)[:, None]
            dl = np.linalg.solve(S, rhs[..., None])[..., 0]
            v0 = ry0 + (J0 * dl[:, None, :]).sum(axis=2)
            v1 = ry1 + (J1 * dl[:, None, :]).sum(axis=2)
            dy0, dy1 = -(i00 * v0 + i01 * v1), -(i01 * v0 + i11 * v1)
            dx = -(rx + (jx * dl).sum(axis=1)) / hx
            # largest step that keeps every slack positive
            ady = a0 * dy0[..., None] + a1 * dy1[..., None]
            with np.errstate(divide="ignore", invalid="ignore"):
                a_lin = np.where(ady > 0, sl / ady, np.inf).min(axis=(1, 2), initial=np.inf)
                d2 = dy0 * dy0 + dy1 * dy1
                yd = u0 * dy0 + u1 * dy1
                root = (-yd + np.sqrt(yd * yd + d2 * q)) / d2
                a_disc = np.where(dsc & (d2 > 0), root, np.inf).min(axis=1, initial=np.inf)
                a_x = np.where(dx > 0, (X - xx) / dx, np.where(dx < 0, (X + xx) / -dx, np.inf))
            alpha = np.minimum(1.0, 0.99 * np.minimum(np.minimum(a_lin, a_disc), a_x))
            if _DEBUG:
                _log.debug("t=%.3g x=%.6g |E|=%.3g a=%.3g", tpar, xx[0], np.abs(E[0]).max(), alpha[0])
            # rounding can still put a trial point on the boundary at large t: halve the step there
            for _bt in range(6):
                slt, qt = slacks(idx, u0 + alpha[:, None] * dy0, u1 + alpha[:, None] * dy1)
                inside = (slt > 0).all(axis=(1, 2)) & (qt > 0).all(axis=1) & (np.abs(xx + alpha * dx) < X)
                if inside.all():
                    break
                alpha = np.where(inside, alpha, 0.5 * alpha)
            alpha = np.where(inside & sane, alpha, 0.0)
            # on a curved path a full step can overshoot the equality (the path's curvature is not in the
            # step): where the residual would grow, take the trial step that reduces it most
            e0 = np.abs(E).max(axis=1)
            Et, _, _ = equality(idx, u0 + alpha[:, None] * dy0, u1 + alpha[:, None] * dy1, xx + alpha * dx)
            worse = np.abs(Et).max(axis=1) > np.maximum(0.9 * e0, 1e-7)
            if worse.any():
                wi = np.flatnonzero(worse)
                trials = alpha[wi, None] * np.array([1.0, 0.5, 0.25, 0.125])[None, :]
                e_tr = np.empty_like(trials)
                e_tr[:, 0] = np.abs(Et[wi]).max(axis=1)
                for j in range(1, trials.shape[1]):
                    at = trials[:, j]
                    Ej, _, _ = equality(idx[wi], u0[wi] + at[:, None] * dy0[wi], u1[wi] + at[:, None] * dy1[wi],
                                        xx[wi] + at * dx[wi])
                    e_tr[:, j] = np.abs(Ej).max(axis=1)
                alpha[wi] = trials[np.arange(wi.size), np.argmin(e_tr, axis=1)]
            y0[idx] = u0 + alpha[:, None] * dy0
            y1[idx] = u1 + alpha[:, None] * dy1
            x[idx] = xx + alpha * dx
            lam[idx] = ll + alpha[:, None] * dl
            stopped[idx[~sane]] = True        # rounding at the boundary: stop there; the final check decides
            # centred enough (Newton decrement of the barrier problem): the next stage starts inside the
            # region of quadratic convergence of its own centre
            dec = (dy0 * dy0 * h00 + 2.0 * dy0 * dy1 * h01 + dy1 * dy1 * h11).sum(axis=1) + hx * dx * dx
            stalled = (np.abs(alpha * dx) <= 1e-9 * gap) & (np.abs(Et).max(axis=1) >= 0.5 * e0)
            small = ((dec <= (1e-6 if last else 1e-2)) & (e0 <= 1e-6)) | stalled
            if _TRACE is not None:
                _TRACE[-1] = (tpar, idx.size, idx, dec, e0, alpha, xx)
            active = idx[sane & (alpha > 0) & ~small]
        if _DEBUG:
            _log.debug("stage t %s, iterations so far %s", tpar, iterations)
        if phase1:
            with np.errstate(all="ignore"):
                E1, _, _ = equality(np.arange(n), y0, y1, x)
            phase1 = False
            tpar = t_main
            continue
        if last:
            break
        tpar *= _MU
        last = nu / tpar <= gap
    if _DEBUG:
        _log.debug("barrier iterations %s", iterations)
    with np.errstate(all="ignore"):
        E, _, _ = equality(np.arange(n), y0, y1, x)
        tau_size = equality.tau_size
    # a load that needs a force exactly on a piece's edge (a symmetric heading) has no interior point:
    # the equality then holds to ~1e-6 of the largest thrust; it must also hold relative to the load
    # itself, or a tiny load the thrusters cannot give at all (X with tunnels only) would pass
    e_tol = np.minimum(1e-5, 1e-12 + 1e-3 * tau_size)
    drift = ~(np.abs(E).max(axis=1) <= e_tol) | ~np.isfinite(x) | ~np.isfinite(y0).all(axis=1) | ~np.isfinite(y1).all(axis=1)
    back = drift & np.isfinite(ck[2])
    y0[back], y1[back], x[back], lam[back] = ck[0][back], ck[1][back], ck[2][back], ck[3][back]
    ok = (ok | back) & (~drift | back)
    return x, np.stack([y0, y1], axis=-1), lam, ok


def _to_piece(P, f0, f1):
    """z = Pᵀ f for 2×2 maps P (..., 2, 2) and forces (f0, f1) broadcast against them (explicit products:
    with inner dimensions of 2, several times faster than einsum)."""
    return P[..., 0, 0] * f0 + P[..., 1, 0] * f1, P[..., 0, 1] * f0 + P[..., 1, 1] * f1


def _project(tab, pid, f):
    """Forces (N, T, 2) moved onto their pieces ``pid`` where they are outside by the membership tolerance
    (a force accepted on a forbidden sector's edge is reported on the edge, not 1e-6 rad past it)."""
    ti = np.arange(pid.shape[1])[None, :]
    A, b, R, P = tab.A[ti, pid], tab.b[ti, pid], tab.R[ti, pid], tab.P[ti, pid]
    z0, z1 = _to_piece(P, f[..., 0], f[..., 1])
    a0, a1 = A[..., 0], A[..., 1]
    for _ in range(3):
        over = a0 * z0[..., None] + a1 * z1[..., None] - b
        over = np.where(over > 0, over, 0.0)
        z0 = z0 - (over * a0).sum(axis=-1)                   # rows have unit normals (padding: none)
        z1 = z1 - (over * a1).sum(axis=-1)
        nz = np.hypot(z0, z1)
        shrink = np.where((R > 0) & (nz > R), R / np.maximum(nz, 1e-300), 1.0)
        z0, z1 = z0 * shrink, z1 * shrink
    return np.stack([P[..., 0, 0] * z0 + P[..., 0, 1] * z1, P[..., 1, 0] * z0 + P[..., 1, 1] * z1], axis=-1)


def _members(tab, f):
    """(N, T, P−1) bool: is the force f (N, T, 2) (force units) in each real piece of its thruster?"""
    P = tab.P[None, :, 1:]                                      # (1, T, p, 2, 2)
    f0, f1 = f[:, :, None, 0], f[:, :, None, 1]                 # (N, T, 1)
    z0, z1 = _to_piece(P, f0, f1)                               # (N, T, p)
    on = np.maximum(np.abs(P[..., 0, 0] * z0 + P[..., 0, 1] * z1 - f0),
                    np.abs(P[..., 1, 0] * z0 + P[..., 1, 1] * z1 - f1)) <= _MEMBER_TOL
    A = tab.A[None, :, 1:]                                      # (1, T, p, K, 2)
    lin = (A[..., 0] * z0[..., None] + A[..., 1] * z1[..., None] <= tab.b[None, :, 1:] + _MEMBER_TOL).all(axis=-1)
    R = tab.R[None, :, 1:]
    disc = (R <= 0) | (np.hypot(z0, z1) <= R + _MEMBER_TOL)
    real = np.arange(tab.P.shape[1] - 1)[None, None, :] < tab.n_pieces[None, :, None]
    return on & lin & disc & real


def solve_paths(tab, path, m, xbox, outer=False, gap_root=0.0, target=None) -> PathSolution:
    """The largest holdable x of each of ``m`` paths (``path(rows, x) -> (tau, dtau, beta, dbeta)``, scaled
    by the tables' force unit and yaw length), exact over the union of piece combinations to a duality gap
    of max(GAP, ``gap_root``·√x) on x (``gap_root`` > 0 where only √x is wanted to an absolute tolerance).

    ``target``: only whether x ≥ ``target`` is wanted.  A node whose bound is below it is not branched (its
    pieces cannot reach it) and a row stops at its first leaf that reaches it; the x returned is then ≥ the
    target where the target is reached, and below it (NaN where no leaf was found) where it is not."""
    t = len(tab.n_pieces)
    out = PathSolution(m, t)
    best = np.full(m, -np.inf)
    branching = tab.n_pieces > 1
    prow = np.arange(m)
    pid = np.zeros((m, t), dtype=np.int64)
    pid[:, ~branching] = 1 * (tab.n_pieces[~branching] >= 1)
    while prow.size:
        if prow.size > MAX_NODES:
            raise InputError(
                f"the branch and bound over forbidden-sector pieces needs {prow.size} combinations at one level "
                f"(limit {MAX_NODES})",
                column="forbidden sectors",
                expected="fewer overlapping forbidden sectors per azimuth, or interaction = \"none\" for a first look")
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            x, y, lam, ok = _barrier(tab, pid, path, prow, xbox, outer, gap_root=gap_root)
        out.nodes += prow.size
        out.levels += 1
        ti = np.arange(t)[None, :]
        P = tab.P[ti, pid]
        f = np.stack([P[..., 0, 0] * y[..., 0] + P[..., 0, 1] * y[..., 1],
                      P[..., 1, 0] * y[..., 0] + P[..., 1, 1] * y[..., 1]], axis=-1)
        mem = _members(tab, f)
        free = (pid == 0) & branching[None, :]
        outside = free & ~mem.any(axis=2)
        leaf = ok & ~outside.any(axis=1)
        # record each row's best leaf
        cand = np.where(leaf, x, -np.inf)
        order = np.lexsort((cand, prow))
        last = np.r_[prow[order][1:] != prow[order][:-1], True]
        top = order[last]
        better = cand[top] > best[prow[top]]
        sel = top[better]
        rows = prow[sel]
        best[rows] = cand[sel]
        tau, dtau, beta, _ = path(rows, x[sel])
        a = pid[sel].copy()
        # a single-piece thruster reports piece 1; a free one its first containing piece
        fm = free[sel] & mem[sel].any(axis=2)
        a = np.where(fm, 1 + np.argmax(mem[sel], axis=2), a)
        out.assignment[rows] = a
        out.forces[rows] = beta[..., None] * _project(tab, a, f[sel]) * tab.scale
        out.normal[rows] = lam[sel] * np.array([1.0, 1.0, 1.0 / tab.length]) / tab.scale
        # branch: the first thruster outside all its pieces, one child per piece
        grow = ok & ~leaf & (x > best[prow] + 1e-12)
        if target is not None:
            # the bound x carries the barrier's gap: keep nodes within 10 GAP of the target
            grow &= (x >= target - 10.0 * GAP) & (best[prow] < target)
        if not grow.any():
            break
        g = np.flatnonzero(grow)
        tb = np.argmax(outside[g], axis=1)
        counts = tab.n_pieces[tb]
        parent = np.repeat(g, counts)
        piece = np.concatenate([np.arange(1, c + 1) for c in counts])
        pid = pid[parent].copy()
        pid[np.arange(parent.size), np.repeat(tb, counts)] = piece
        prow = prow[parent]
    out.x = np.where(np.isfinite(best), best, np.nan)
    return out

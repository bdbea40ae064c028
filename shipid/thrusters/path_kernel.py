"""The barrier Newton iteration of :mod:`.path_limit`, row by row, compiled with numba.

Same algorithm as the numpy version in :mod:`.path_limit` (which stays as the fallback without numba and
as its reference in the tests): phase I with x held back, then stages of the barrier parameter,
fraction-to-the-boundary steps, a residual line search for curved paths, a checkpoint of the last iterate
that met the equality.  Issue 9 made it ~1.5× cheaper per row, the same x to well inside the gap: a
second-order correction on quadratic paths instead of most step cuts, looser centring of the intermediate
stages (``_DEC_MID``), a last stage that stops at the t the row needs (``gap_root``: a gap relative to √x
for limits read as V = v_max √x), loops that stop at each piece's last real edge, no allocation per step.
``last_steps`` holds the Newton steps per row of the last call.  A row here is a handful of 2×2 and one 3×3 system per step, so the
compiled loop avoids numpy's temporaries over (rows, thrusters, constraints): measured 10–20× faster on
the six-azimuth benchmark layouts.

Paths are data, not callbacks: ``kind`` 0 is τ(x) = c + x w + x² d with constant thrust factors; kind 1 a
table of τ and β on a uniform grid of x in [0, x_top], linear between the nodes.
"""
from __future__ import annotations

import math
import os

import numpy as np

def _sources_digest() -> str:
    """A digest of the kernels' source files.  numba keys a cached function on its own file only, and the
    primal-dual kernel (:mod:`.path_pd`) compiles this file's helpers into itself: an edit here must not
    leave it cached with the old ones."""
    import hashlib

    h = hashlib.sha256()
    here = os.path.dirname(os.path.abspath(__file__))
    for name in ("path_kernel.py", "path_pd.py"):
        try:
            with open(os.path.join(here, name), "rb") as f:
                h.update(f.read())
        except OSError:
            h.update(name.encode())
    return h.hexdigest()[:16]


def _cache_dir() -> str:
    """numba's cache beside the compiled simulation steps ($SHIPID_CACHE_DIR, else ~/.cache/shipid), so
    that an install in a read-only site-packages still compiles the kernels only once; one folder per
    version of the kernels' sources.  A NUMBA_CACHE_DIR set by the user is taken as it is."""
    root = os.environ.get("SHIPID_CACHE_DIR")
    if root:
        return os.path.join(root, "numba", _sources_digest())
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "shipid", "numba", _sources_digest())


os.environ.setdefault("NUMBA_CACHE_DIR", _cache_dir())
try:
    import numba
except ImportError:                      # pragma: no cover - exercised where numba is absent
    numba = None

__all__ = ["AVAILABLE", "barrier_rows"]

AVAILABLE = numba is not None
# Newton decrement (squared) that ends an intermediate stage: its centre is only the start of the next
# stage, and inside the region of quadratic convergence (decrement² ≲ 0.5) the next stage converges all
# the same.  Measured on the l8 layout: 0.5 instead of 1e-2 saves ~12 % of the Newton steps, x changes
# by < 1e-7.  The last stage still centres to 1e-6.
_DEC_MID = 0.5
last_steps = np.zeros(0, dtype=np.int64)   # Newton steps per row of the last call (diagnostics, benchmarks)


def _path_at(kind, r, x, pc, pw, pd, pbeta, grid_top, ttau, tbeta, tau, dtau, beta, dbeta):
    t = beta.shape[0]
    if kind == 0:
        for i in range(3):
            tau[i] = pc[r, i] + x * pw[r, i] + x * x * pd[r, i]
            dtau[i] = pw[r, i] + 2.0 * x * pd[r, i]
        for k in range(t):
            beta[k] = pbeta[r, k]
            dbeta[k] = 0.0
    else:
        n = ttau.shape[1]
        h = grid_top / (n - 1)
        u = x / h
        j = int(math.floor(u))
        if j < 0:
            j = 0
        if j > n - 2:
            j = n - 2
        f = u - j
        for i in range(3):
            a, b = ttau[r, j, i], ttau[r, j + 1, i]
            tau[i] = a + f * (b - a)
            dtau[i] = (b - a) / h
        if tbeta.shape[1] == 1:          # constant thrust factors
            for k in range(t):
                beta[k] = tbeta[r, 0, k]
                dbeta[k] = 0.0
        else:
            for k in range(t):
                a, b = tbeta[r, j, k], tbeta[r, j + 1, k]
                beta[k] = a + f * (b - a)
                dbeta[k] = (b - a) / h


def _residual_e(A, b, R, G, r, y, x, kind, prow, pc, pw, pd, pbeta, grid_top, ttau, tbeta, tau, dtau, beta, dbeta, E):
    """E (3,) at (y, x); returns max |E| and fills tau/beta scratch; also returns max |tau|."""
    _path_at(kind, prow[r], x, pc, pw, pd, pbeta, grid_top, ttau, tbeta, tau, dtau, beta, dbeta)
    t = y.shape[0]
    for i in range(3):
        s = 0.0
        for k in range(t):
            s += beta[k] * (G[r, k, i, 0] * y[k, 0] + G[r, k, i, 1] * y[k, 1])
        E[i] = s - tau[i]
    em = max(abs(E[0]), abs(E[1]), abs(E[2]))
    tm = max(abs(tau[0]), abs(tau[1]), abs(tau[2]))
    return em, tm


def _inside(A, b, R, r, y, dy, alpha, x, dx, X, nk):
    t = A.shape[1]
    if abs(x + alpha * dx) >= X:
        return False
    for k in range(t):
        u0 = y[k, 0] + alpha * dy[k, 0]
        u1 = y[k, 1] + alpha * dy[k, 1]
        for j in range(nk[k]):
            if b[r, k, j] - A[r, k, j, 0] * u0 - A[r, k, j, 1] * u1 <= 0.0:
                return False
        if R[r, k] > 0.0:
            nr = math.sqrt(u0 * u0 + u1 * u1)
            if (R[r, k] - nr) * (R[r, k] + nr) <= 0.0:
                return False
    return True


def _max_step(A, b, R, r, y, dy, x, dx, X, nk):
    """Largest α with y + α dy strictly inside every constraint and |x + α dx| < X (``nk``: the real
    constraints of each thruster; the zero padding after them is always satisfied)."""
    t = A.shape[1]
    amax = math.inf
    for k in range(t):
        for j in range(nk[k]):
            ad = A[r, k, j, 0] * dy[k, 0] + A[r, k, j, 1] * dy[k, 1]
            if ad > 0.0:
                sl = b[r, k, j] - A[r, k, j, 0] * y[k, 0] - A[r, k, j, 1] * y[k, 1]
                amax = min(amax, sl / ad)
        if R[r, k] > 0.0:
            d2 = dy[k, 0] ** 2 + dy[k, 1] ** 2
            if d2 > 0.0:
                nr = math.sqrt(y[k, 0] ** 2 + y[k, 1] ** 2)
                q = (R[r, k] - nr) * (R[r, k] + nr)
                yd = y[k, 0] * dy[k, 0] + y[k, 1] * dy[k, 1]
                amax = min(amax, (-yd + math.sqrt(max(yd * yd + d2 * q, 0.0))) / d2)
    if dx > 0.0:
        amax = min(amax, (X - x) / dx)
    elif dx < 0.0:
        amax = min(amax, (X + x) / -dx)
    return amax


def _solve3(S, v, out, a):
    """out = S⁻¹ v for a symmetric 3×3 (Gaussian elimination with partial pivoting); False if singular.
    ``a`` (3, 4) is scratch, allocated once per call of the kernel rather than once per Newton step."""
    for i in range(3):
        for j in range(3):
            a[i, j] = S[i, j]
        a[i, 3] = v[i]
    for c in range(3):
        p = c
        for i in range(c + 1, 3):
            if abs(a[i, c]) > abs(a[p, c]):
                p = i
        if a[p, c] == 0.0 or not math.isfinite(a[p, c]):
            return False
        if p != c:
            for j in range(4):
                a[c, j], a[p, j] = a[p, j], a[c, j]
        for i in range(c + 1, 3):
            f = a[i, c] / a[c, c]
            for j in range(c, 4):
                a[i, j] -= f * a[c, j]
    for i in range(2, -1, -1):
        s = a[i, 3]
        for j in range(i + 1, 3):
            s -= a[i, j] * out[j]
        out[i] = s / a[i, i]
    return True


def _barrier_rows_py(A, b, R, G, z0, prow, kind, pc, pw, pd, pbeta, grid_top, ttau, tbeta, X, gap, gap_root,
                     t0_main, newton, mu, x_out, y_out, lam_out, ok_out, steps_out):
    n, t, kk = A.shape[0], A.shape[1], A.shape[2]
    tau = np.empty(3)
    dtau = np.empty(3)
    beta = np.empty(t)
    dbeta = np.empty(t)
    E = np.empty(3)
    Et = np.empty(3)
    jx = np.empty(3)
    y = np.empty((t, 2))
    yt = np.empty((t, 2))
    dy = np.empty((t, 2))
    ry = np.empty((t, 2))
    hinv = np.empty((t, 3))
    hh = np.empty((t, 3))
    J = np.empty((t, 3, 2))
    S = np.empty((3, 3))
    rhs = np.empty(3)
    dl = np.empty(3)
    lam = np.empty(3)
    y_ck = np.empty((t, 2))
    y_prev = np.empty((t, 2))
    lam_ck = np.empty(3)
    ab = np.empty((3, 4))
    dl2 = np.empty(3)
    ds = np.empty((t, 2))
    nk = np.empty(t, dtype=np.int64)
    for r in range(n):
        nu = 2.0                          # barrier terms: the duality gap is nu / t
        for k in range(t):
            # pieces with fewer edges are padded with zero rows at the end (slack b > 0 whatever y):
            # the loops below stop at the last real edge
            nk[k] = 0
            for j in range(kk):
                if A[r, k, j, 0] != 0.0 or A[r, k, j, 1] != 0.0:
                    nu += 1.0
                    nk[k] = j + 1
            if R[r, k] > 0.0:
                nu += 1.0
        for k in range(t):
            y[k, 0] = z0[r, k, 0]
            y[k, 1] = z0[r, k, 1]
        x = 0.0
        lam[:] = 0.0
        x_ck = np.nan
        x_prev = 0.0
        a_p = 0.0
        rho_prev = mu
        have_prev = False
        ok = True
        stop = False
        tpar = 1e-3
        phase1 = True
        last = False
        while True:
            for _it in range(12 if phase1 else newton):
                steps_out[r] += 1
                em, tm = _residual_e(A, b, R, G, r, y, x, kind, prow, pc, pw, pd, pbeta, grid_top, ttau, tbeta,
                                     tau, dtau, beta, dbeta, E)
                if em <= min(1e-6, 1e-12 + 1e-3 * tm):
                    x_ck = x
                    for k in range(t):
                        y_ck[k, 0] = y[k, 0]
                        y_ck[k, 1] = y[k, 1]
                    for i in range(3):
                        lam_ck[i] = lam[i]
                # J, jx
                for i in range(3):
                    s = 0.0
                    for k in range(t):
                        J[k, i, 0] = beta[k] * G[r, k, i, 0]
                        J[k, i, 1] = beta[k] * G[r, k, i, 1]
                        s += dbeta[k] * (G[r, k, i, 0] * y[k, 0] + G[r, k, i, 1] * y[k, 1])
                    jx[i] = s - dtau[i]
                sane = True
                for k in range(t):
                    g0 = 0.0
                    g1 = 0.0
                    h00 = 0.0
                    h01 = 0.0
                    h11 = 0.0
                    for j in range(nk[k]):
                        a0, a1 = A[r, k, j, 0], A[r, k, j, 1]
                        sl = b[r, k, j] - a0 * y[k, 0] - a1 * y[k, 1]
                        if sl <= 0.0:
                            sane = False
                        isl = 1.0 / sl
                        g0 += a0 * isl
                        g1 += a1 * isl
                        w = isl * isl
                        h00 += a0 * a0 * w
                        h01 += a0 * a1 * w
                        h11 += a1 * a1 * w
                    if R[r, k] > 0.0:
                        nr = math.sqrt(y[k, 0] ** 2 + y[k, 1] ** 2)
                        q = (R[r, k] - nr) * (R[r, k] + nr)
                        if q <= 0.0:
                            sane = False
                            q = 1e-300
                        dq = 2.0 / q
                        dd = 4.0 / (q * q)
                        g0 += dq * y[k, 0]
                        g1 += dq * y[k, 1]
                        h00 += dq + dd * y[k, 0] * y[k, 0]
                        h01 += dd * y[k, 0] * y[k, 1]
                        h11 += dq + dd * y[k, 1] * y[k, 1]
                    det = h00 * h11 - h01 * h01
                    if not (det > 0.0) or not math.isfinite(det):
                        sane = False
                        det = 1.0
                    hh[k, 0], hh[k, 1], hh[k, 2] = h00, h01, h11
                    hinv[k, 0], hinv[k, 1], hinv[k, 2] = h11 / det, -h01 / det, h00 / det
                    ry[k, 0] = g0 + J[k, 0, 0] * lam[0] + J[k, 1, 0] * lam[1] + J[k, 2, 0] * lam[2]
                    ry[k, 1] = g1 + J[k, 0, 1] * lam[0] + J[k, 1, 1] * lam[1] + J[k, 2, 1] * lam[2]
                if not sane:                 # rounding at the boundary: stop here; the final check decides
                    stop = True
                    break
                gx = -tpar + 1.0 / (X - x) - 1.0 / (X + x)
                rx = gx + jx[0] * lam[0] + jx[1] * lam[1] + jx[2] * lam[2]
                hx = 1.0 / (X - x) ** 2 + 1.0 / (X + x) ** 2
                if phase1:
                    hx += 1e3
                for i in range(3):
                    for j in range(3):
                        S[i, j] = jx[i] * jx[j] / hx
                    rhs[i] = E[i] - jx[i] * rx / hx
                for k in range(t):
                    i00, i01, i11 = hinv[k, 0], hinv[k, 1], hinv[k, 2]
                    for i in range(3):
                        k0 = J[k, i, 0] * i00 + J[k, i, 1] * i01
                        k1 = J[k, i, 0] * i01 + J[k, i, 1] * i11
                        rhs[i] -= k0 * ry[k, 0] + k1 * ry[k, 1]
                        for j in range(3):
                            S[i, j] += k0 * J[k, j, 0] + k1 * J[k, j, 1]
                tr = S[0, 0] + S[1, 1] + S[2, 2]
                for i in range(3):
                    S[i, i] += 1e-13 * tr + 1e-300
                if not _solve3(S, rhs, dl, ab):
                    stop = True
                    break
                dec = 0.0
                for k in range(t):
                    v0 = ry[k, 0] + J[k, 0, 0] * dl[0] + J[k, 1, 0] * dl[1] + J[k, 2, 0] * dl[2]
                    v1 = ry[k, 1] + J[k, 0, 1] * dl[0] + J[k, 1, 1] * dl[1] + J[k, 2, 1] * dl[2]
                    dy[k, 0] = -(hinv[k, 0] * v0 + hinv[k, 1] * v1)
                    dy[k, 1] = -(hinv[k, 1] * v0 + hinv[k, 2] * v1)
                    dec += dy[k, 0] ** 2 * hh[k, 0] + 2.0 * dy[k, 0] * dy[k, 1] * hh[k, 1] + dy[k, 1] ** 2 * hh[k, 2]
                dx = -(rx + jx[0] * dl[0] + jx[1] * dl[1] + jx[2] * dl[2]) / hx
                dec += hx * dx * dx
                # fraction to the boundary; rounding can still put the point on it at large t: halve there
                alpha = min(1.0, 0.99 * _max_step(A, b, R, r, y, dy, x, dx, X, nk))
                inside = False
                for _bt in range(7):
                    if _inside(A, b, R, r, y, dy, alpha, x, dx, X, nk):
                        inside = True
                        break
                    alpha *= 0.5
                if not inside:
                    alpha = 0.0
                # residual line search on curved paths
                e0 = em
                for k in range(t):
                    yt[k, 0] = y[k, 0] + alpha * dy[k, 0]
                    yt[k, 1] = y[k, 1] + alpha * dy[k, 1]
                et, _ = _residual_e(A, b, R, G, r, yt, x + alpha * dx, kind, prow, pc, pw, pd, pbeta, grid_top,
                                    ttau, tbeta, tau, dtau, beta, dbeta, Et)
                # second-order correction on a quadratic path: the residual after the step is exactly
                # (1 − α) E − α² dx² d (the x² term is not in the Newton model).  One more solve with the
                # same S removes it to first order; taken when it at least halves the residual, it
                # saves the step cuts below (measured: ~25 % fewer Newton steps on the CPPP paths).  Not
                # after a short step (α < 1/2, a thruster near its boundary): there the correction can
                # be accepted again and again without progress (seen: 30 steps a stage, x 5e-3 short)
                if kind == 0 and alpha >= 0.5 and et > max(0.9 * e0, 1e-7) and _solve3(S, Et, dl2, ab):
                    for k in range(t):
                        w0 = J[k, 0, 0] * dl2[0] + J[k, 1, 0] * dl2[1] + J[k, 2, 0] * dl2[2]
                        w1 = J[k, 0, 1] * dl2[0] + J[k, 1, 1] * dl2[1] + J[k, 2, 1] * dl2[2]
                        ds[k, 0] = alpha * dy[k, 0] - (hinv[k, 0] * w0 + hinv[k, 1] * w1)
                        ds[k, 1] = alpha * dy[k, 1] - (hinv[k, 1] * w0 + hinv[k, 2] * w1)
                    dxs = alpha * dx - (jx[0] * dl2[0] + jx[1] * dl2[1] + jx[2] * dl2[2]) / hx
                    if _inside(A, b, R, r, y, ds, 1.0, x, dxs, X, nk):
                        for k in range(t):
                            yt[k, 0] = y[k, 0] + ds[k, 0]
                            yt[k, 1] = y[k, 1] + ds[k, 1]
                        es, _ = _residual_e(A, b, R, G, r, yt, x + dxs, kind, prow, pc, pw, pd, pbeta, grid_top,
                                            ttau, tbeta, tau, dtau, beta, dbeta, Et)
                        if es <= max(0.5 * e0, 1e-7):
                            for k in range(t):
                                y[k, 0] = yt[k, 0]
                                y[k, 1] = yt[k, 1]
                            x += dxs
                            for i in range(3):
                                lam[i] += alpha * dl[i]
                            if (abs(dxs) <= 1e-9 * gap and es >= 0.5 * e0) or \
                                    (dec <= (1e-6 if last else _DEC_MID) and e0 <= 1e-6):
                                break
                            continue
                if et > max(0.9 * e0, 1e-7):
                    best_a, best_e = alpha, et
                    a_try = alpha
                    for _j in range(3):
                        a_try *= 0.5
                        for k in range(t):
                            yt[k, 0] = y[k, 0] + a_try * dy[k, 0]
                            yt[k, 1] = y[k, 1] + a_try * dy[k, 1]
                        ej, _ = _residual_e(A, b, R, G, r, yt, x + a_try * dx, kind, prow, pc, pw, pd, pbeta,
                                            grid_top, ttau, tbeta, tau, dtau, beta, dbeta, Et)
                        if ej < best_e:
                            best_a, best_e = a_try, ej
                    alpha, et = best_a, best_e
                for k in range(t):
                    y[k, 0] += alpha * dy[k, 0]
                    y[k, 1] += alpha * dy[k, 1]
                x += alpha * dx
                for i in range(3):
                    lam[i] += alpha * dl[i]
                stalled = abs(alpha * dx) <= 1e-9 * gap and et >= 0.5 * e0
                if alpha <= 0.0 or stalled or (dec <= (1e-6 if last else _DEC_MID) and e0 <= 1e-6):
                    break
            if stop:
                break
            if phase1:
                phase1 = False
                tpar = t0_main
                have_prev = False
                continue
            if last:
                break
            # the gap this row needs: ``gap``, or, for a limit read as V = v_max √x, the looser
            # ``gap_root``·√x (dV ≤ v_max dx / (2√x)); the last stage's t is the smallest that meets it
            # rather than the next power of μ (x only grows over the stages: the current x is safe)
            g_need = max(gap, gap_root * math.sqrt(max(x, 0.0)))
            rho = mu
            if nu / (tpar * mu) <= g_need:
                rho = max(nu / (g_need * tpar), 1.0)
                last = True
            # predictor: on the central path x*(t) ≈ x_∞ − a/t, so going from t to ρt the centre moves by
            # (z_k − z_{k−1})(1 − 1/ρ)/(ρ_prev − 1) (= 1/μ for equal ratios); λ grows like t.  The Newton
            # steps of the next stage then only correct.
            if have_prev:
                pf = (1.0 - 1.0 / rho) / (rho_prev - 1.0)
                for k in range(t):
                    dy[k, 0] = (y[k, 0] - y_prev[k, 0]) * pf
                    dy[k, 1] = (y[k, 1] - y_prev[k, 1]) * pf
                dxp = (x - x_prev) * pf
                # at most half way to the boundary: the predicted point stays well inside
                a_p = min(1.0, 0.5 * _max_step(A, b, R, r, y, dy, x, dxp, X, nk))
                if not _inside(A, b, R, r, y, dy, a_p, x, dxp, X, nk):
                    a_p = 0.0
            for k in range(t):
                y_prev[k, 0] = y[k, 0]
                y_prev[k, 1] = y[k, 1]
            x_prev = x
            if have_prev and a_p > 0.0:
                for k in range(t):
                    y[k, 0] += a_p * dy[k, 0]
                    y[k, 1] += a_p * dy[k, 1]
                x += a_p * dxp
            for i in range(3):
                lam[i] *= rho
            have_prev = rho > 1.0
            rho_prev = rho
            tpar *= rho
        em, tm = _residual_e(A, b, R, G, r, y, x, kind, prow, pc, pw, pd, pbeta, grid_top, ttau, tbeta,
                             tau, dtau, beta, dbeta, E)
        drift = not (em <= min(1e-5, 1e-12 + 1e-3 * tm)) or not math.isfinite(x)
        if drift and math.isfinite(x_ck):
            x = x_ck
            for k in range(t):
                y[k, 0] = y_ck[k, 0]
                y[k, 1] = y_ck[k, 1]
            for i in range(3):
                lam[i] = lam_ck[i]
            ok_r = True
        else:
            ok_r = ok and not drift
        x_out[r] = x
        for k in range(t):
            y_out[r, k, 0] = y[k, 0]
            y_out[r, k, 1] = y[k, 1]
        for i in range(3):
            lam_out[r, i] = lam[i]
        ok_out[r] = ok_r


if AVAILABLE:
    _jit = numba.njit(cache=True, nogil=True, error_model="numpy")
    _path_at = _jit(_path_at)
    _residual_e = _jit(_residual_e)
    _inside = _jit(_inside)
    _solve3 = _jit(_solve3)
    _max_step = _jit(_max_step)
    _barrier_rows = _jit(_barrier_rows_py)
else:                                    # pragma: no cover
    _barrier_rows = None


def barrier_rows(A, b, R, G, z0, prow, path, X, gap, t0_main, newton, mu, gap_root=0.0):
    """Run the compiled kernel; ``path`` is a :class:`~shipid.thrusters.path_limit.PolyPath` or
    :class:`~shipid.thrusters.path_limit.TablePath`.  The duality gap on x at the end is at most
    max(``gap``, ``gap_root``·√x).  Returns (x, y, lam, ok)."""
    n, t = A.shape[0], A.shape[1]
    x = np.empty(n)
    y = np.empty((n, t, 2))
    lam = np.empty((n, 3))
    ok = np.empty(n, dtype=np.bool_)
    steps = np.zeros(n, dtype=np.int64)
    f = np.ascontiguousarray
    if path.kind == 0:
        pc, pw, pd, pbeta = f(path.c), f(path.w), f(path.d), f(path.beta)
        ttau, tbeta, top = np.zeros((1, 2, 3)), np.zeros((1, 2, t)), 1.0
    else:
        pc = pw = pd = np.zeros((1, 3))
        pbeta = np.zeros((1, t))
        ttau, tbeta, top = f(path.tau), f(path.beta), float(path.top)
    _barrier_rows(f(A), f(b), f(R), f(G), f(z0), f(prow.astype(np.int64)), int(path.kind), pc, pw, pd, pbeta, top,
                  ttau, tbeta, float(X), float(gap), float(gap_root), float(t0_main), int(newton), float(mu), x, y, lam, ok, steps)
    global last_steps
    last_steps = steps
    return x, y, lam, ok

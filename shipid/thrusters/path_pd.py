"""A primal-dual interior-point kernel for the path-limit problems of :mod:`.path_limit`, compiled with numba.

The problem of one row is that of :mod:`.path_kernel` (maximise x subject to Σ β_k(x) G_k y_k = τ(x), each
y_k in its piece {A y ≤ b, |y| ≤ R}, |x| < X); the method is Mehrotra's predictor-corrector (Nocedal &
Wright, *Numerical Optimization*, 2nd ed., §14.2 and §19.3) on the perturbed KKT conditions instead of the
barrier's stages of t.  The structure of a step is the barrier's: per thruster a 2×2 block (now weighted by
λ/s instead of 1/s²), one 3×3 Schur complement on the equality, solved twice (predictor and corrector)
with the same factors.  The disc is the smooth constraint (|y|² − R²)/(2R) ≤ 0, so arcs stay exact.

Measured on the benchmark layouts (``benchmarks/bench_capability.py``): 10–11 Newton steps per row on Level
1's gauges and ~20 on the CPPP paths, where the barrier takes 44 and 52 (its stages each need several
centring steps; here every step both centres and moves the gap down by the adaptive σ = (μ_aff/μ)³).  A row
that does not meet its tolerances within ``max_iter`` steps, or stops making progress, is handed back as not
converged, and the caller solves it again with the barrier kernel.

A row converges when the force balance holds to 1e-9 + 1e-7 |τ| (force units), no force is outside its disc
by more than 1e-7, the dual residual is below ``_DUAL_TOL`` of its largest term, and the weak-duality bound
Σ λ s + Σ λ_d |r_g| + |νᵀE| is below max(``gap``, ``gap_root``·√x): then x is within that gap of the
row's maximum, the barrier's guarantee.

The helpers shared with :mod:`.path_kernel` are compiled into this kernel: numba's cache is keyed on this
file alone, so the cache directory carries a digest of both files (:func:`.path_kernel._cache_dir`).
"""
from __future__ import annotations

import math

import numpy as np

from shipid.thrusters import path_kernel as _pk

__all__ = ["AVAILABLE", "pd_rows"]

AVAILABLE = _pk.AVAILABLE
_DUAL_TOL = 1e-5        # |∇L| at the end, relative to its largest term (λ, |Gᵀν| or the objective's 1)
_DISC_TOL = 1e-7       # force units: at the end no force is outside its disc by more (path_limit's
                        # membership tolerance is 2e-6)
# the force balance at the end (force units): tighter than the barrier's test, since a node that cannot
# deliver its load stalls with a residual of about the barrier's tolerance (seen: 1.02e-6 against a
# load of 1e-3, a single azimuth on a path it cannot follow); such a row is then not converged
_EQ_ABS = 1e-9
_EQ_REL = 1e-7
_STALL_FROM = 40        # from this step on, a row whose merit did not halve over the last _STALL_SPAN steps stops
_STALL_SPAN = 10
_MU0 = 0.1              # the starting complementarity: λ_i = _MU0 / s_i
_FTB = 0.995            # fraction to the boundary
last_steps = np.zeros(0, dtype=np.int64)   # Newton steps per row of the last call (diagnostics, benchmarks)


def _inside_linear(A, b, r, y, dy, alpha, x, dx, X, nk):
    t = A.shape[1]
    if abs(x + alpha * dx) >= X:
        return False
    for k in range(t):
        u0 = y[k, 0] + alpha * dy[k, 0]
        u1 = y[k, 1] + alpha * dy[k, 1]
        for j in range(nk[k]):
            if b[r, k, j] - A[r, k, j, 0] * u0 - A[r, k, j, 1] * u1 <= 0.0:
                return False
    return True


def _pair_step(s, lam, ds, c, a_p, a_d):
    """One constraint's multiplier step Δλ = c/s − λ − λΔs/s for its slack step ``ds`` and complementarity
    target ``c``, and the largest primal / dual steps ``a_p``, ``a_d`` that keep s and λ non-negative."""
    dl = c / s - lam - lam * ds / s
    if ds < 0.0:
        a_p = min(a_p, -s / ds)
    if dl < 0.0:
        a_d = min(a_d, -lam / dl)
    return dl, a_p, a_d


def _pd_rows_py(A, b, R, G, z0, prow, kind, pc, pw, pd, pbeta, grid_top, ttau, tbeta, X, gap, gap_root, max_iter,
                x_out, y_out, lam_out, ok_out, steps_out):
    n, t, kk = A.shape[0], A.shape[1], A.shape[2]
    tau = np.empty(3)
    dtau = np.empty(3)
    beta = np.empty(t)
    dbeta = np.empty(t)
    E = np.empty(3)
    Ec = np.empty(3)
    jx = np.empty(3)
    y = np.empty((t, 2))
    dy = np.empty((t, 2))
    hinv = np.empty((t, 3))
    J = np.empty((t, 3, 2))
    S = np.empty((3, 3))
    rhs = np.empty(3)
    dnu = np.empty(3)
    nu = np.empty(3)
    ab = np.empty((3, 4))
    nk = np.empty(t, dtype=np.int64)
    hist = np.empty(_STALL_SPAN)    # the merit of the last _STALL_SPAN steps
    sl = np.empty((t, kk))          # slacks of the straight edges
    ll = np.empty((t, kk))          # their multipliers
    dsl = np.empty((t, kk))         # affine slack steps (predictor), then the corrector's
    dll = np.empty((t, kk))
    cl = np.empty((t, kk))          # complementarity targets of the corrector
    sd = np.empty(t)                # disc slacks (R² − |y|²)/(2R) and their multipliers
    ld = np.empty(t)
    dsd = np.empty(t)
    dld = np.empty(t)
    cd = np.empty(t)
    rg = np.zeros(t)                # disc residual (|y|² − R²)/(2R) + s_d (the slack is a variable)
    rg2 = np.zeros(t)
    dya = np.zeros((t, 2))          # the predictor's step
    sx = np.empty(2)                # the box on x: X − x, X + x
    lx = np.empty(2)
    dsx = np.empty(2)
    dlx = np.empty(2)
    cx = np.empty(2)
    for r in range(n):
        m = 2.0
        for k in range(t):
            nk[k] = 0
            for j in range(kk):
                if A[r, k, j, 0] != 0.0 or A[r, k, j, 1] != 0.0:
                    nk[k] = j + 1
            m += nk[k] + (1.0 if R[r, k] > 0.0 else 0.0)
        for k in range(t):
            y[k, 0] = z0[r, k, 0]
            y[k, 1] = z0[r, k, 1]
        x = 0.0
        nu[:] = 0.0
        # slacks at the start (strictly inside) and multipliers on the central path of _MU0
        for k in range(t):
            for j in range(nk[k]):
                sl[k, j] = b[r, k, j] - A[r, k, j, 0] * y[k, 0] - A[r, k, j, 1] * y[k, 1]
                ll[k, j] = _MU0 / sl[k, j]
            if R[r, k] > 0.0:
                sd[k] = (R[r, k] * R[r, k] - y[k, 0] ** 2 - y[k, 1] ** 2) / (2.0 * R[r, k])
                ld[k] = _MU0 / sd[k]
            else:
                sd[k] = 1.0
                ld[k] = 0.0
        sx[0] = X - x
        sx[1] = X + x
        lx[0] = _MU0 / sx[0]
        lx[1] = _MU0 / sx[1]
        ok = False
        hist[:] = np.inf
        for _it in range(max_iter):
            steps_out[r] += 1
            em, tm = _pk._residual_e(A, b, R, G, r, y, x, kind, prow, pc, pw, pd, pbeta, grid_top, ttau, tbeta,
                                     tau, dtau, beta, dbeta, E)
            for i in range(3):
                s = 0.0
                for k in range(t):
                    J[k, i, 0] = beta[k] * G[r, k, i, 0]
                    J[k, i, 1] = beta[k] * G[r, k, i, 1]
                    s += dbeta[k] * (G[r, k, i, 0] * y[k, 0] + G[r, k, i, 1] * y[k, 1])
                jx[i] = s - dtau[i]
            # dual residual and complementarity
            eta = lx[0] * sx[0] + lx[1] * sx[1]
            rd = abs(-1.0 + lx[0] - lx[1] + jx[0] * nu[0] + jx[1] * nu[1] + jx[2] * nu[2])
            eg = 0.0
            eg_max = 0.0
            sane = True
            dscale = 1.0
            for k in range(t):
                g0 = J[k, 0, 0] * nu[0] + J[k, 1, 0] * nu[1] + J[k, 2, 0] * nu[2]
                g1 = J[k, 0, 1] * nu[0] + J[k, 1, 1] * nu[1] + J[k, 2, 1] * nu[2]
                dscale = max(dscale, abs(g0), abs(g1))
                h00 = 0.0
                h01 = 0.0
                h11 = 0.0
                for j in range(nk[k]):
                    a0, a1 = A[r, k, j, 0], A[r, k, j, 1]
                    g0 += ll[k, j] * a0
                    g1 += ll[k, j] * a1
                    dscale = max(dscale, ll[k, j])
                    eta += ll[k, j] * sl[k, j]
                    w = ll[k, j] / sl[k, j]
                    h00 += w * a0 * a0
                    h01 += w * a0 * a1
                    h11 += w * a1 * a1
                if R[r, k] > 0.0:
                    rr = R[r, k]
                    q0, q1 = y[k, 0] / rr, y[k, 1] / rr
                    rg[k] = (y[k, 0] ** 2 + y[k, 1] ** 2 - rr * rr) / (2.0 * rr) + sd[k]
                    eg += ld[k] * abs(rg[k])
                    eg_max = max(eg_max, abs(rg[k]))
                    g0 += ld[k] * q0
                    g1 += ld[k] * q1
                    dscale = max(dscale, ld[k])
                    eta += ld[k] * sd[k]
                    w = ld[k] / sd[k]
                    h00 += ld[k] / rr + w * q0 * q0
                    h01 += w * q0 * q1
                    h11 += ld[k] / rr + w * q1 * q1
                rd = max(rd, abs(g0), abs(g1))
                det = h00 * h11 - h01 * h01
                if not (det > 1e-13 * h00 * h11):
                    # one constraint of the piece binds hard (λ/s → ∞) and the determinant has cancelled
                    # (only possible with h01 ≠ 0: an edge not along an axis).  A relative 1e-12 on the
                    # diagonal keeps the block invertible; it damps the step along the free tangent (whose
                    # curvature it raises), which costs steps or a hand-over to the barrier, never accuracy:
                    # the convergence test below is on the true residuals
                    dlt = 1e-12 * (h00 + h11) + 1e-300
                    h00 += dlt
                    h11 += dlt
                    det = h00 * h11 - h01 * h01
                if not (det > 0.0) or not math.isfinite(det):
                    sane = False
                    det = 1.0
                hinv[k, 0], hinv[k, 1], hinv[k, 2] = h11 / det, -h01 / det, h00 / det
            g_need = max(gap, gap_root * math.sqrt(max(x, 0.0)))
            # weak duality at this point: x* − x ≤ Σλs + Σλ_d|r_g| + |νᵀE| (+ the dual residual's share,
            # kept small by its own test); the three together must fit in the gap.  |νᵀE| matters where ν is
            # large (a path nearly parallel to a face: |ν| ~ 1e2 seen on l3), where a force balance of 1e-8
            # alone still moves x by 1e-6
            nue = abs(nu[0] * E[0]) + abs(nu[1] * E[1]) + abs(nu[2] * E[2])
            # every test as a ratio to its tolerance: converged when the largest is ≤ 1
            merit = max(em / (_EQ_ABS + _EQ_REL * tm), (eta + eg + nue) / g_need, eg_max / _DISC_TOL,
                        rd / (_DUAL_TOL * dscale))
            # numba's max drops a NaN after its first argument: test every term, not only the result
            if not sane or not (math.isfinite(merit) and math.isfinite(eta) and math.isfinite(eg)
                                and math.isfinite(nue) and math.isfinite(rd)):
                break
            if merit <= 1.0:
                ok = True
                break
            # a row that stopped making progress (a piece combination that cannot deliver its load, or
            # rounding at the end) is handed to the barrier now rather than after max_iter steps
            if _it >= _STALL_FROM and merit > 0.5 * hist[_it % _STALL_SPAN]:
                break
            hist[_it % _STALL_SPAN] = merit
            mu = eta / m
            hx = lx[0] / sx[0] + lx[1] / sx[1]
            if kind == 0:
                # the path's curvature in the Lagrangian (νᵀE has −ν·d x²), where it keeps the block convex
                cur = -2.0 * (nu[0] * pd[prow[r], 0] + nu[1] * pd[prow[r], 1] + nu[2] * pd[prow[r], 2])
                if cur > 0.0:
                    hx += cur
            for i in range(3):
                for j in range(3):
                    S[i, j] = jx[i] * jx[j] / hx
            for k in range(t):
                i00, i01, i11 = hinv[k, 0], hinv[k, 1], hinv[k, 2]
                for i in range(3):
                    k0 = J[k, i, 0] * i00 + J[k, i, 1] * i01
                    k1 = J[k, i, 0] * i01 + J[k, i, 1] * i11
                    for j in range(3):
                        S[i, j] += k0 * J[k, j, 0] + k1 * J[k, j, 1]
            tr = S[0, 0] + S[1, 1] + S[2, 2]
            for i in range(3):
                S[i, i] += 1e-13 * tr + 1e-300
            dx = 0.0
            alpha = 0.0
            sigma = 0.0
            dx_aff = 0.0
            soc = 0.0
            good = True
            for phase in range(2):
                # gradient of the reduced system: −(∇f₀ + Σ ∇f_i c_i / s_i + DEᵀν); c = 0 for the predictor
                for k in range(t):
                    g0 = J[k, 0, 0] * nu[0] + J[k, 1, 0] * nu[1] + J[k, 2, 0] * nu[2]
                    g1 = J[k, 0, 1] * nu[0] + J[k, 1, 1] * nu[1] + J[k, 2, 1] * nu[2]
                    if phase == 0 and R[r, k] > 0.0:
                        f = ld[k] * rg[k] / (sd[k] * R[r, k])
                        g0 += y[k, 0] * f
                        g1 += y[k, 1] * f
                    if phase == 1:
                        for j in range(nk[k]):
                            f = cl[k, j] / sl[k, j]
                            g0 += A[r, k, j, 0] * f
                            g1 += A[r, k, j, 1] * f
                        if R[r, k] > 0.0:
                            # the disc's second order along the predictor: g(y + Δy) = g + ∇gᵀΔy + |Δy|²/(2R)
                            # (only near the end, where the predictor takes nearly full steps: far from it the
                            # term is large and misleads the corrector)
                            rg2[k] = rg[k] + (soc * (dya[k, 0] ** 2 + dya[k, 1] ** 2) / (2.0 * R[r, k]))
                            f = (cd[k] + ld[k] * rg2[k]) / (sd[k] * R[r, k])
                            g0 += y[k, 0] * f
                            g1 += y[k, 1] * f
                    dy[k, 0] = g0                     # scratch: the gradient, then the step
                    dy[k, 1] = g1
                gx = -1.0 + jx[0] * nu[0] + jx[1] * nu[1] + jx[2] * nu[2]
                if phase == 1:
                    gx += cx[0] / sx[0] - cx[1] / sx[1]
                for i in range(3):
                    Ec[i] = E[i]
                if phase == 1 and kind == 0:
                    # second order in the path: E(x + Δx) = E + J Δz − d Δx²; the predictor's Δx stands in
                    for i in range(3):
                        Ec[i] -= pd[prow[r], i] * dx_aff * dx_aff
                for i in range(3):
                    rhs[i] = Ec[i] - jx[i] * gx / hx
                for k in range(t):
                    i00, i01, i11 = hinv[k, 0], hinv[k, 1], hinv[k, 2]
                    for i in range(3):
                        k0 = J[k, i, 0] * i00 + J[k, i, 1] * i01
                        k1 = J[k, i, 0] * i01 + J[k, i, 1] * i11
                        rhs[i] -= k0 * dy[k, 0] + k1 * dy[k, 1]
                if not _pk._solve3(S, rhs, dnu, ab):
                    good = False
                    break
                for k in range(t):
                    v0 = dy[k, 0] + J[k, 0, 0] * dnu[0] + J[k, 1, 0] * dnu[1] + J[k, 2, 0] * dnu[2]
                    v1 = dy[k, 1] + J[k, 0, 1] * dnu[0] + J[k, 1, 1] * dnu[1] + J[k, 2, 1] * dnu[2]
                    dy[k, 0] = -(hinv[k, 0] * v0 + hinv[k, 1] * v1)
                    dy[k, 1] = -(hinv[k, 1] * v0 + hinv[k, 2] * v1)
                dx = -(gx + jx[0] * dnu[0] + jx[1] * dnu[1] + jx[2] * dnu[2]) / hx
                # slack and multiplier steps: Δs = −∇fᵀΔz, Δλ = c/s − λ − λ Δs / s
                a_p = 1.0
                a_d = 1.0
                for k in range(t):
                    for j in range(nk[k]):
                        ds = -(A[r, k, j, 0] * dy[k, 0] + A[r, k, j, 1] * dy[k, 1])
                        dsl[k, j] = ds
                        dll[k, j], a_p, a_d = _pair_step(sl[k, j], ll[k, j], ds, cl[k, j] if phase == 1 else 0.0, a_p, a_d)
                    if R[r, k] > 0.0:
                        ds = -(rg2[k] if phase == 1 else rg[k]) - (y[k, 0] * dy[k, 0] + y[k, 1] * dy[k, 1]) / R[r, k]
                        dsd[k] = ds
                        dld[k], a_p, a_d = _pair_step(sd[k], ld[k], ds, cd[k] if phase == 1 else 0.0, a_p, a_d)
                for i in range(2):
                    ds = -dx if i == 0 else dx
                    dsx[i] = ds
                    dlx[i], a_p, a_d = _pair_step(sx[i], lx[i], ds, cx[i] if phase == 1 else 0.0, a_p, a_d)
                if phase == 0:
                    # Mehrotra: the complementarity the affine step would reach sets the centring
                    a = min(a_p, a_d)
                    mu_aff = 0.0
                    for k in range(t):
                        for j in range(nk[k]):
                            mu_aff += (sl[k, j] + a * dsl[k, j]) * (ll[k, j] + a * dll[k, j])
                        if R[r, k] > 0.0:
                            mu_aff += (sd[k] + a * dsd[k]) * (ld[k] + a * dld[k])
                    for i in range(2):
                        mu_aff += (sx[i] + a * dsx[i]) * (lx[i] + a * dlx[i])
                    mu_aff /= m
                    sigma = min(1.0, (mu_aff / mu) ** 3)
                    target = sigma * mu
                    for k in range(t):
                        for j in range(nk[k]):
                            cl[k, j] = target - dsl[k, j] * dll[k, j]
                        if R[r, k] > 0.0:
                            cd[k] = target - dsd[k] * dld[k]
                    for i in range(2):
                        cx[i] = target - dsx[i] * dlx[i]
                    dx_aff = dx
                    soc = 1.0 if a >= 0.9 else 0.0
                    for k in range(t):
                        dya[k, 0] = dy[k, 0]
                        dya[k, 1] = dy[k, 1]
                else:
                    # slacks are linear in the step (the disc's is a variable), so the bound is exact;
                    # rounding can still put a straight edge's recomputed slack at zero: halve there
                    alpha = min(1.0, _FTB * a_p, _FTB * a_d)
                    for _bt in range(7):
                        if _inside_linear(A, b, r, y, dy, alpha, x, dx, X, nk):
                            break
                        alpha *= 0.5
                    else:
                        alpha = 0.0
            if not good or alpha <= 0.0:
                break
            for k in range(t):
                y[k, 0] += alpha * dy[k, 0]
                y[k, 1] += alpha * dy[k, 1]
            x += alpha * dx
            for i in range(3):
                nu[i] += alpha * dnu[i]
            # slacks recomputed from the point (not updated by their linear steps): the disc's is exact
            for k in range(t):
                for j in range(nk[k]):
                    sl[k, j] = b[r, k, j] - A[r, k, j, 0] * y[k, 0] - A[r, k, j, 1] * y[k, 1]
                    ll[k, j] = max(ll[k, j] + alpha * dll[k, j], 1e-300)
                if R[r, k] > 0.0:
                    sd[k] = max(sd[k] + alpha * dsd[k], 1e-300)
                    ld[k] = max(ld[k] + alpha * dld[k], 1e-300)
            sx[0] = X - x
            sx[1] = X + x
            for i in range(2):
                lx[i] = max(lx[i] + alpha * dlx[i], 1e-300)
        x_out[r] = x
        for k in range(t):
            y_out[r, k, 0] = y[k, 0]
            y_out[r, k, 1] = y[k, 1]
        for i in range(3):
            lam_out[r, i] = nu[i]
        ok_out[r] = ok


if AVAILABLE:
    _inside_linear = _pk.numba.njit(cache=True, nogil=True, error_model="numpy")(_inside_linear)
    _pair_step = _pk.numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")(_pair_step)
    _pd_rows = _pk.numba.njit(cache=True, nogil=True, error_model="numpy")(_pd_rows_py)
else:                                    # pragma: no cover
    _pd_rows = None


def pd_rows(A, b, R, G, z0, prow, path, X, gap, gap_root=0.0, max_iter=60):
    """Run the compiled kernel on rows of pieces (the arrays of :func:`.path_kernel.barrier_rows`).

    Returns (x, y, ν, converged): ν (N, 3) is the equality's multiplier (the binding direction, per unit
    of x); a row not converged within ``max_iter`` steps is to be solved by the barrier kernel."""
    n, t = A.shape[0], A.shape[1]
    x = np.empty(n)
    y = np.empty((n, t, 2))
    lam = np.empty((n, 3))
    ok = np.empty(n, dtype=np.bool_)
    steps = np.zeros(n, dtype=np.int64)
    f = np.ascontiguousarray
    if path.kind == 0:
        pc, pw, pdd, pbeta = f(path.c), f(path.w), f(path.d), f(path.beta)
        ttau, tbeta, top = np.zeros((1, 2, 3)), np.zeros((1, 2, t)), 1.0
    else:
        pc = pw = pdd = np.zeros((1, 3))
        pbeta = np.zeros((1, t))
        ttau, tbeta, top = f(path.tau), f(path.beta), float(path.top)
    _pd_rows(f(A), f(b), f(R), f(G), f(z0), f(prow.astype(np.int64)), int(path.kind), pc, pw, pdd, pbeta, top,
             ttau, tbeta, float(X), float(gap), float(gap_root), int(max_iter), x, y, lam, ok, steps)
    global last_steps
    last_steps = steps
    return x, y, lam, ok

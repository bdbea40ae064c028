"""The set of generalised forces [X, Y, N] a thruster layout can deliver, as a polytope in H-form.

For one choice of convex piece per thruster the attainable set is the Minkowski sum of planar polygons
B_i·P_i in R³ (B_i maps a thruster's (Fx, Fy) to [X, Y, N]).  Every facet normal of such a sum is
orthogonal to two edge directions of the summands, so the H-form is built from the cross products of
all edge-direction pairs (kept when the face in that direction really is two-dimensional), with the
support value h(n) = Σ_i β_i·max_v n·(B_i v).  The thrust scale factors β_i (losses, ventilation, an
outer bracket) enter linearly, so one support matrix S serves every scaling: h = S @ β.

With that form, a feasibility check is a matrix product, and the first point where a path
τ(s) = c + s·w + s²·d (s = V², loads affine or quadratic in V²) leaves the set is found exactly, facet
by facet, by the smaller positive root of a quadratic: no iterative solver in the hot path.
"""
from __future__ import annotations

import itertools

import numpy as np

__all__ = ["PolytopeSet", "AttainableSet", "first_exit"]


class PolytopeSet:
    """One convex combination: facets ``normals`` (F, 3) and support matrix ``support`` (F, P) per piece."""

    def __init__(self, pieces3d: list[np.ndarray], owner: list[int], n_thrusters: int):
        self.owner = np.asarray(owner)          # thruster index of each piece
        self.pieces3d = pieces3d
        scale = max(float(np.abs(v).max()) for v in pieces3d)
        self.scale = scale
        edges, plane_normals = [], []
        for v in pieces3d:
            if len(v) == 2:
                edges.append((v[1] - v[0])[None, :])
            else:
                e = np.roll(v, -1, axis=0) - v
                edges.append(e)
                nrm = np.cross(e[0], e[1]) if len(v) >= 3 else None
                # plane normal of the polygon (largest cross product of two edges, for robustness)
                cr = np.cross(e[:, None, :], e[None, :, :]).reshape(-1, 3)
                nrm = cr[np.argmax(np.linalg.norm(cr, axis=1))]
                plane_normals.append(nrm)
        dirs = []
        for e in edges:
            n = np.linalg.norm(e, axis=1)
            keep = n > 1e-12 * scale
            dirs.append(e[keep] / n[keep, None])
        cand = []
        for a, b in itertools.combinations(range(len(dirs)), 2):
            cr = np.cross(dirs[a][:, None, :], dirs[b][None, :, :]).reshape(-1, 3)
            cand.append(cr)
        cand.extend(np.asarray(p)[None, :] for p in plane_normals)
        # a set of lower dimension (only tunnels left, one propeller, nothing at all): its H-form needs the
        # normals of the orthogonal complement of its span (support 0 on both sides) and, inside the span,
        # the normals orthogonal to each edge and to the complement
        alldirs = np.vstack(dirs) if dirs else np.zeros((0, 3))
        if len(alldirs):
            _, sv, vt = np.linalg.svd(alldirs)
            rank = int(np.sum(sv > 1e-9 * max(sv.max(initial=0.0), 1.0)))
        else:
            vt, rank = np.eye(3), 0
        self.rank = rank
        comp = vt[rank:] if rank < 3 else np.zeros((0, 3))
        if rank < 3:
            for u in comp:
                cand.append(np.cross(alldirs, u[None, :]) if len(alldirs) else np.zeros((0, 3)))
            if rank == 1:
                cand.append(vt[:1])
        cand = np.vstack(cand) if cand else np.zeros((0, 3))
        norm = np.linalg.norm(cand, axis=1)
        cand = cand[norm > 1e-9] / norm[norm > 1e-9, None]
        cand = np.vstack([cand, -cand])
        # support of each piece in each candidate direction
        sup = np.stack([(cand @ v.T).max(axis=1) for v in pieces3d], axis=1)          # (F, P)
        # keep a candidate only if the face of the sum in that direction is two-dimensional
        tol = 1e-9 * scale
        dim = np.zeros(len(cand))
        for k, v in enumerate(pieces3d):
            hits = (cand @ v.T) >= sup[:, k:k + 1] - tol
            cnt = hits.sum(axis=1)
            dim += np.where((cnt == len(v)) & (len(v) >= 3), 2, np.minimum(cnt - 1, 1))
        keep = dim >= min(2, max(rank - 1, 0))
        if rank < 3:
            # facets inside the span: normals in the span (no component along the complement)
            keep &= np.linalg.norm(cand @ comp.T, axis=1) < 1e-9
            cand = np.vstack([cand[keep], comp, -comp])
            sup = np.vstack([sup[keep], np.zeros((2 * len(comp), sup.shape[1]))])
            keep = np.ones(len(cand), bool)
        normals, support = cand[keep], sup[keep]
        # merge duplicate normals (same direction from different edge pairs)
        key = np.round(normals, 9)
        _, idx = np.unique(key, axis=0, return_index=True)
        idx = np.sort(idx)
        self.normals = normals[idx]
        self.support = support[idx]
        self.n_thrusters = n_thrusters

    def offsets(self, beta: np.ndarray) -> np.ndarray:
        """h for per-thruster scale factors ``beta`` (T,) or (M, T): returns (F,) or (F, M)."""
        b = np.asarray(beta, float)[..., self.owner]
        return self.support @ b.T

    def margin(self, tau: np.ndarray, beta: np.ndarray) -> np.ndarray:
        """max_f (n_f·τ − h_f): ≤ 0 inside.  ``tau`` (M, 3); beta (T,) or (M, T)."""
        h = self.offsets(beta)
        g = self.normals @ np.asarray(tau, float).T - (h[:, None] if h.ndim == 1 else h)
        return g.max(axis=0)


_CHUNK = 1 << 21   # elements of an (F, M) work array kept in cache-sized pieces


_CANDIDATES = 16  # facets per path re-evaluated in float64 after the float32 screen
PARALLEL = 1e-10   # |n·w| ≤ PARALLEL·|w| (and |n·d| ≤ PARALLEL·|d|): the path runs along the facet


def _exit_rates(gam, b, a, tl, parallel_w, parallel_d):
    """1/s_f per facet (the largest is the first exit) from γ = n·c − h, b = n·w, a = n·d (a None:
    straight path); modifies its arguments.  See :func:`first_exit`."""
    np.minimum(gam, 0.0, out=gam)
    gam[gam > -(tl * 1e-3)] = 0.0
    np.negative(gam, out=gam)  # from here: −γ ≥ 0, the distance inside each facet
    gam += 0.0  # −0.0 → +0.0, so that b/(−γ) on a facet is +inf, not −inf
    b[np.abs(b) <= parallel_w] = 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        if a is None:
            # straight path: 1/s_f = max(b, 0)/(−γ); on a facet (γ = 0) an outward b exits at once
            np.maximum(b, 0.0, out=b)
            inv = np.divide(b, gam, out=b)
        else:
            a[np.abs(a) <= parallel_d] = 0.0
            on = gam == 0.0
            disc = b * b + 4.0 * a * gam
            inv = (b + np.sqrt(np.maximum(disc, 0.0))) / (2.0 * gam)
            inv[disc < 0] = 0.0
            if on.any():
                inv_on = np.where((b > 0) | ((b == 0) & (a > 0)), np.inf, np.where((b < 0) & (a > 0), a / -b, 0.0))
                inv[on] = inv_on[on]
    inv[np.isnan(inv)] = 0.0
    return inv


def _screen(gam, b, a):
    """A float32 upper estimate of 1/s_f, only to rank facets: no tolerance or parallel handling, and
    every undecided value (0/0 on a facet) ranks first, so the float64 pass sees it."""
    np.minimum(gam, 0.0, out=gam)
    np.negative(gam, out=gam)
    with np.errstate(divide="ignore", invalid="ignore"):
        if a is None:
            np.maximum(b, 0.0, out=b)
            inv = np.divide(b, gam, out=b)
        else:
            a *= gam
            a *= 4.0
            disc = np.multiply(b, b)
            disc += a
            np.maximum(disc, 0.0, out=disc)
            np.sqrt(disc, out=disc)
            disc += b
            gam *= 2.0
            inv = np.divide(disc, gam, out=disc)
    inv[np.isnan(inv)] = np.inf
    return inv


def first_exit(normals, h, c, w, d, tol):
    """First s ≥ 0 where c + s w + s² d leaves {τ: n·τ ≤ h}; −1 where it starts outside; inf if never.

    normals (F, 3); h (F,) or (F, M); c, w, d (M, 3) (d None for a straight path); tol scalar or (M,).
    Returns (s (M,), binding facet index (M,)).

    Per facet, g(s) = a s² + b s + γ with γ = n·c − h ≤ 0 inside.  A facet the path runs along
    (|b| ≤ PARALLEL·|w|, |a| ≤ PARALLEL·|d|) is no constraint; a start within ``tol`` of a facet counts
    as on it (γ = 0).  For γ < 0 the exit root is s_f = 2γ/(−b − √D), D = b² − 4aγ, i.e.
    1/s_f = (b + √D)/(−2γ) (> 0 exactly for the facets the path crosses outwards); for γ = 0 the exit is
    at 0 when b > 0 (or b = 0 < a), at −b/a when b < 0 < a, never otherwise.

    Speed with exactness: every facet is screened in float32 (half the memory traffic of the wide
    (M, F) arrays), and the few best candidates of each path (``_CANDIDATES``) are then evaluated again in
    float64, so float32 rounding can neither hide the binding facet nor invent an early exit on a facet
    the path runs along.  Whether the start is outside is decided in float64.
    """
    m = len(c)
    out_s = np.empty(m)
    out_k = np.empty(m, dtype=np.int64)
    normals = np.asarray(normals, float)
    nt = np.ascontiguousarray(normals.T)
    if nt.shape[1] == 0:
        return np.full(m, np.inf), np.zeros(m, dtype=np.int64)
    nt32 = nt.astype(np.float32)
    n_facets = nt.shape[1]
    k_top = min(_CANDIDATES, n_facets)
    step = max(1, _CHUNK // max(n_facets, 1))
    tol_arr = np.broadcast_to(np.asarray(tol, float), (m,))
    for lo in range(0, m, step):
        sl = slice(lo, min(m, lo + step))
        rows = np.arange(sl.start, sl.stop)
        hh = h[None, :] if h.ndim == 1 else h[:, sl].T
        gam = c[sl] @ nt - hh                                            # float64: the start test
        tl = tol_arr[sl, None]
        outside = gam.max(axis=1) > tol_arr[sl]
        wn = np.linalg.norm(w[sl], axis=1)[:, None]
        # float32 screen; the parallel threshold allows for float32 rounding of n·w
        b32 = w[sl].astype(np.float32) @ nt32
        a32 = None
        if d is not None:
            dn = np.linalg.norm(d[sl], axis=1)[:, None]
            a32 = d[sl].astype(np.float32) @ nt32
        inv32 = _screen(gam.astype(np.float32), b32, a32)
        if k_top < n_facets:
            cand = np.argpartition(-inv32, k_top - 1, axis=1)[:, :k_top]
        else:
            cand = np.broadcast_to(np.arange(n_facets), (len(rows), n_facets))
        # float64 on the candidates
        nc = normals[cand]                                               # (r, k, 3)
        hc = (np.broadcast_to(h[:, None], (n_facets, len(rows))) if h.ndim == 1 else h[:, sl])
        hc = np.take_along_axis(hc.T, cand, axis=1)
        g64 = np.einsum("rkj,rj->rk", nc, c[sl]) - hc
        b64 = np.einsum("rkj,rj->rk", nc, w[sl])
        a64 = None if d is None else np.einsum("rkj,rj->rk", nc, d[sl])
        inv = _exit_rates(g64, b64, a64, tl, PARALLEL * wn, None if d is None else PARALLEL * dn)
        j = np.argmax(inv, axis=1)
        best = inv[np.arange(len(rows)), j]
        with np.errstate(divide="ignore"):
            sv = np.where(best > 0, 1.0 / best, np.inf)
        out_s[sl] = np.where(outside, -1.0, sv)
        out_k[sl] = cand[np.arange(len(rows)), j]
    return out_s, out_k


class AttainableSet:
    """The attainable set of a layout case: the union of one PolytopeSet per combination of pieces."""

    def __init__(self, shapes):
        self.shapes = list(shapes)
        per = []
        for t, sh in enumerate(self.shapes):
            B = sh.generalised()
            per.append([(t, p @ B.T) for p in sh.pieces])
        self.combos = []
        self.combo_choice = []
        for choice in itertools.product(*[range(len(p)) for p in per]):
            pieces = [per[t][i][1] for t, i in enumerate(choice)]
            owner = [per[t][i][0] for t, i in enumerate(choice)]
            self.combos.append(PolytopeSet(pieces, owner, len(self.shapes)))
            self.combo_choice.append(choice)
        self.outer = np.array([[sh.outer[i] for t, (sh, i) in enumerate(zip(self.shapes, ch))] for ch in self.combo_choice])
        self.scale = max(c.scale for c in self.combos)

    @property
    def n_facets(self) -> int:
        return sum(len(c.normals) for c in self.combos)

    def margin(self, tau, beta=None, outer=False) -> np.ndarray:
        """min over piece combinations of max_f (n_f·τ − h_f): ≤ 0 where ``tau`` (M, 3) is deliverable;
        continuous in τ (N, with the facet normals of unit length)."""
        tau = np.atleast_2d(np.asarray(tau, float))
        beta = np.ones(len(self.shapes)) if beta is None else np.asarray(beta, float)
        out = np.full(len(tau), np.inf)
        for j, combo in enumerate(self.combos):
            b = beta * self.outer[j] if outer else beta
            np.minimum(out, combo.margin(tau, b), out=out)
        return out

    def contains(self, tau, beta=None, outer=False) -> np.ndarray:
        """Is each load ``tau`` (M, 3) deliverable?  beta: per-thruster factors (T,) or (M, T)."""
        tau = np.atleast_2d(tau)
        beta = np.ones(len(self.shapes)) if beta is None else np.asarray(beta, float)
        tol = 1e-9 * self.scale
        ok = np.zeros(len(tau), bool)
        for j, combo in enumerate(self.combos):
            b = beta * self.outer[j] if outer else beta
            ok |= combo.margin(tau, b) <= tol
        return ok

    def limit(self, c, w, d=None, beta=None, outer=False, s_max=1e4):
        """Largest s such that c + σw + σ²d is deliverable for every σ in [0, s] (the first exit).

        c, w, d: (M, 3) loads at s = 0, per unit s and per unit s².  Returns (s (M,), combo (M,), facet (M,));
        s = −1 where even c cannot be held; s is capped at ``s_max``.
        The union over piece combinations is walked as a chain: every combination's exit from s = 0 is
        found in one pass; then, from the furthest exit, any combination that contains that point is
        followed to its own exit, until none goes further.  On a straight path a combination that
        contains s = 0 is an interval [0, b] and cannot extend the chain, so only those that started
        outside are checked.
        """
        c = np.atleast_2d(np.asarray(c, float))
        w = np.atleast_2d(np.asarray(w, float))
        straight = d is None or not np.any(d)
        d = np.zeros_like(c) if d is None else np.atleast_2d(np.asarray(d, float))
        beta = np.ones(len(self.shapes)) if beta is None else np.asarray(beta, float)
        m = len(c)
        tol = 1e-9 * self.scale
        offsets = []
        for j, combo in enumerate(self.combos):
            b = beta * self.outer[j] if outer else beta
            offsets.append(combo.offsets(b))
        ss, ks = [], []
        for j, combo in enumerate(self.combos):
            s, k = first_exit(combo.normals, offsets[j], c, w, None if straight else d, tol)
            ss.append(s)
            ks.append(k)
        ss, ks = np.array(ss), np.array(ks)
        j = np.argmax(ss, axis=0)
        cols = np.arange(m)
        best, combo_at, facet_at = ss[j, cols], j.copy(), ks[j, cols]
        started_out = ss < 0
        active = (best >= 0) & np.isfinite(best) & (best < s_max)
        if straight:
            active &= started_out.any(axis=0)
        for _ in range(len(self.combos) if len(self.combos) > 1 else 0):
            idx = np.flatnonzero(active)
            if idx.size == 0:
                break
            # step back a hair: the exit point of one combination is on its boundary, and the next
            # combination (e.g. the other half of a split sector) touches it there
            sc = best[idx] * (1.0 - 1e-6)
            cc = c[idx] + sc[:, None] * w[idx] + (sc ** 2)[:, None] * d[idx]
            wc = w[idx] + 2.0 * sc[:, None] * d[idx]
            dc = None if straight else d[idx]
            # the hand-over point is on the boundary of both pieces: allow for first_exit's float32
            # rounding (~1e-7 of the set's scale), or the next piece would be judged "started outside"
            slack = tol + 1e-6 * (self.scale + np.abs(cc).max(axis=1))
            moved = np.zeros(idx.size, bool)
            for jj, combo in enumerate(self.combos):
                cand = (combo_at[idx] != jj) & (started_out[jj, idx] if straight else True)
                if not cand.any():
                    continue
                h = offsets[jj]
                sub = np.flatnonzero(cand)
                hs = h[:, None] if h.ndim == 1 else h[:, idx[sub]]          # offsets, not scale factors
                inside = (combo.normals @ cc[sub].T - hs).max(axis=0) <= slack[sub]
                if not inside.any():
                    continue
                sub = sub[inside]
                hh = h if h.ndim == 1 else h[:, idx[sub]]
                s, k = first_exit(combo.normals, hh, cc[sub], wc[sub], None if dc is None else dc[sub], slack[sub])
                new = sc[sub] + np.maximum(s, 0.0)
                better = (s >= 0) & (new > best[idx[sub]] * (1.0 + 1e-9))
                if better.any():
                    tgt = idx[sub[better]]
                    best[tgt] = new[better]
                    combo_at[tgt] = jj
                    facet_at[tgt] = k[better]
                    moved[sub[better]] = True
            active[:] = False
            active[idx[moved]] = np.isfinite(best[idx[moved]]) & (best[idx[moved]] < s_max)
        best = np.where(np.isfinite(best), np.minimum(best, s_max), s_max)
        best = self._verify(best, c, w, d, beta, outer, s_max)
        return best, combo_at, facet_at

    def _inside(self, s, c, w, d, beta, outer, rows):
        tau = c[rows] + s[:, None] * w[rows] + (s ** 2)[:, None] * d[rows]
        b = beta if beta.ndim == 1 else beta[rows]
        return self.margin(tau, b, outer=outer) <= 1e-9 * self.scale

    def _verify(self, best, c, w, d, beta, outer, s_max, dv=1e-4):
        """Check each exit in float64: held just below it (in V, by ``dv`` m/s), not held just above.

        Where the check fails (a spurious exit, a missed hand-over between pieces) the limit is found
        again on the membership test alone: a scan in V from 0 to the first failing point, then bisection.
        """
        rows = np.flatnonzero((best > 0) & (best < s_max))
        if rows.size == 0:
            return best
        v = np.sqrt(best[rows])
        below = self._inside(np.maximum(v - dv, 0.0) ** 2, c, w, d, beta, outer, rows)
        above = self._inside((v + dv) ** 2, c, w, d, beta, outer, rows)
        bad = rows[~below | above]
        if bad.size == 0:
            return best
        best = best.copy()
        v_max = float(np.sqrt(s_max))
        grid = np.linspace(0.0, v_max, int(np.ceil(v_max / 0.05)) + 1)
        for r in bad:
            rr = np.full(grid.size, r)
            ok = self._inside(grid ** 2, c, w, d, beta, outer, rr)
            if not ok[0]:
                best[r] = -1.0
                continue
            if ok.all():
                best[r] = s_max
                continue
            j = int(np.argmin(ok))
            lo, hi = grid[j - 1], grid[j]
            while hi - lo > 1e-7 * max(hi, 1.0):
                mid = 0.5 * (lo + hi)
                if self._inside(np.array([mid * mid]), c, w, d, beta, outer, np.array([r]))[0]:
                    lo = mid
                else:
                    hi = mid
            best[r] = lo * lo
        return best

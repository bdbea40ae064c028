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
        keep = dim >= 2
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


def first_exit(normals, h, c, w, d, tol, dtype=np.float32):
    """First s ≥ 0 where c + s w + s² d leaves {τ: n·τ ≤ h}; −1 where it starts outside; inf if never.

    normals (F, 3); h (F,) or (F, M); c, w, d (M, 3) (d None for a straight path).
    Returns (s (M,), binding facet index (M,)).

    Per facet, g(s) = a s² + b s + γ with γ = n·c − h ≤ 0 inside; the exit root is
    s_f = 2γ/(−b − √D), D = b² − 4aγ, so 1/s_f = (b + √D)/(−2γ), which is > 0 exactly for the facets the
    path crosses outwards (D < 0: never).  The exit is 1/max_f(1/s_f): one fused pass, no division
    by b, and the work runs in float32 on (M, F) rows (relative error ~1e-6, far below 0.01 m/s).
    """
    m = len(c)
    out_s = np.empty(m)
    out_k = np.empty(m, dtype=np.int64)
    nt = np.ascontiguousarray(normals.T, dtype=dtype)
    step = max(1, _CHUNK // max(len(normals), 1))
    for lo in range(0, m, step):
        sl = slice(lo, min(m, lo + step))
        hh = (h[None, :] if h.ndim == 1 else h[:, sl].T).astype(dtype, copy=False)
        gam = c[sl].astype(dtype) @ nt
        gam -= hh
        outside = gam.max(axis=1) > tol
        b = w[sl].astype(dtype) @ nt
        np.multiply(gam, -2.0 if d is not None else -1.0, out=gam)      # gam := −2γ (or −γ) ≥ 0 inside
        if d is None:
            np.maximum(b, 0.0, out=b)                                  # (b + |b|)/2
            inv = np.divide(b, gam, out=b)
        else:
            a = d[sl].astype(dtype) @ nt
            disc = b * b
            disc += 2.0 * a * gam                                      # D = b² − 4aγ (gam holds −2γ)
            bad = disc < 0
            np.sqrt(np.maximum(disc, 0.0, out=disc), out=disc)
            b += disc
            inv = np.divide(b, gam, out=b)
            inv[bad] = 0.0
        inv[~np.isfinite(inv)] = 0.0                                   # γ = 0 (on a facet) with b ≤ 0
        k = np.argmax(inv, axis=1)
        best = inv[np.arange(inv.shape[0]), k].astype(np.float64)
        with np.errstate(divide="ignore"):
            sv = np.where(best > 0, 1.0 / best, np.inf)
        out_s[sl] = np.where(outside, -1.0, sv)
        out_k[sl] = k
    return out_s, out_k


def line_interval(normals, h, c, w, tol):
    """Feasible interval [lo, hi] of s ≥ 0 on the straight path c + s w (empty: lo > hi).

    Returns (lo, hi, facet of hi), each (M,).  One pass over the facets: facets with n·w > 0 bound s
    from above, those with n·w < 0 from below.
    """
    m = len(c)
    lo_out, hi_out = np.empty(m), np.empty(m)
    k_out = np.empty(m, dtype=np.int64)
    nt = np.ascontiguousarray(normals.T)
    step = max(1, _CHUNK // max(len(normals), 1))
    for lo in range(0, m, step):
        sl = slice(lo, min(m, lo + step))
        hh = h[None, :] if h.ndim == 1 else h[:, sl].T
        gam = c[sl] @ nt
        gam -= hh
        b = w[sl] @ nt
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.divide(gam, b)
        np.negative(r, out=r)
        pos = b > 0
        upper = np.where(pos, r, np.inf)
        lower = np.where(b < 0, r, -np.inf)
        flat_bad = ((b == 0) & (gam > tol)).any(axis=1)      # parallel facet already violated
        k = np.argmin(upper, axis=1)
        rows = np.arange(upper.shape[0])
        hi = upper[rows, k]
        lo_s = np.maximum(lower.max(axis=1), 0.0)
        hi = np.where(flat_bad, -np.inf, hi)
        lo_out[sl], hi_out[sl], k_out[sl] = lo_s, hi, k
    return lo_out, hi_out, k_out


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
        The union over piece combinations is walked as a chain: from the current point, every
        combination that contains it is followed to its exit, and the furthest exit is the next point.
        """
        c = np.atleast_2d(np.asarray(c, float))
        w = np.atleast_2d(np.asarray(w, float))
        straight = d is None or not np.any(d)
        d = np.zeros_like(c) if d is None else np.atleast_2d(np.asarray(d, float))
        beta = np.ones(len(self.shapes)) if beta is None else np.asarray(beta, float)
        m = len(c)
        tol = 1e-9 * self.scale
        if straight:
            return self._limit_straight(c, w, beta, outer, s_max, tol)
        s_cur = np.zeros(m)
        best = np.full(m, -1.0)
        combo_at = np.full(m, -1)
        facet_at = np.full(m, -1)
        active = np.ones(m, bool)
        for _ in range(len(self.combos) + 1):
            if not active.any():
                break
            idx = np.flatnonzero(active)
            sc = s_cur[idx]
            cc = c[idx] + sc[:, None] * w[idx] + (sc ** 2)[:, None] * d[idx]
            wc = w[idx] + 2.0 * sc[:, None] * d[idx]
            dc = d[idx]
            step_best = np.full(len(idx), -1.0)
            step_combo = np.full(len(idx), -1)
            step_facet = np.full(len(idx), -1)
            for j, combo in enumerate(self.combos):
                b = beta * self.outer[j] if outer else beta
                bb = b if b.ndim == 1 else b[idx]
                h = combo.offsets(bb)
                if _ > 0:
                    # after the first step, follow only the combinations that contain the point
                    inside = combo.margin(cc, bb) <= tol
                    if not inside.any():
                        continue
                    s = np.full(len(idx), -1.0)
                    f = np.full(len(idx), -1)
                    hi = h if h.ndim == 1 else h[:, inside]
                    s[inside], f[inside] = first_exit(combo.normals, hi, cc[inside], wc[inside],
                                                      None if straight else dc[inside], tol)
                else:
                    s, f = first_exit(combo.normals, h, cc, wc, None if straight else dc, tol)
                better = s > step_best
                step_best = np.where(better, s, step_best)
                step_combo = np.where(better, j, step_combo)
                step_facet = np.where(better, f, step_facet)
            held = step_best >= 0
            new = np.where(held, sc + step_best, -1.0)
            first = best[idx] < 0
            improved = held & (first | (new > best[idx] + 1e-12 * np.maximum(1.0, best[idx])))
            upd = idx[improved]
            best[upd] = new[improved]
            combo_at[upd] = step_combo[improved]
            facet_at[upd] = step_facet[improved]
            # continue only where the chain moved on, is finite and below the cap
            s_cur[upd] = best[upd]
            active[:] = False
            active[upd] = np.isfinite(best[upd]) & (best[upd] < s_max) & (len(self.combos) > 1)
        best = np.where(np.isfinite(best), np.minimum(best, s_max), s_max)
        return best, combo_at, facet_at

    def _limit_straight(self, c, w, beta, outer, s_max, tol):
        """Straight path: each combination's feasible s is an interval; all of them usually contain 0
        (then the union's exit is the largest exit).  Where some combination starts outside, its
        interval may begin later: those points are walked as a union of intervals (float64)."""
        m = len(c)
        ss, ks = [], []
        for j, combo in enumerate(self.combos):
            b = beta * self.outer[j] if outer else beta
            s, k = first_exit(combo.normals, combo.offsets(b), c, w, None, tol)
            ss.append(s)
            ks.append(k)
        ss, ks = np.array(ss), np.array(ks)
        j = np.argmax(ss, axis=0)
        cols = np.arange(m)
        best, combo_at, facet = ss[j, cols], j, ks[j, cols]
        redo = np.flatnonzero((ss < 0).any(axis=0)) if len(self.combos) > 1 else np.array([], int)
        if redo.size:
            los, his, kk = [], [], []
            for jj, combo in enumerate(self.combos):
                b = beta * self.outer[jj] if outer else beta
                h = combo.offsets(b)
                lo, hi, k = line_interval(combo.normals, h if h.ndim == 1 else h[:, redo], c[redo], w[redo], tol)
                los.append(lo)
                his.append(hi)
                kk.append(k)
            lo, hi, kk = np.array(los), np.array(his), np.array(kk)
            eps = 1e-9 * np.maximum(1.0, np.abs(np.where(np.isfinite(hi), hi, 0.0)).max(axis=0))
            ok = lo <= hi + eps
            cur = np.where((ok & (lo <= eps)).any(axis=0), 0.0, -1.0)
            cat = np.full(redo.size, -1)
            for _ in range(len(self.combos)):
                reach = ok & (lo <= cur + eps) & (hi >= cur - eps) & (cur >= 0)
                cand = np.where(reach, hi, -np.inf)
                jj = np.argmax(cand, axis=0)
                nb = cand[jj, np.arange(redo.size)]
                moved = nb > cur + eps
                cat = np.where(reach.any(axis=0) & (moved | (cat < 0)), jj, cat)
                cur = np.where(moved, nb, cur)
                if not moved.any():
                    break
            best[redo] = cur
            combo_at[redo] = cat
            facet[redo] = np.where(cat >= 0, kk[np.maximum(cat, 0), np.arange(redo.size)], -1)
        best = np.where(np.isfinite(best), np.minimum(best, s_max), s_max)
        return best, combo_at, facet

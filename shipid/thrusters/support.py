"""Thruster pieces as exact support-function tables, for the per-path limit solver (:mod:`.pathexit`).

A convex piece (a sector of an azimuth's disc, a tunnel's segment, the convex hull of a sector-cut disc)
is described by its boundary in the order of the outward normal angle ψ:

- ``HOLD``: a corner v, held over its normal cone (the support is q·v, the maximiser v);
- ``ARC``: an arc of the disc of radius R about the origin (the maximiser R·(cos ψ, sin ψ), support R|q|):
  exact, no polygon;
- ``SOFT``: a short chord of a curve that is neither a circle nor straight (skeg-flushing spirals, rudder
  fans): the maximiser moves linearly along it over the normal angles of its two ends, the support is that
  of the polygon (exact for the polygon, an inner set; ``outer`` ≥ 1 scales it to an outer one);
- a boundary between two ``HOLD`` rows is a straight edge of the true set (a tunnel, a sector's radial
  side, a notch line, the chord across a forbidden sector): a kink of the support function.

Look-ups are vectorised over (paths, thrusters) by one ``searchsorted`` on keys ``piece·8 + ψ_rel``.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["HOLD", "ARC", "SOFT", "PieceTable", "piece_segments", "convex_polygon"]

TWO_PI = 2.0 * math.pi
HOLD, ARC, SOFT, STRAIGHT = 0, 1, 2, 3


def convex_polygon(points, rel=1e-12) -> np.ndarray:
    """Counter-clockwise convex hull (monotone chain) without collinear points; 1 or 2 rows if degenerate."""
    p = np.unique(np.asarray(points, float), axis=0)
    if len(p) <= 2:
        return p
    scale = float(np.abs(p).max()) or 1.0
    tol = rel * scale * scale
    order = np.lexsort((p[:, 1], p[:, 0]))
    p = p[order]

    def half(pts):
        out = []
        for q in pts:
            while len(out) >= 2:
                a, b = out[-2], out[-1]
                if (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]) <= tol:
                    out.pop()
                else:
                    break
            out.append(q)
        return out

    lower, upper = half(p), half(p[::-1])
    hull = np.array(lower[:-1] + upper[:-1])
    if len(hull) < 3:                       # all collinear: the two extreme points
        return np.array([p[0], p[-1]])
    return hull


def _classify(verts, shape, scale):
    """Kind of each edge v_k -> v_{k+1} of the true piece: ARC (circle of radius t_forward), STRAIGHT or SOFT."""
    m = len(verts)
    kinds = np.full(m, STRAIGHT)
    if m < 3 or shape is None or shape.kind == "tunnel" or shape.radius_fn is None:
        return kinds
    v0, v1 = verts, np.roll(verts, -1, axis=0)
    r0, r1 = np.hypot(v0[:, 0], v0[:, 1]), np.hypot(v1[:, 0], v1[:, 1])
    at_origin = (r0 <= 1e-12 * scale) | (r1 <= 1e-12 * scale)
    f0, f1 = np.arctan2(v0[:, 1], v0[:, 0]), np.arctan2(v1[:, 1], v1[:, 0])
    gap = np.mod(f1 - f0, TWO_PI)
    probes = f0[:, None] + gap[:, None] * np.array([0.23, 0.5, 0.77])[None, :]
    true_r = shape.radius(probes)
    e = v1 - v0
    nrm = np.stack([e[:, 1], -e[:, 0]], axis=1)                           # outward (CCW)
    b = np.einsum("ij,ij->i", nrm, v0)
    den = nrm[:, 0:1] * np.cos(probes) + nrm[:, 1:2] * np.sin(probes)
    with np.errstate(divide="ignore", invalid="ignore"):
        chord_r = b[:, None] / den
    t = float(shape.t_forward)
    rel = 1e-9
    arc = (shape.kind == "azimuth") & (np.abs(r0 - t) <= rel * t) & (np.abs(r1 - t) <= rel * t) & \
        np.all(np.abs(true_r - t) <= rel * t, axis=1) & (gap < math.pi)
    straight = np.all(np.abs(true_r - chord_r) <= 1e-7 * scale, axis=1)
    kinds = np.where(at_origin, STRAIGHT, np.where(arc, ARC, np.where(straight, STRAIGHT, SOFT)))
    return kinds


def _soft_outer(verts, kinds, shape):
    """k ≥ 1 with the true boundary along SOFT chords inside k·polygon (dense check, 32 points per chord)."""
    soft = np.flatnonzero(kinds == SOFT)
    if soft.size == 0 or shape is None or shape.radius_fn is None:
        return 1.0
    v0, v1 = verts[soft], np.roll(verts, -1, axis=0)[soft]
    f0, f1 = np.arctan2(v0[:, 1], v0[:, 0]), np.arctan2(v1[:, 1], v1[:, 0])
    gap = np.mod(f1 - f0, TWO_PI)
    phi = f0[:, None] + gap[:, None] * np.linspace(0.0, 1.0, 33)[None, :]
    r = shape.radius(phi)
    e = v1 - v0
    nrm = np.stack([e[:, 1], -e[:, 0]], axis=1)
    b = np.einsum("ij,ij->i", nrm, v0)
    g = (nrm[:, 0:1] * r * np.cos(phi) + nrm[:, 1:2] * r * np.sin(phi)) / np.maximum(b[:, None], 1e-300)
    return float(max(1.0, g.max()))


def piece_segments(verts, shape=None, kinds=None, smooth_cone=0.05):
    """Segment rows of one convex piece: list of (psi_start, width, kind, a(2), b(2), kink, kink_edge(2)).

    ``verts``: CCW convex polygon (1, 2 or more rows) with vertices on the true boundary; ``kinds``: per
    edge ARC/STRAIGHT/SOFT (default: from ``shape``'s radius function).  A vertex whose normal cone is
    narrower than ``smooth_cone`` (rad) is a sample of a smooth curve: SOFT chords on either side share its
    cone, so that the maximiser moves continuously.  Returns (rows, outer factor of the SOFT chords).
    """
    v = np.asarray(verts, float)
    zero = np.zeros(2)
    if len(v) == 1:
        return [(0.0, TWO_PI, HOLD, v[0], v[0], False, zero)], 1.0
    m = len(v)
    scale = float(np.abs(v).max()) or 1.0
    if kinds is None:
        kinds = _classify(v, shape, scale) if m > 2 else np.full(m, STRAIGHT)
    kinds = np.asarray(kinds).copy()
    outer = _soft_outer(v, kinds, shape)
    if np.all(kinds == ARC):                                 # a full disc
        r = float(np.mean(np.hypot(v[:, 0], v[:, 1])))
        return [(0.0, TWO_PI, ARC, np.array([r, 0.0]), np.array([r, 0.0]), False, zero)], 1.0
    e = np.roll(v, -1, axis=0) - v
    alpha = np.arctan2(-e[:, 0], e[:, 1])                   # outward normal angle of edge k (CCW)
    polar = np.arctan2(v[:, 1], v[:, 0])
    kprev = np.roll(kinds, 1)
    psi_in = np.where(kprev == ARC, polar, np.roll(alpha, 1))
    psi_out = np.where(kinds == ARC, polar, alpha)
    cone = np.mod(psi_out - psi_in, TWO_PI)
    cone[(kprev == ARC) & (kinds == ARC)] = 0.0
    smooth = cone <= smooth_cone
    nxt = np.roll(np.arange(m), -1)
    # a SOFT chord between two corners is a straight edge of the polygon (a kink)
    kinds[(kinds == SOFT) & ~smooth & ~smooth[nxt]] = STRAIGHT
    kprev = np.roll(kinds, 1)
    rows = []
    for k in range(m):
        lo, hi = psi_in[k], psi_in[k] + cone[k]
        if kprev[k] == SOFT and smooth[k]:
            lo = lo + 0.5 * cone[k]
        if kinds[k] == SOFT and smooth[k]:
            hi = hi - 0.5 * cone[k]
        if hi - lo > 1e-15:
            kink = kprev[k] == STRAIGHT
            rows.append((lo, hi - lo, HOLD, v[k], v[k], bool(kink), v[k] - v[k - 1] if kink else zero))
        j = nxt[k]
        if kinds[k] == ARC:
            r = 0.5 * (np.hypot(*v[k]) + np.hypot(*v[j]))
            rows.append((polar[k], float(np.mod(polar[j] - polar[k], TWO_PI)), ARC, np.array([r, 0.0]),
                         np.array([r, 0.0]), False, zero))
        elif kinds[k] == SOFT:
            lo = alpha[k] - (0.5 * cone[k] if smooth[k] else 0.0)
            hi = alpha[k] + (0.5 * cone[j] if smooth[j] else 0.0)
            rows.append((lo, hi - lo, SOFT, v[k], v[j], False, zero))
    return rows, outer


class PieceTable:
    """All pieces of a study as one segment table.

    ``add(verts, shape)`` returns a piece id; after ``freeze()`` the arrays serve :meth:`lookup`.
    """

    def __init__(self):
        self._rows = []
        self._pieces = []       # (start, first_row, n_rows, outer, verts)

    def add(self, verts, shape=None, kinds=None) -> int:
        rows, outer = piece_segments(verts, shape, kinds)
        start = rows[0][0]
        self._pieces.append((start, len(self._rows), len(rows), outer, np.asarray(verts, float)))
        self._rows.extend(rows)
        return len(self._pieces) - 1

    def freeze(self) -> "PieceTable":
        rows, pcs = self._rows, self._pieces
        self.start = np.array([p[0] for p in pcs])
        self.first = np.array([p[1] for p in pcs], dtype=np.int64)
        self.count = np.array([p[2] for p in pcs], dtype=np.int64)
        self.outer = np.array([p[3] for p in pcs])
        self.verts = [p[4] for p in pcs]
        owner = np.repeat(np.arange(len(pcs)), self.count)
        rel = np.mod(np.array([r[0] for r in rows]) - self.start[owner], TWO_PI)
        rel[self.first] = 0.0
        self.rel0 = rel
        self.width = np.array([r[1] for r in rows])
        self.kind = np.array([r[2] for r in rows], dtype=np.int8)
        self.a = np.array([r[3] for r in rows])
        self.b = np.array([r[4] for r in rows])
        self.kink = np.array([r[5] for r in rows], dtype=bool)
        self.kedge = np.array([r[6] for r in rows])
        self.keys = owner * 8.0 + rel
        self.row_owner = owner
        # next / previous kink boundary angle (relative to the piece start; cyclic, may leave [0, 2π))
        nk = np.full(len(rows), np.inf)
        pk = np.full(len(rows), -np.inf)
        nki = np.full(len(rows), -1, dtype=np.int64)
        pki = np.full(len(rows), -1, dtype=np.int64)
        for p in range(len(pcs)):
            sl = slice(self.first[p], self.first[p] + self.count[p])
            idx_k = np.flatnonzero(self.kink[sl]) + self.first[p]
            if idx_k.size == 0:
                continue
            ks = rel[idx_k]
            r = rel[sl]
            i1 = np.searchsorted(ks, r, side="right")                    # first kink strictly after r
            nk[sl] = np.where(i1 < ks.size, ks[np.minimum(i1, ks.size - 1)], ks[0] + TWO_PI)
            nki[sl] = idx_k[np.where(i1 < ks.size, np.minimum(i1, ks.size - 1), 0)]
            i2 = i1 - 1                                                   # last kink at or before r
            pk[sl] = np.where(i2 >= 0, ks[np.maximum(i2, 0)], ks[-1] - TWO_PI)
            pki[sl] = idx_k[np.where(i2 >= 0, np.maximum(i2, 0), ks.size - 1)]
        self.next_kink, self.prev_kink = nk, pk
        self.next_kink_row, self.prev_kink_row = nki, pki
        self.rmax = np.array([float(np.hypot(v[:, 0], v[:, 1]).max()) if len(v) else 0.0 for v in self.verts])
        del self._rows
        return self

    @property
    def n_pieces(self) -> int:
        return len(self.start)

    def lookup(self, pid, psi):
        """Row index and relative angle for pieces ``pid`` and normal angles ``psi`` (same shape)."""
        rel = np.mod(psi - self.start[pid], TWO_PI)
        j = np.searchsorted(self.keys, pid * 8.0 + rel, side="right") - 1
        return j, rel

    def evaluate(self, pid, q):
        """Smoothed maximiser f (…, 2), curvature ρ (…), exact support h (…), row j and ψ for q (…, 2)."""
        psi = np.arctan2(q[..., 1], q[..., 0])
        qn = np.hypot(q[..., 0], q[..., 1])
        j, rel = self.lookup(pid, psi)
        kind = self.kind[j]
        a, b = self.a[j], self.b[j]
        u = np.clip((rel - self.rel0[j]) / self.width[j], 0.0, 1.0)
        c, s = np.cos(psi), np.sin(psi)
        arc = kind == ARC
        radius = a[..., 0]
        f = np.where(arc[..., None], radius[..., None] * np.stack([c, s], axis=-1), a + u[..., None] * (b - a))
        tang = np.stack([-s, c], axis=-1)
        soft_rho = np.einsum("...i,...i->...", b - a, tang) / self.width[j]
        rho = np.where(arc, radius, np.where(kind == SOFT, np.maximum(soft_rho, 0.0), 0.0))
        qa = np.einsum("...i,...i->...", q, a)
        h = np.where(arc, radius * qn, np.where(kind == SOFT, np.maximum(qa, np.einsum("...i,...i->...", q, b)), qa))
        return f, rho, h, j, psi

    def support(self, pid, q):
        """Exact support of the (inner) piece in directions q (…, 2)."""
        return self.evaluate(pid, q)[2]

    def gauge(self, pid, point) -> np.ndarray:
        """max over the boundary normals of u·p / h(u): ≤ 1 where ``point`` (…, 2) lies in piece ``pid``.
        (Loops over the given rows; meant for a few points.)"""
        pid = np.atleast_1d(pid)
        point = np.atleast_2d(point)
        out = np.zeros(len(pid))
        for k, (p, x) in enumerate(zip(pid, point)):
            sl = slice(self.first[p], self.first[p] + self.count[p])
            psi = self.start[p] + np.concatenate([self.rel0[sl], self.rel0[sl] + self.width[sl]])
            u = np.stack([np.cos(psi), np.sin(psi)], axis=1)
            h = self.support(np.full(len(psi), p), u)
            ux = u @ x
            with np.errstate(divide="ignore", invalid="ignore"):
                g = np.where(h > 1e-12 * max(self.rmax[p], 1.0), ux / h, np.where(ux > 1e-9 * max(self.rmax[p], 1.0), np.inf, 0.0))
            val = float(np.max(g))
            # an arc whose range holds the point's direction
            phi = math.atan2(x[1], x[0])
            j, _ = self.lookup(np.array([p]), np.array([phi]))
            if self.kind[j[0]] == ARC:
                val = max(val, float(np.hypot(*x)) / self.a[j[0], 0])
            out[k] = val
        return out

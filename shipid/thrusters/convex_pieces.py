"""Thruster pieces as small constraint sets, for the batched path-limit solver (:mod:`.path_limit`).

Every convex piece of a :class:`~shipid.thrusters.regions.ThrusterShape` becomes a set in its own
coordinates z (2 numbers), mapped to the force by f = P z:

- a 2-D piece (an azimuth's disc or wedge, a notched wedge, a rudder fan): P = I and
  {A z ≤ b, |z| ≤ R}.  Edges of the polygon that sample the disc of the rated thrust (both ends and the
  middle on it) are replaced by the disc itself, so arcs are exact, not polygons; collinear edges merge;
  what is left are the straight sides (radial edges, notch lines, chords over forbidden sectors) and,
  for curves that are neither (skeg-flushing spirals, rudder fans), the polygon's chords, an inner set
  that ``outer`` (≥ 1) scales to an outer one;
- a segment (a tunnel, a propeller astern): P = [e, 0], z₁ in [lo, hi] and a dummy z₂ in [−1, 1].

Index 0 of each thruster is the convex hull of all its pieces (the relaxation a branch-and-bound starts
from); 1…n are the pieces.  Tables are padded to a common number of rows so that a (paths, thrusters)
choice of pieces is one gather.  Forces are in units of ``scale`` (the largest rated thrust).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["PieceTables", "piece_tables"]

_PAD_B = 1.0          # a padding row 0·z ≤ 1 adds a constant to the barrier and nothing else


@dataclass
class PieceTables:
    """Constraint tables; shapes (T, P, ...) with P = 1 + the largest number of pieces."""

    P: np.ndarray          # (T, P, 2, 2)
    A: np.ndarray          # (T, P, K, 2)
    b: np.ndarray          # (T, P, K)
    R: np.ndarray          # (T, P): disc radius, 0 = no disc constraint
    z0: np.ndarray         # (T, P, 2): a strictly interior point
    outer: np.ndarray      # (T, P): factor on b that gives a set containing the true piece
    soft: np.ndarray       # (T, P) bool: some rows are chords of a curve (outer > 1)
    n_pieces: np.ndarray   # (T,)
    G: np.ndarray          # (T, P, 3, 2): B_t P, with the yaw row divided by ``length``
    scale: float           # N per unit force
    length: float          # m per unit yaw arm

    @property
    def any_soft(self) -> bool:
        return bool(self.soft.any())


def _ccw_hull(points, rel=1e-12):
    p = np.unique(np.round(np.asarray(points, float), 12), axis=0)
    if len(p) <= 2:
        return p
    tol = rel * float(np.abs(p).max()) ** 2
    p = p[np.lexsort((p[:, 1], p[:, 0]))]

    def half(pts):
        out = []
        for q in pts:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (q[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0])) <= tol:
                out.pop()
            out.append(q)
        return out

    lower, upper = half(p), half(p[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _polygon_rows(verts, radius_fn, rated, rel=1e-7):
    """H-form of a convex polygon (CCW) with the disc of radius ``rated`` standing in for arc edges.

    Returns (A (k, 2), b (k,), R, soft): R = ``rated`` if any edge was an arc, else 0; ``soft`` when a
    kept edge is a chord of a curved boundary (the true set bulges beyond it).
    """
    v = verts
    e = np.roll(v, -1, axis=0) - v
    mid = v + 0.5 * e
    r_end0, r_end1 = np.hypot(*v.T), np.hypot(*np.roll(v, -1, axis=0).T)
    r_mid = np.hypot(*mid.T)
    phi_mid = np.arctan2(mid[:, 1], mid[:, 0])
    true_mid = radius_fn(np.mod(phi_mid, 2 * math.pi)) if radius_fn is not None else r_mid
    tol = rel * rated
    on_disc = (np.abs(r_end0 - rated) <= tol) & (np.abs(r_end1 - rated) <= tol) & (np.abs(true_mid - rated) <= tol)
    normal = np.stack([e[:, 1], -e[:, 0]], axis=1)
    length = np.hypot(*normal.T)
    keep = ~on_disc & (length > 1e-12 * rated)
    n = normal[keep] / length[keep, None]
    b = np.einsum("ij,ij->i", n, v[keep])
    through_origin = np.abs(b) <= 1e-12 * rated
    # a kept edge is exact when the true boundary passes through its middle (a straight side)
    soft = bool(np.any(~through_origin & (true_mid[keep] > r_mid[keep] + tol)))
    # merge collinear neighbours (a notch line sampled at several angles)
    if len(n):
        key = np.round(np.column_stack([n, b / rated]), 9)
        _, idx = np.unique(key, axis=0, return_index=True)
        n, b = n[np.sort(idx)], b[np.sort(idx)]
    return n, b, (rated if on_disc.any() else 0.0), soft


def _piece(verts, radius_fn, rated, outer):
    """(P, A, b, R, z0, outer, soft) of one piece, in force units."""
    verts = np.asarray(verts, float)
    if len(verts) == 2 or np.linalg.matrix_rank(verts - verts.mean(axis=0), tol=1e-9 * rated) < 2:
        ends = verts[[0, -1]] if len(verts) == 2 else verts[[np.argmin(verts @ (verts[-1] - verts[0])),
                                                              np.argmax(verts @ (verts[-1] - verts[0]))]]
        d = ends[1] - ends[0]
        if np.hypot(*d) <= 1e-12 * rated:
            return None                                   # {0}: contained in every other piece
        e = d / np.hypot(*d)
        lo, hi = sorted((float(ends[0] @ e), float(ends[1] @ e)))
        P = np.array([[e[0], 0.0], [e[1], 0.0]])
        A = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
        b = np.array([hi, -lo, 1.0, 1.0])
        return P, A, b, 0.0, np.array([0.5 * (lo + hi), 0.0]), 1.0, False
    hull = _ccw_hull(verts)
    A, b, R, soft = _polygon_rows(hull, radius_fn, rated)
    z0 = hull.mean(axis=0)
    return np.eye(2), A, b, R, z0, (float(outer) if soft else 1.0), soft


def piece_tables(shapes, length=None) -> PieceTables:
    """Tables for the working thrusters ``shapes`` (list of ThrusterShape)."""
    scale = max([max(sh.t_forward, sh.t_reverse) for sh in shapes] + [1.0])
    length = float(length or max([abs(sh.x) for sh in shapes] + [abs(sh.y) for sh in shapes] + [1.0]))
    per = []
    for sh in shapes:
        rated = max(sh.t_forward, sh.t_reverse, 1e-300)
        fn = sh.radius_fn
        pieces = [_piece(p, fn, sh.t_forward if sh.kind == "azimuth" else rated, k) for p, k in zip(sh.pieces, sh.outer)]
        pieces = [p for p in pieces if p is not None]
        if len(pieces) > 1:
            allv = np.vstack(sh.pieces)
            relax = _piece(allv, fn, sh.t_forward if sh.kind == "azimuth" else rated, max(sh.outer))
            # the hull of a fan and an astern segment, of wedges and chords: its chords are exact hull edges,
            # but a curve's chords stay inner; ``outer`` is the largest of the pieces'
            relax = (relax[0], relax[1], relax[2], relax[3], relax[4], max(p[5] for p in pieces), any(p[6] for p in pieces))
        elif pieces:
            relax = pieces[0]
        else:
            relax = None
        per.append((relax, pieces))
    n_p = 1 + max(len(p[1]) for p in per)
    k_max = max(len(x[1]) for rel, ps in per for x in ([rel] if rel else []) + ps) if per else 1
    T = len(shapes)
    P = np.zeros((T, n_p, 2, 2))
    A = np.zeros((T, n_p, k_max, 2))
    b = np.full((T, n_p, k_max), _PAD_B)
    R = np.zeros((T, n_p))
    z0 = np.zeros((T, n_p, 2))
    outer = np.ones((T, n_p))
    soft = np.zeros((T, n_p), bool)
    n_pieces = np.zeros(T, dtype=np.int64)
    for t, (relax, pieces) in enumerate(per):
        if relax is None:                     # a thruster with no thrust at all: a zero box
            relax = (np.zeros((2, 2)), np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]), np.ones(4), 0.0,
                     np.zeros(2), 1.0, False)
            pieces = []
        n_pieces[t] = len(pieces)
        for j, pc in enumerate([relax] + pieces if pieces else [relax, relax]):
            if j >= n_p:
                break
            Pm, Am, bm, Rm, zm, om, sm = pc
            P[t, j], R[t, j], z0[t, j], outer[t, j], soft[t, j] = Pm, Rm / scale, zm / scale, om, sm
            A[t, j, :len(Am)] = Am
            b[t, j, :len(bm)] = bm / scale
            # the dummy coordinate's box of a segment is in units already
            if np.allclose(Pm[:, 1], 0.0) and len(bm) == 4:
                b[t, j, 2:4] = 1.0
        n_pieces[t] = max(n_pieces[t], 1)
    Bm = np.stack([sh.generalised() for sh in shapes]) if shapes else np.zeros((0, 3, 2))
    Bm = Bm * np.array([1.0, 1.0, 1.0 / length])[None, :, None]
    G = np.einsum("tij,tpjk->tpik", Bm, P)
    return PieceTables(P, A, b, R, z0, outer, soft, n_pieces, G, float(scale), length)

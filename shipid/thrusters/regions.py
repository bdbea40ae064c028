"""What each thruster can deliver: its attainable force set in its own (Fx, Fy) plane, as convex pieces.

An azimuth is a disc of radius T (N), minus forbidden sectors, with loss notches where its jet would
flush a dead neighbour (DNV 3.11.4: the capacity is interpolated linearly in Cartesian coordinates
between the notch centre and its edges).  A tunnel is a segment along y, a propeller a segment along x;
a propeller with a rudder adds the fan (T(1 − C_X α²), T·C_Y·α), |α| ≤ 30° for forward thrust.

Each set is a star-shaped region about the origin, described by its polar radius R(φ) (``radius``) and
split into convex pieces (angular wedges ≤ 180° between reflex corners) that are polygons with vertices
on the true boundary: an inner approximation.  ``outer`` is the factor k ≥ 1 such that k·piece contains
the true piece (from a dense check of the boundary), which brackets every capability limit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["ThrusterShape", "Notch", "azimuth_shape", "tunnel_shape", "propeller_shape"]

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Notch:
    """A loss sector: centre and half-width (rad, thrust direction), capacity factor at the centre."""

    centre: float
    half_width: float
    factor: float


@dataclass
class ThrusterShape:
    """A thruster's attainable set.  ``pieces``: list of (k, 2) vertex arrays (N), each convex, containing 0."""

    name: str
    kind: str
    x: float
    y: float
    t_forward: float
    t_reverse: float
    pieces: list
    outer: list
    radius_fn: object = field(repr=False, default=None)

    def radius(self, phi) -> np.ndarray:
        """Largest thrust (N) the thruster can give in direction ``phi`` (rad); 0 where it cannot push."""
        return self.radius_fn(np.mod(np.asarray(phi, float), TWO_PI))

    def utilisation(self, force: np.ndarray) -> np.ndarray:
        """|f| / R(direction of f) for forces (..., 2); 0 for a zero force."""
        force = np.asarray(force, float)
        mag = np.hypot(force[..., 0], force[..., 1])
        phi = np.arctan2(force[..., 1], force[..., 0])
        # a force on the edge of a forbidden sector (to rounding, 1e-6 rad) has that edge's radius
        r = np.maximum(self.radius(phi), np.maximum(self.radius(phi + 1e-6), self.radius(phi - 1e-6)))
        return np.where(mag > 1e-9 * max(self.t_forward, 1.0), mag / np.maximum(r, 1e-300), 0.0)

    def generalised(self) -> np.ndarray:
        """B (3×2): [Fx, Fy] -> [X, Y, N] = [Fx, Fy, x·Fy − y·Fx] (body frame, N positive bow to starboard)."""
        return np.array([[1.0, 0.0], [0.0, 1.0], [-self.y, self.x]])


def _in_arc(phi, start, end):
    return np.mod(phi - start, TWO_PI) <= (end - start) + 1e-12


def _notch_radius(phi, t, notches):
    """Polar radius of the disc with notches: min over notches of the straight-line boundary."""
    r = np.full_like(phi, t, dtype=float)
    for n in notches:
        d = np.mod(phi - n.centre + math.pi, TWO_PI) - math.pi      # signed offset from the notch centre
        inside = np.abs(d) < n.half_width
        if not np.any(inside):
            continue
        # line from C = βT at angle 0 to E = T at angle ±w (local frame), ray at angle d
        w = n.half_width * np.where(d[inside] < 0, -1.0, 1.0)      # the centre itself: either side
        cx, cy = n.factor * t, 0.0
        ex, ey = t * np.cos(w), t * np.sin(w)
        ux, uy = np.cos(d[inside]), np.sin(d[inside])
        # solve ρ·u = C + λ(E − C)  ->  ρ = (cx·(ey−cy) − cy·(ex−cx)) / (ux·(ey−cy) − uy·(ex−cx))
        den = ux * (ey - cy) - uy * (ex - cx)
        rho = (cx * (ey - cy) - cy * (ex - cx)) / np.where(np.abs(den) > 1e-15, den, 1e-15)
        r[inside] = np.minimum(r[inside], rho)
    return r


def _outer_factor(verts, dense):
    """Smallest k ≥ 1 with dense boundary points inside k·conv(verts) (gauge of the polygon)."""
    if len(verts) < 3:
        return 1.0
    v = np.asarray(verts)
    e = np.roll(v, -1, axis=0) - v
    normal = np.stack([e[:, 1], -e[:, 0]], axis=1)                 # outward for counter-clockwise order
    if np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]) < 0:
        normal = -normal                                            # clockwise polygon
    b = np.einsum("ij,ij->i", normal, v)
    scale = np.abs(v).max()
    use = b > 1e-9 * scale * np.linalg.norm(normal, axis=1)
    if not np.any(use):
        return 1.0
    g = (dense @ normal[use].T) / b[use]
    return float(max(1.0, g.max()))


def _wedge_pieces(start, end, rfun, step, breaks, corners=()):
    """Split the arc [start, end] at ``breaks`` and into spans ≤ π; polygon = origin + boundary samples."""
    cuts = sorted({start, end, *[b for b in breaks if start < b < end]})
    spans = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        n_half = max(1, math.ceil((b - a) / (math.pi - 1e-9)))
        edges = np.linspace(a, b, n_half + 1)
        spans.extend(zip(edges[:-1], edges[1:]))
    pieces, outers = [], []
    for a, b in spans:
        n = max(1, math.ceil((b - a) / step))
        phi = np.linspace(a, b, n + 1)
        extra = [p + k * TWO_PI for p in [*breaks, *corners] for k in (-1, 0, 1, 2) if a < p + k * TWO_PI < b]
        if extra:
            phi = np.unique(np.concatenate([phi, extra]))
        r = rfun(np.mod(phi, TWO_PI))
        pts = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=1)
        verts = np.vstack([[0.0, 0.0], pts])
        dense_phi = np.linspace(a, b, 16 * n + 1)
        dr = rfun(np.mod(dense_phi, TWO_PI))
        dense = np.stack([dr * np.cos(dense_phi), dr * np.sin(dense_phi)], axis=1)
        pieces.append(verts)
        outers.append(_outer_factor(verts, dense))
    return pieces, outers


def azimuth_shape(name, x, y, thrust, forbidden=(), notches=(), n_seg=128, skeg=()) -> ThrusterShape:
    """Disc of radius ``thrust`` (N) without the ``forbidden`` sectors ((start, end) rad), with loss ``notches``
    (linear in Cartesian coordinates, 3.11.4) and skeg-flushing tables ``skeg`` (factor linear in angle,
    3.11.5; see :func:`shipid.thrusters.dnv.skeg_breakpoints`)."""
    from shipid.thrusters.dnv import skeg_factor

    step = TWO_PI / n_seg
    forbidden = [(a % TWO_PI, a % TWO_PI + (b - a)) for a, b in forbidden]
    skeg = list(skeg)

    def rfun(phi):
        r = _notch_radius(phi, thrust, notches)
        if skeg:
            r = np.minimum(r, thrust * skeg_factor(phi, skeg))
        for a, b in forbidden:
            r = np.where(_in_arc(phi, a, b) & ~np.isclose(np.mod(phi - a, TWO_PI), 0.0) &
                         ~np.isclose(np.mod(phi - a, TWO_PI), b - a), 0.0, r)
        return r

    if forbidden:
        # allowed arcs are the gaps between forbidden sectors, walked clockwise
        fs = sorted(forbidden)
        arcs = []
        for k, (a, b) in enumerate(fs):
            na = fs[(k + 1) % len(fs)][0] + (TWO_PI if k + 1 == len(fs) else 0.0)
            if na - b > 1e-9:
                arcs.append((b, na))
    else:
        arcs = [(0.0, TWO_PI)]
    pieces, outers = [], []
    # reflex corners (split points): notch centres and the skeg tables' largest-loss directions
    centres = sorted([n.centre % TWO_PI for n in notches] + [t[2] % TWO_PI for t in skeg])
    corners = [(n.centre + sgn * n.half_width) % TWO_PI for n in notches for sgn in (-1.0, 1.0)]   # exact vertices
    corners += [a % TWO_PI for t in skeg for a in t[0][1:-1]]
    if not forbidden:
        if not centres:
            # a full disc is one convex polygon (no origin vertex)
            n = max(3, n_seg)
            phi = np.linspace(0.0, TWO_PI, n, endpoint=False)
            pieces.append(np.stack([thrust * np.cos(phi), thrust * np.sin(phi)], axis=1))
            outers.append(1.0 / math.cos(math.pi / n))
        else:
            # reflex corners are the notch centres: the disc is split there into wedges
            a = centres[0]
            p, o = _wedge_pieces(a, a + TWO_PI, rfun, step, [c + (TWO_PI if c <= a else 0.0) for c in centres[1:]], corners)
            pieces.extend(p)
            outers.extend(o)
    for a, b in (arcs if forbidden else []):
        breaks = [c + k * TWO_PI for c in centres for k in (-1, 0, 1, 2) if a < c + k * TWO_PI < b]
        p, o = _wedge_pieces(a, b, rfun, step, breaks, corners)
        pieces.extend(p)
        outers.extend(o)
    return ThrusterShape(name, "azimuth", x, y, thrust, thrust, pieces, outers, rfun)


def tunnel_shape(name, x, y, t_fwd, t_rev) -> ThrusterShape:
    """Segment along y: [−t_rev, +t_fwd] (N); forward = to starboard."""
    def rfun(phi):
        return np.where(np.isclose(phi, math.pi / 2), t_fwd, np.where(np.isclose(phi, 1.5 * math.pi), t_rev, 0.0))

    return ThrusterShape(name, "tunnel", x, y, t_fwd, t_rev, [np.array([[0.0, -t_rev], [0.0, t_fwd]])], [1.0], rfun)


def propeller_shape(name, x, y, t_fwd, t_rev, rudder_cy=None, rudder_cx=None, max_angle_deg=30.0, n_seg=128) -> ThrusterShape:
    """Segment along x, plus the rudder fan for forward thrust when ``rudder_cy`` is given (3.10)."""
    if rudder_cy is None:
        def rfun(phi):
            return np.where(np.isclose(phi, 0.0) | np.isclose(phi, TWO_PI), t_fwd, np.where(np.isclose(phi, math.pi), t_rev, 0.0))

        return ThrusterShape(name, "propeller", x, y, t_fwd, t_rev, [np.array([[-t_rev, 0.0], [t_fwd, 0.0]])], [1.0], rfun)
    alpha = np.linspace(-max_angle_deg, max_angle_deg, 801)
    fx, fy = t_fwd * (1.0 - rudder_cx * alpha ** 2), t_fwd * rudder_cy * alpha
    ang, rad = np.arctan2(fy, fx), np.hypot(fx, fy)

    def rfun(phi):
        signed = np.where(phi > math.pi, phi - TWO_PI, phi)
        inside = (signed >= ang[0] - 1e-12) & (signed <= ang[-1] + 1e-12)
        r = np.where(inside, np.interp(signed, ang, rad), 0.0)
        return np.where(np.isclose(phi, math.pi), t_rev, r)

    n = max(4, math.ceil((ang[-1] - ang[0]) / (TWO_PI / n_seg)))
    idx = np.linspace(0, len(alpha) - 1, n + 1).round().astype(int)
    fan = np.vstack([[0.0, 0.0], np.stack([fx[idx], fy[idx]], axis=1)])
    dense = np.stack([fx, fy], axis=1)
    pieces = [fan, np.array([[-t_rev, 0.0], [0.0, 0.0]])] if t_rev > 0 else [fan]
    outers = [_outer_factor(fan, dense), 1.0][: len(pieces)]
    return ThrusterShape(name, "propeller", x, y, t_fwd, t_rev, pieces, outers, rfun)

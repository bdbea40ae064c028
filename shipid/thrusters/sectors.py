"""Forbidden azimuth sectors for the time-domain thruster system: which sectors apply, and SX tests on them.

A sector is ``(start, end)`` in rad of thrust direction (clockwise from the bow, body frame, i.e. the angle
atan2(Fy, Fx)), ``end > start``, width < 2π.  Sectors come from two places:

- the layout file's own ``forbidden_deg`` (always in force);
- with ``interaction = "dnv"``, DNV-ST-0111 3.11.3: azimuth i may not flush a *working* non-tunnel
  thruster j within 15 D_i — a sector of half-angle atan(0.1 + D_i/s) about the direction from j to i
  (the same rule :func:`shipid.thrusters.cases.interactions` applies for the capability pipeline).
  Such a sector protects j, so it is only in force while j works.

The allocation uses the merged sectors of its case (:func:`allocation_arcs`, exactly the arcs of
``cases.interactions``); actuation and forces use :func:`owned_sectors`, whose DNV sectors switch off with
the thruster they protect (``alive``), so an allocation that knows of a failure may point at the dead unit.

All tests here avoid trigonometric functions on symbols: a direction v = (vx, vy) is compared with the
sector's edge directions by cross and dot products (a few instructions each).
"""
from __future__ import annotations

import math

import casadi as ca

from shipid.thrusters import dnv
from shipid.thrusters.cases import interactions
from shipid.thrusters.layout import ThrusterLayout

__all__ = ["owned_sectors", "allocation_arcs", "inside_arc", "nearest_edge", "crosses_arc", "inside_angle",
           "wrap_angle", "EDGE_TOL"]

TWO_PI = 2.0 * math.pi
EDGE_TOL = 1e-9      # rad: a direction on a sector's edge (as the allocation commands it) is outside


def owned_sectors(layout: ThrusterLayout) -> dict[str, list[tuple[float, float, int]]]:
    """Per azimuth name: [(start, end, owner)] with owner −1 for the file's sectors (always in force) or the
    index of the working thruster a DNV 3.11.3 sector protects."""
    out: dict[str, list[tuple[float, float, int]]] = {}
    for i in layout.thrusters:
        if i.kind != "azimuth":
            continue
        secs = [(a, b, -1) for a, b in i.forbidden]
        if layout.interaction == "dnv" and i.diameter:
            for k, j in enumerate(layout.thrusters):
                if j is i or j.kind == "tunnel":
                    continue
                dx, dy = i.x - j.x, i.y - j.y
                half = dnv.working_flush_half_angle(i.diameter, math.hypot(dx, dy))
                if half:
                    centre = math.atan2(dy, dx) % TWO_PI
                    secs.append((centre - half, centre + half, k))
        out[i.name] = secs
    return out


def allocation_arcs(layout: ThrusterLayout, failed=frozenset()) -> dict[str, list[tuple[float, float]]]:
    """Per working azimuth: the merged forbidden arcs the allocation of case ``failed`` must avoid."""
    return {name: list(arcs) for name, (arcs, _notches) in interactions(layout, failed).items()}


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def inside_arc(vx, vy, start: float, end: float):
    """SX 0/1: does the direction of (vx, vy) lie strictly inside the arc (start, end)?  0 for v = 0."""
    ax, ay = math.cos(start), math.sin(start)
    bx, by = math.cos(end), math.sin(end)
    if end - start <= math.pi:
        return ca.logic_and(_cross(ax, ay, vx, vy) > 0, _cross(vx, vy, bx, by) > 0)
    # a wide arc is the complement of a narrow one: outside iff within [end, start + 2π]
    return ca.logic_not(ca.logic_and(_cross(bx, by, vx, vy) >= 0, _cross(vx, vy, ax, ay) >= 0))


def nearest_edge(vx, vy, start: float, end: float):
    """SX (ex, ey): the unit edge direction of the arc nearer (in angle) to the direction of v."""
    ax, ay = math.cos(start), math.sin(start)
    bx, by = math.cos(end), math.sin(end)
    first = ax * vx + ay * vy >= bx * vx + by * vy
    return ca.if_else(first, ax, bx), ca.if_else(first, ay, by)


def wrap_angle(a):
    """Angle wrapped to [−π, π) (SX or float), without trigonometric calls."""
    return a - TWO_PI * ca.floor((a + math.pi) / TWO_PI)


def inside_angle(alpha, start: float, end: float, tol: float = EDGE_TOL):
    """SX 0/1: the direction ``alpha`` (rad) lies inside the arc (start, end) by more than ``tol``."""
    off = alpha - start
    off = off - TWO_PI * ca.floor(off / TWO_PI)
    return ca.logic_and(off > tol, off < end - start - tol)


def crosses_arc(alpha, delta, start: float, end: float, tol: float = EDGE_TOL):
    """SX 0/1: does turning from ``alpha`` by the signed angle ``delta`` (rad) enter the open arc
    (start, end) by more than ``tol``?  Starting inside it counts as crossing."""
    width = end - start
    # offset of the arc's near edge ahead of alpha, measured in the turning direction
    ahead = start - alpha
    ahead = ahead - TWO_PI * ca.floor(ahead / TWO_PI)           # [0, 2π): clockwise offset of 'start'
    behind = alpha - end
    behind = behind - TWO_PI * ca.floor(behind / TWO_PI)        # [0, 2π): anticlockwise offset of 'end'
    inside = ca.logic_and(ahead + width > TWO_PI + tol, ahead < TWO_PI - tol)   # alpha within (start, end)
    cw = ca.logic_and(delta > 0, ahead < delta - tol)
    acw = ca.logic_and(delta < 0, behind < -delta - tol)
    return ca.logic_or(inside, ca.logic_or(cw, acw))

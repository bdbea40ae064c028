"""Intact and failure cases of a layout: which thrusters work, with what thrust, and their interactions.

Interaction rules (``layout.interaction``):

- ``"dnv"`` (DNV-ST-0111 3.11): an azimuth i whose jet would hit a *working* non-tunnel thruster j
  within 15 D_i gets a forbidden sector of half-angle atan(0.1 + D_i/s) around the direction from j to
  i (3.11.3); if j is *dead*, a loss notch instead: half-width atan(0.6 D/s) (open) or atan(0.35 D/s)
  (ducted), within 8 D (open) / 4 D (ducted), factor β = 1 − 1/(0.02(s/D)² + 0.25 s/D + 1.2) at the
  centre, linear in Cartesian coordinates towards the edges (3.11.4).
- ``"lehn"``: the in-line fit t = 1 − 0.75^((s/D)^(2/3)) as a loss notch instead of a forbidden sector,
  edges where the steering correction t_φ reaches 0.99 (a conservative straight-line notch); dead
  neighbours as in ``"dnv"``.
- ``"none"``: no interaction.

With ``[[skeg]]`` entries in the layout (and interaction not ``"none"``), every non-tunnel thruster above
the base line within 15 D (open) / 8 D (ducted) of a skeg's aft end gets DNV 3.11.5's direction-dependent
flushing factor (Tables 3-7/3-8, linear in angle; the minimum over several skegs).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from shipid.thrusters import dnv
from shipid.thrusters.layout import ThrusterLayout
from shipid.thrusters.regions import Notch, azimuth_shape, propeller_shape, tunnel_shape

__all__ = ["Case", "failure_cases", "case_shapes", "thrust_pair", "skeg_tables"]


@dataclass(frozen=True)
class Case:
    """A named set of failed thrusters; ``kind`` is 'intact', 'single' or 'group'."""

    name: str
    failed: frozenset = field(default_factory=frozenset)
    kind: str = "intact"


def failure_cases(layout: ThrusterLayout, singles: bool = True, groups: bool = True) -> list[Case]:
    """Intact, then each single thruster, then each redundancy group (a group equal to a single is kept
    once, as the group: DNV's worst-case single failure is taken over groups)."""
    cases = [Case("intact")]
    group_sets = {g: frozenset(names) for g, names in layout.groups.items()}
    redundant = len(group_sets) > 1 and getattr(layout, "groups_given", True)
    single_groups = {next(iter(v)) for v in group_sets.values() if len(v) == 1} if (groups and redundant) else set()
    if singles:
        for t in layout.thrusters:
            if t.name not in single_groups:      # that failure is its group's failure, listed below
                cases.append(Case(f"fail {t.name}", frozenset([t.name]), "single"))
    if groups and redundant:
        for g, names in group_sets.items():
            cases.append(Case(f"fail group {g}", names, "group"))
    return cases


def thrust_pair(thruster, method: str) -> tuple[float, float]:
    """(forward, reverse) available thrust (N) before environment-dependent losses.

    ``cppp``: the rated thrust (``max_thrust``, else DNV T_nom) times the hull loss factor.
    ``dnv-l1``: T_nom of 3.9 (``max_thrust`` when no diameter/power is given) times β_misc = 0.9.
    """
    if method == "dnv-l1":
        fwd, rev = thruster.dnv_nominal() if thruster.power_kw is not None and thruster.diameter is not None else thruster.rated()
        f = dnv.BETA_MISC * thruster.hull_loss
    else:
        fwd, rev = thruster.rated()
        f = thruster.hull_loss
    return fwd * f, rev * f


def _merge_arcs(arcs):
    """Union of circular arcs (start, end) rad, end > start; returns disjoint arcs."""
    if not arcs:
        return []
    arcs = sorted((a % (2 * math.pi), a % (2 * math.pi) + (b - a)) for a, b in arcs)
    merged = [list(arcs[0])]
    for a, b in arcs[1:]:
        if a <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    # wrap-around overlap
    if len(merged) > 1 and merged[-1][1] >= merged[0][0] + 2 * math.pi:
        merged[0][0] = merged[-1][0] - 2 * math.pi
        merged[0][1] = max(merged[0][1], merged[-1][1] - 2 * math.pi)
        merged.pop()
        merged[0] = [merged[0][0] % (2 * math.pi), merged[0][0] % (2 * math.pi) + (merged[0][1] - merged[0][0])]
    return [tuple(m) for m in merged]


def _lehn_half_width(t: float) -> float:
    # t_φ = 0.99  <=>  φ³ = (130/t³)((1 − t)/0.01 − 1)
    phi3 = 130.0 / t ** 3 * max((1.0 - t) / 0.01 - 1.0, 0.0)
    return math.radians(min(phi3 ** (1.0 / 3.0), 89.0))


def interactions(layout: ThrusterLayout, failed=frozenset()):
    """Per azimuth name: (forbidden arcs, notches) from the interaction rules."""
    out = {}
    for i in layout.thrusters:
        if i.kind != "azimuth" or i.name in failed:
            continue
        arcs, notches = list(i.forbidden), []
        if layout.interaction != "none" and i.diameter:
            for j in layout.thrusters:
                if j is i or j.kind == "tunnel":
                    continue          # tunnels may be flushed freely (3.11.3, 3.11.4)
                dx, dy = i.x - j.x, i.y - j.y
                s = math.hypot(dx, dy)
                centre = math.atan2(dy, dx)           # thrust from j towards i sends i's jet onto j
                if j.name in failed:
                    dead = dnv.dead_flush(i.diameter, s, i.ducted)
                    if dead:
                        notches.append(Notch(centre, dead[0], dead[1]))
                elif layout.interaction == "dnv":
                    half = dnv.working_flush_half_angle(i.diameter, s)
                    if half:
                        arcs.append((centre - half, centre + half))
                elif layout.interaction == "lehn" and s < 15.0 * i.diameter:
                    t = dnv.lehn_inline(s, i.diameter)
                    notches.append(Notch(centre, _lehn_half_width(t), t))
        out[i.name] = (_merge_arcs(arcs), notches)
    return out


def skeg_tables(layout: ThrusterLayout, thruster) -> list:
    """DNV 3.11.5 skeg-flushing tables that apply to ``thruster`` (empty for tunnels, without a diameter,
    with ``interaction = "none"``, or below the base line: z ≥ T when both are known; T is the vessel's
    draught, ``layout.draught``, when the pipeline set it, else ``[hull]`` T)."""
    if not layout.skegs or layout.interaction == "none" or thruster.kind == "tunnel" or not thruster.diameter:
        return []
    # the vessel's draught when the pipeline knows it (layout.draught), else the thruster file's [hull] T
    draught = layout.draught if getattr(layout, "draught", None) is not None else layout.hull.get("T")
    if thruster.z is not None and draught is not None and thruster.z >= float(draught):
        return []
    tables = [dnv.skeg_breakpoints(thruster.x, thruster.y, thruster.diameter, thruster.ducted, xs, ys)
              for xs, ys in layout.skegs]
    return [t for t in tables if t is not None]


def case_shapes(layout: ThrusterLayout, case: Case, method: str = "cppp", n_seg: int = 128):
    """The working thrusters' attainable sets for ``case`` (list of ThrusterShape, in layout order)."""
    rules = interactions(layout, case.failed)
    shapes = []
    for t in layout.thrusters:
        if t.name in case.failed:
            continue
        fwd, rev = thrust_pair(t, method)
        skeg = skeg_tables(layout, t)
        if t.kind == "propeller" and skeg:           # shaft lines: the factor at 0° and 180° (ahead, astern)
            fwd = fwd * float(dnv.skeg_factor(0.0, skeg))
            rev = rev * float(dnv.skeg_factor(math.pi, skeg))
        if t.kind == "azimuth":
            arcs, notches = rules[t.name]
            shapes.append(azimuth_shape(t.name, t.x, t.y, fwd, arcs, notches, n_seg, skeg))
        elif t.kind == "tunnel":
            shapes.append(tunnel_shape(t.name, t.x, t.y, fwd, rev))
        else:
            if t.rudder:
                cy, cx = dnv.rudder_coefficients(t.rudder["area"], t.diameter, t.rudder["profile"], t.rudder["nozzle"])
                shapes.append(propeller_shape(t.name, t.x, t.y, fwd, rev, cy, cx, t.rudder["max_angle_deg"], n_seg))
            else:
                shapes.append(propeller_shape(t.name, t.x, t.y, fwd, rev))
    return shapes

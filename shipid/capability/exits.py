"""Limiting wind speeds from the batched path solver (:mod:`shipid.thrusters.path_limit`).

The thrusters must deliver −L: every path handed to the solver is the negated environmental load, in the
solver's units (forces per ``PieceTables.scale``, yaw per ``scale·length``).

- :func:`polynomial_limits`: loads c + s w + s² d in s = V² (CPPP with the wind-sea relation); exact
  derivatives, one solve for every heading and current of a thruster case.
- :func:`general_limits`: any load τ(V) with thrust factors β(V) (DNV Level 1's interpolated Table 2-1,
  ventilation; drift formulas that are not polynomial), derivatives by central differences.
- :func:`holds`: is each load held (the gauge of the load ≥ 1)?  Used for V = 0 (the current alone) and
  for the DP numbers at the Table 2-1 rows.

``max_wind_upper`` is the bracket of each limit: the solver's duality gap in V, and where a piece has
curved edges that are neither arcs nor straight (skeg tables, rudder fans), a second solve on the outer
sets.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shipid.thrusters.convex_pieces import piece_tables
from shipid.thrusters.path_limit import GAP, PolyPath, TablePath, solve_paths

__all__ = ["CaseLimits", "polynomial_limits", "general_limits", "holds", "gauge", "limiting_dof", "DOF_NAMES"]

DOF_NAMES = ("surge", "sway", "yaw")
_XBOX = 1.25         # the search stops at x = 1 (v_max); the barrier's box is a little wider
# CPPP limits are V = v_max √x: a duality gap g on x moves V by at most v_max g / (2√x), so V to _V_TOL
# m/s needs g = (2 _V_TOL / v_max) √x only, ~9× looser than GAP at 20 m/s with v_max = 60 m/s (the
# kernel's last barrier stage stops at the t that gives it).
# Half the 0.01 m/s the limits are quoted to; GAP still applies below ~1 m/s.
_V_TOL = 0.0025


@dataclass
class CaseLimits:
    """Limits of one thruster case: V (M,) m/s (−1: the load at V = 0 is not held), V_upper (M,),
    forces (M, T, 2) N at the limit, normal (M, 3) the binding direction, solver statistics."""

    v: np.ndarray
    v_upper: np.ndarray
    forces: np.ndarray
    normal: np.ndarray
    nodes: int
    levels: int


def _units(tab):
    return np.array([1.0, 1.0, 1.0 / tab.length]) / tab.scale


def gauge(tab, tau, beta=None, box=2.0) -> np.ndarray:
    """(M,) the largest x ≤ ``box`` with x·τ deliverable (the load ``tau`` (M, 3) N, N·m; thrust factors
    ``beta`` (M, T)): 1/x is the least peak utilisation u of any allocation of τ (DNV's u); ≤ 0 where no
    multiple of τ can be delivered at all; ``box`` for a zero load."""
    tau = np.atleast_2d(np.asarray(tau, float)) * _units(tab)
    m, t = len(tau), len(tab.n_pieces)
    beta = np.ones((m, t)) if beta is None else np.broadcast_to(np.asarray(beta, float), (m, t))
    out = np.full(m, float(box))
    size = np.abs(tau).max(axis=1)
    todo = np.flatnonzero(size > 0)
    if todo.size:
        # each load scaled to unit size: the gauge is then at most the number of thrusters (each delivers
        # at most one force unit), whatever the load, and the barrier works on x of order one
        unit = tau[todo] / size[todo, None]
        path = PolyPath(np.zeros_like(unit), unit, np.zeros_like(unit), beta[todo])
        sol = solve_paths(tab, path, todo.size, float(t + 1))
        x = np.nan_to_num(sol.x, nan=-1.0)
        # a multiple below the solver's duality gap is no multiple: not deliverable at any scale
        out[todo] = np.where(x > GAP, np.minimum(x / size[todo], box), np.minimum(x, 0.0))
    return out


def holds(tab, tau, beta=None) -> np.ndarray:
    """(M,) bool: is the load ``tau`` (M, 3) in N, N·m deliverable with thrust factors ``beta`` (M, T)?"""
    tau = np.atleast_2d(np.asarray(tau, float)) * _units(tab)
    m, t = len(tau), len(tab.n_pieces)
    beta = np.ones((m, t)) if beta is None else np.broadcast_to(np.asarray(beta, float), (m, t))
    out = np.ones(m, bool)                         # no load (no current): held
    todo = np.flatnonzero(np.abs(tau).max(axis=1) > 0)
    if todo.size:
        path = PolyPath(np.zeros_like(tau[todo]), tau[todo], np.zeros_like(tau[todo]), beta[todo])
        sol = solve_paths(tab, path, todo.size, 2.0, target=1.0 - 1e-7)      # a yes/no: no exact x needed
        out[todo] = np.nan_to_num(sol.x, nan=-1.0) >= 1.0 - 1e-7
    return out


def _bracket(v, v_max):
    """V error (m/s) of the solver's duality gap on x = (V / v_max)²: the gap is max(GAP, (2 _V_TOL / v_max) √x),
    so the true limit is at most v_max √(x + gap) (not the linearised v_max gap / (2√x), which has no bound
    as V → 0)."""
    x = (np.maximum(v, 0.0) / v_max) ** 2
    gap = np.maximum(GAP, 2.0 * _V_TOL / v_max * np.sqrt(x))
    return np.where(v >= 0, v_max * np.sqrt(x + gap) - np.maximum(v, 0.0), 0.0)


def polynomial_limits(shapes, c, w, d, v_max, length=None) -> tuple:
    """Limits on the paths L = c + s w + s² d (each (M, 3), N, N·m; s = V²).  Returns (tables, CaseLimits)."""
    tab = piece_tables(shapes, length)
    u = _units(tab)
    s0 = v_max ** 2
    cc, ww, dd = -np.asarray(c) * u, -np.asarray(w) * u * s0, -np.asarray(d) * u * s0 * s0
    m, t = len(cc), len(shapes)
    path = PolyPath(cc, ww, dd, np.ones((m, t)))

    start = holds(tab, -np.asarray(c))
    sol = solve_paths(tab, path, m, _XBOX, gap_root=2.0 * _V_TOL / v_max)
    x = np.clip(np.nan_to_num(sol.x, nan=0.0), 0.0, 1.0)
    v = np.where(start, np.sqrt(x) * v_max, -1.0)
    v_up = v + _bracket(v, v_max)
    if tab.any_soft:
        sol_o = solve_paths(tab, path, m, _XBOX, outer=True, gap_root=2.0 * _V_TOL / v_max)
        xo = np.clip(np.nan_to_num(sol_o.x, nan=0.0), 0.0, 1.0)
        v_up = np.maximum(v_up, np.where(start, np.sqrt(xo) * v_max, -1.0) + _bracket(np.sqrt(xo) * v_max, v_max))
    return tab, CaseLimits(v, np.minimum(v_up, v_max), sol.forces, sol.normal, sol.nodes, sol.levels)


def general_limits(shapes, demand, theta, v_max, length=None, dv=0.1) -> tuple:
    """Limits on τ(V) = ``demand(V, θ) -> (load the thrusters must deliver (M, 3), β (M, T) or None)``.

    The path is tabulated every ``dv`` m/s up to 1.25 v_max (one vectorised call of ``demand``) and taken
    linear in between: the error in V is of order dv²/(4V) relative, far below the tolerance.
    Returns (tables, CaseLimits); V = −1 where not even V = 0 is held.
    """
    tab = piece_tables(shapes, length)
    u = _units(tab)
    theta = np.asarray(theta, float)
    m, t = len(theta), len(shapes)
    top = _XBOX
    nodes = int(np.ceil(top * v_max / dv)) + 1
    speeds = np.linspace(0.0, top * v_max, nodes)
    vv = np.broadcast_to(speeds[None, :], (m, nodes)).ravel()
    tt = np.broadcast_to(theta[:, None], (m, nodes)).ravel()
    tau, beta = demand(vv, tt)
    tau = (np.asarray(tau, float) * u).reshape(m, nodes, 3)
    beta = np.ones((m, 1, t)) if beta is None else np.asarray(beta, float).reshape(m, nodes, t)
    path = TablePath(tau, beta, top)
    start = holds(tab, tau[:, 0] / u, beta[:, 0])
    sol = solve_paths(tab, path, m, _XBOX)
    x = np.clip(np.nan_to_num(sol.x, nan=0.0), 0.0, 1.0)
    x = _confirm_above(tab, path, np.where(start, x, 0.0), v_max)
    v = np.where(start, x * v_max, -1.0)
    v_up = v + np.where(v > 0, GAP * v_max, 0.0)
    if tab.any_soft:
        sol_o = solve_paths(tab, path, m, _XBOX, outer=True)
        xo = np.clip(np.nan_to_num(sol_o.x, nan=0.0), 0.0, 1.0)
        v_up = np.maximum(v_up, np.where(start, xo * v_max, -1.0))
    return tab, CaseLimits(v, np.minimum(v_up, v_max), sol.forces, sol.normal, sol.nodes, sol.levels)


def _held_at(tab, path, rows, x):
    tau, _, beta, _ = path(rows, x)
    return holds(tab, tau / _units(tab), beta)


def _confirm_above(tab, path, x, v_max, probe=(0.02, 0.5, 1.5), step=0.5, bisect=12):
    """A path that is not polynomial (Table 2-1's kinks, ventilation) makes the barrier problem non-convex
    in x, and its maximum can stop short of the limit.  Each limit is probed just above (``probe``, m/s)
    with the gauge; where a probe still holds, the limit is searched again: a scan upwards in ``step``
    m/s to the first point not held, then bisection to step/2^bisect."""
    m = len(x)
    rows = np.repeat(np.arange(m), len(probe))
    xp = np.minimum((np.repeat(x * v_max, len(probe)) + np.tile(probe, m)) / v_max, 1.0)
    held = _held_at(tab, path, rows, xp).reshape(m, len(probe)) & (xp.reshape(m, len(probe)) < 1.0)
    bad = np.flatnonzero(held.any(axis=1) & (x < 1.0))
    if bad.size == 0:
        return x
    x = x.copy()
    lo = x[bad].copy()
    hi = np.full(bad.size, np.nan)
    cur = lo.copy()
    for _ in range(int(np.ceil(v_max / step)) + 1):
        todo = np.flatnonzero(np.isnan(hi))
        if todo.size == 0:
            break
        nxt = np.minimum(cur[todo] + step / v_max, 1.0)
        ok = _held_at(tab, path, bad[todo], nxt)
        lo[todo[ok]] = nxt[ok]
        hi[todo[~ok]] = nxt[~ok]
        cur[todo] = nxt
        top = todo[ok & (nxt >= 1.0)]
        lo[top], hi[top] = 1.0, 1.0
    for _ in range(bisect):
        mid = 0.5 * (lo + hi)
        ok = _held_at(tab, path, bad, mid)
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    x[bad] = lo
    return x


def limiting_dof(normal, length) -> np.ndarray:
    """Name of the dominant component of the binding normal (M, 3), yaw in force-equivalent units."""
    n = np.abs(np.asarray(normal) * np.array([1.0, 1.0, length]))
    return np.array(DOF_NAMES)[np.argmax(n, axis=1)]

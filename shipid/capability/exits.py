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
from shipid.thrusters.path_limit import GAP, solve_paths

__all__ = ["CaseLimits", "polynomial_limits", "general_limits", "holds", "limiting_dof", "DOF_NAMES"]

DOF_NAMES = ("surge", "sway", "yaw")
_XBOX = 1.25         # the search stops at x = 1 (v_max); the barrier's box is a little wider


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


def holds(tab, tau, beta=None) -> np.ndarray:
    """(M,) bool: is the load ``tau`` (M, 3) in N, N·m deliverable with thrust factors ``beta`` (M, T)?"""
    tau = np.atleast_2d(np.asarray(tau, float)) * _units(tab)
    m, t = len(tau), len(tab.n_pieces)
    beta = np.ones((m, t)) if beta is None else np.broadcast_to(np.asarray(beta, float), (m, t))
    zero = np.zeros((m, t))

    def path(rows, x):
        return x[:, None] * tau[rows], tau[rows], beta[rows], zero[rows]

    sol = solve_paths(tab, path, m, 2.0)
    return np.nan_to_num(sol.x, nan=-1.0) >= 1.0 - 1e-7


def _bracket(v, v_max):
    """V error of the barrier's duality gap: ds = GAP·v_max² with s = V²."""
    return np.where(v > 0, np.minimum(GAP * v_max ** 2 / (2.0 * np.maximum(v, 1e-9)), v_max), 0.0)


def polynomial_limits(shapes, c, w, d, v_max, length=None) -> tuple:
    """Limits on the paths L = c + s w + s² d (each (M, 3), N, N·m; s = V²).  Returns (tables, CaseLimits)."""
    tab = piece_tables(shapes, length)
    u = _units(tab)
    s0 = v_max ** 2
    cc, ww, dd = -np.asarray(c) * u, -np.asarray(w) * u * s0, -np.asarray(d) * u * s0 * s0
    m, t = len(cc), len(shapes)
    ones, zero = np.ones((m, t)), np.zeros((m, t))

    def path(rows, x):
        xx = x[:, None]
        return cc[rows] + xx * ww[rows] + xx * xx * dd[rows], ww[rows] + 2.0 * xx * dd[rows], ones[rows], zero[rows]

    start = holds(tab, -np.asarray(c))
    sol = solve_paths(tab, path, m, _XBOX)
    x = np.clip(np.nan_to_num(sol.x, nan=0.0), 0.0, 1.0)
    v = np.where(start, np.sqrt(x) * v_max, -1.0)
    v_up = v + _bracket(v, v_max)
    if tab.any_soft:
        sol_o = solve_paths(tab, path, m, _XBOX, outer=True)
        xo = np.clip(np.nan_to_num(sol_o.x, nan=0.0), 0.0, 1.0)
        v_up = np.maximum(v_up, np.where(start, np.sqrt(xo) * v_max, -1.0))
    return tab, CaseLimits(v, np.minimum(v_up, v_max), sol.forces, sol.normal, sol.nodes, sol.levels)


def general_limits(shapes, demand, theta, v_max, length=None, dv=1e-4) -> tuple:
    """Limits on τ(V) = ``demand(V, θ) -> (load the thrusters must deliver (M, 3), β (M, T) or None)``.

    Returns (tables, CaseLimits); V = −1 where not even V = 0 is held.
    """
    tab = piece_tables(shapes, length)
    u = _units(tab)
    theta = np.asarray(theta, float)
    m, t = len(theta), len(shapes)
    ones = np.ones((m, t))

    def ev(rows, v):
        tau, beta = demand(v, theta[rows])
        return np.asarray(tau) * u, (ones[rows] if beta is None else np.asarray(beta, float))

    def path(rows, x):
        v = x * v_max
        h = dv * np.where(v > dv, 1.0, 0.5)
        t1, b1 = ev(rows, v + h)
        t0, b0 = ev(rows, np.maximum(v - h, 0.0))
        tau, beta = ev(rows, v)
        span = ((v + h) - np.maximum(v - h, 0.0))[:, None] / v_max
        return tau, (t1 - t0) / span, beta, (b1 - b0) / span

    tau0, beta0 = demand(np.zeros(m), theta)
    start = holds(tab, tau0, beta0)
    sol = solve_paths(tab, path, m, _XBOX)
    x = np.clip(np.nan_to_num(sol.x, nan=0.0), 0.0, 1.0)
    v = np.where(start, x * v_max, -1.0)
    v_up = v + np.where(v > 0, GAP * v_max, 0.0)
    if tab.any_soft:
        sol_o = solve_paths(tab, path, m, _XBOX, outer=True)
        xo = np.clip(np.nan_to_num(sol_o.x, nan=0.0), 0.0, 1.0)
        v_up = np.maximum(v_up, np.where(start, xo * v_max, -1.0))
    return tab, CaseLimits(v, np.minimum(v_up, v_max), sol.forces, sol.normal, sol.nodes, sol.levels)


def limiting_dof(normal, length) -> np.ndarray:
    """Name of the dominant component of the binding normal (M, 3), yaw in force-equivalent units."""
    n = np.abs(np.asarray(normal) * np.array([1.0, 1.0, length]))
    return np.array(DOF_NAMES)[np.argmax(n, axis=1)]

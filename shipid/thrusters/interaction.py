"""Thrust-degradation factors of the time-domain thruster system, as casadi SX expressions.

Thruster–thruster (Serraris 2009 §"Thruster – Thruster interaction"; the fit used here is Lehn (1980) as
adopted in the ABS DP guide, transcribed in shared/reference/dp-capability-and-simulation.md §5):

    t = 1 − 0.75^((x/D)^(2/3))                      in line, x the spacing, D the upstream diameter
    t_φ = t + (1 − t)·φ³/(130/t³ + φ³)              φ (deg) between the upstream jet and the line to
                                                    the downstream unit

(The formula gives t = 0.569 at x/D = 5 and 0.737 at x/D = 10; the values 0.47 and 0.70 quoted beside
it in the research notes do not follow from it.)  The jet leaves opposite the upstream unit's thrust.
Where it applies (documented choices):

- pairs of non-tunnel units with a diameter (a tunnel's jet leaves at the hull side, and a tunnel is
  flushed freely, as in DNV-ST-0111 3.11), spacing x < ``jet_range``·D (default 20 D, t ≈ 0.88 there;
  Nienhuis' data reach x/D = 14, Serraris extrapolates beyond it);
- only downstream, φ < 90° (at 90° t_φ > 0.99 already for x/D ≥ 1);
- Lehn's fit is for equally loaded units: the loss (1 − t_φ) is scaled by the ratio of jet to own
  inflow speed, √(|T_up|/|T_down|), capped at 1, so an idle upstream unit flushes nothing.  Several
  upstream jets multiply.

Thruster–hull: a factor per thruster, flat or a periodic table over the thrust direction (linear in
angle between the points), e.g. from model tests (Serraris eqs. 17–18).
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from shipid.thrusters.dnv import lehn_inline      # t = 1 − 0.75^((x/D)^(2/3)), shared with the capability rules

__all__ = ["lehn_inline", "lehn_steered_sx", "jet_pairs", "jet_factor_sx", "HullTable", "periodic_interp_sx"]

TWO_PI = 2.0 * math.pi


def lehn_steered_sx(t: float, phi_deg):
    """t_φ = t + (1 − t)·φ³/(130/t³ + φ³) for φ (deg, SX or float ≥ 0)."""
    phi3 = phi_deg * phi_deg * phi_deg
    return t + (1.0 - t) * phi3 / (130.0 / t ** 3 + phi3)


def jet_pairs(thrusters, jet_range: float = 20.0):
    """[(i_up, j_down, t_inline, lx, ly)] for the unit pairs the jet rule covers; (lx, ly) the unit vector
    from the upstream to the downstream unit (body frame)."""
    out = []
    for i, up in enumerate(thrusters):
        if up.kind == "tunnel" or not up.diameter:
            continue
        for j, down in enumerate(thrusters):
            if j == i or down.kind == "tunnel" or not down.diameter:
                continue
            dx, dy = down.x - up.x, down.y - up.y
            s = math.hypot(dx, dy)
            if s <= 0.0 or s >= jet_range * up.diameter:
                continue
            out.append((i, j, lehn_inline(s, up.diameter), dx / s, dy / s))
    return out


def jet_factor_sx(pairs, n: int, cos_a, sin_a, thrust, tiny: float = 1.0):
    """Per unit the product of the Lehn factors of the jets that reach it (list of n SX).

    ``cos_a``, ``sin_a``: thrust direction of each unit; ``thrust``: each unit's (bollard) thrust, N,
    for the loading ratio."""
    factors = [1.0] * n
    for i, j, t, lx, ly in pairs:
        jx, jy = -cos_a[i], -sin_a[i]                         # the jet leaves opposite the thrust
        along = jx * lx + jy * ly
        across = ca.fabs(jx * ly - jy * lx)
        phi_deg = ca.atan2(across, along) * (180.0 / math.pi)
        loss = 1.0 - lehn_steered_sx(t, phi_deg)
        ratio = ca.sqrt(ca.fabs(thrust[i]) / ca.fmax(ca.fabs(thrust[j]), tiny))
        loss = loss * ca.fmin(1.0, ratio)
        factors[j] = factors[j] * ca.if_else(along > 0.0, 1.0 - loss, 1.0)
    return factors


def periodic_interp_sx(angle, angles: np.ndarray, values: np.ndarray):
    """Linear interpolation of a 2π-periodic table at ``angle`` (rad, SX): ``angles`` ascending in
    [0, 2π), ``values`` the factors there."""
    a = angle - TWO_PI * ca.floor(angle / TWO_PI)              # [0, 2π)
    xs = np.concatenate([[angles[-1] - TWO_PI], angles, [angles[0] + TWO_PI]])
    ys = np.concatenate([[values[-1]], values, [values[0]]])
    out = 0.0
    for k in range(len(xs) - 1):
        x0, x1, y0, y1 = xs[k], xs[k + 1], ys[k], ys[k + 1]
        if x1 <= 0.0 or x0 >= TWO_PI:
            continue
        seg = y0 + (y1 - y0) * (a - x0) / (x1 - x0)
        out = out + ca.if_else(ca.logic_and(a >= x0, a < x1), seg, 0.0)
    return out


class HullTable:
    """A thruster–hull factor against thrust direction: ``angles_deg`` (any order, within one turn) and
    ``factors`` in (0, 1]; linear in angle between the points, periodic."""

    def __init__(self, angles_deg, factors):
        ang = np.mod(np.radians(np.asarray(angles_deg, float)), TWO_PI)
        fac = np.asarray(factors, float)
        if ang.ndim != 1 or ang.shape != fac.shape or len(ang) < 2:
            raise ValueError("a hull-loss table needs matching 1-D angles_deg and factors (at least 2 points)")
        if np.any(~np.isfinite(fac)) or np.any(fac <= 0) or np.any(fac > 1):
            raise ValueError("hull-loss factors must be in (0, 1]")
        order = np.argsort(ang)
        self.angles, self.factors = ang[order], fac[order]
        if np.any(np.diff(self.angles) <= 0):
            raise ValueError("hull-loss table angles must be distinct (modulo 360°)")

    def __call__(self, angle):
        """Factor at thrust direction ``angle`` (rad): SX in, SX out; numbers in, numpy out."""
        if isinstance(angle, (ca.SX, ca.MX)):
            return periodic_interp_sx(angle, self.angles, self.factors)
        a = np.mod(np.asarray(angle, float), TWO_PI)
        return np.interp(a, self.angles, self.factors, period=TWO_PI)

"""DNV-ST-0111 Level 1 thrust (3.9), rudder (3.10) and interaction (3.11) formulas, and the Lehn fit.

All functions are plain formulas: SI in (N, m, kW where DNV states kW), factors out.  Sources: the
DNV-ST-0111 transcription summarised in ``shared/reference/dp-capability-and-simulation.md`` §1.1 and §5.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.special import ndtr

__all__ = [
    "ETA1", "ETA2_TUNNEL", "ETA2_REVERSE", "ETA_M", "BETA_MISC",
    "nominal_thrust", "ventilation_factor", "rudder_coefficients",
    "working_flush_half_angle", "dead_flush", "lehn_inline", "lehn_steered", "skeg_breakpoints", "skeg_factor",
]

# Table 3-1: η1 by actuator ("open azimuth, pod or shaft line" 800, cycloidal 900, tunnel 900,
# contra-rotating 950, ducted 1200); "azimuth" and "contra" are kept as aliases of earlier versions
ETA1 = {"open": 800.0, "pod": 800.0, "shaft": 800.0, "cycloidal": 900.0, "tunnel": 900.0, "contra_rotating": 950.0,
        "ducted": 1200.0, "azimuth": 800.0, "contra": 950.0}
# Table 3-2: η2 for tunnels, by inlet
ETA2_TUNNEL = {"broken": 1.0, "rounded": 1.07, "other": 0.93}
# Table 3-3: η2 for reverse thrust of other actuators (forward is 1.0)
ETA2_REVERSE = {("fpp", False): 0.9, ("fpp", True): 0.7, ("cpp", False): 0.65, ("cpp", True): 0.5}
# Table 3-4: η_M by drive
ETA_M = {"cycloidal": 0.91, "pm_cycloidal": 0.97, "tunnel": 0.93, "azimuth": 0.93, "rim": 0.995, "shaft": 0.97, "pod": 0.98}
BETA_MISC = 0.9  # 3.9: flat 10 % loss

# 3.9.4 ventilation constants k1..k5
_K1, _K2, _K3, _K4, _K5 = 2.0, 1.5, 15.2, 0.85, 0.38


def nominal_thrust(diameter: float, power_kw: float, eta1: float, eta2: float, eta_m: float) -> float:
    """T_nom [N] = η1·η2·(D[m]·P[kW])^(2/3), with P = P_B·η_M (P_B the brake power available in DP)."""
    return eta1 * eta2 * (diameter * power_kw * eta_m) ** (2.0 / 3.0)


def ventilation_factor(t_nom, diameter, submergence, x, lpp, hs, tz, direction) -> np.ndarray:
    """β_vent = Φ(k1·2ξ/D − k2·σ) of 3.9.4 (new in the 2021 edition).

    t_nom (N), diameter D (m), submergence ξ of the actuator centre (m), x (m, body frame), Lpp (m),
    Hs (m), Tz (s), direction (rad, folded or not: only |dir| on [0, π] is used).
    """
    d = np.abs(np.mod(np.asarray(direction, float) + np.pi, 2 * np.pi) - np.pi)   # |dir| in [0, π]
    b = np.where(d <= np.pi / 2, 1.0 + _K5 * d / np.pi, (1.0 + _K5) - _K5 * d / np.pi)
    c = 1.0 if x >= 0 else 1.0 + 0.4 * x / lpp
    a = _K4 * b * c
    tz = np.asarray(tz, float)
    with np.errstate(divide="ignore"):
        t0 = np.where(tz > 0, 0.64 * math.sqrt(lpp) / np.where(tz > 0, tz, 1.0), 0.0)
    plf = math.sqrt(t_nom / diameter ** 3) / _K3
    sigma = 0.25 * (a * np.asarray(hs, float) * np.minimum(t0, 1.0) + max(plf - 1.0, 0.0))
    return ndtr(_K1 * 2.0 * submergence / diameter - _K2 * sigma)


RUDDER_K1 = {"naca": 1.1, "hollow": 1.35, "flat": 1.1, "fishtail": 1.4, "flap": 1.65, "nozzle": 1.9, "mixed": 1.21}


def rudder_coefficients(area: float, diameter: float, profile: str = "naca", behind_nozzle: bool = False):
    """(C_Y, C_X) of 3.10: F_surge = T(1 − C_X α²), F_sway = T·C_Y·α, α in degrees (≤ 30)."""
    cy = 0.0126 * RUDDER_K1[profile] * (1.15 if behind_nozzle else 1.0) * area / diameter ** 2
    return cy, 0.02 * cy


def working_flush_half_angle(diameter: float, distance: float) -> float | None:
    """3.11.3: half-angle (rad) of the forbidden sector of a thruster flushing a working one, or None.

    The rule applies only when the distance s < 15 D (D the flushing thruster's diameter).
    """
    if distance >= 15.0 * diameter:
        return None
    return math.atan(0.1 + diameter / distance)


def dead_flush(diameter: float, distance: float, ducted: bool):
    """3.11.4: (half-width rad, factor at the centre) of the loss sector when flushing a dead thruster, or None."""
    if distance >= (4.0 if ducted else 8.0) * diameter:
        return None
    half = math.atan((0.35 if ducted else 0.6) * diameter / distance)
    r = distance / diameter
    beta = 1.0 - 1.0 / (0.02 * r * r + 0.25 * r + 1.2)
    return half, beta


def lehn_inline(distance: float, diameter: float) -> float:
    """Thrust ratio of the downstream unit in line with a jet: t = 1 − 0.75^((x/D)^(2/3)) (Lehn 1980, ABS)."""
    return 1.0 - 0.75 ** ((distance / diameter) ** (2.0 / 3.0))


def lehn_steered(t: float, phi_deg) -> np.ndarray:
    """ABS correction for a steering angle φ (deg) off the line: t_φ = t + (1 − t)·φ³/(130/t³ + φ³)."""
    phi3 = np.abs(np.asarray(phi_deg, float)) ** 3
    return t + (1.0 - t) * phi3 / (130.0 / t ** 3 + phi3)


def skeg_breakpoints(x_t, y_t, diameter, ducted, x_s, y_s):
    """3.11.5 skeg/gondola flushing, Tables 3-7 (port) / 3-8 (starboard), in the BODY frame.

    Thruster at (x_t, y_t), aft-most point of the skeg at (x_s, y_s), body frame (y to starboard).
    Returns (angles, factors, bottom): the piecewise-linear factor against the thrust direction φ (rad,
    clockwise from the bow, 0..2π, linear in angle between the points) and the direction of the largest
    loss, or None when the rule does not apply: out of range (the shortest distance s to the vertical
    plane going forward from the skeg's aft end ≥ 15 D open, 8 D ducted) or directly behind the skeg.
    The formulas are written in DNV's frame (y to port, angles counter-clockwise) and mirrored here.
    Secondary source: the transcription in shared/reference §1.1 (interpretation of s, "port" relative to
    the skeg, "directly behind" = same y, as in that transcription).
    """
    yt, ys = -y_t, -y_s                                   # DNV frame: y to port
    if abs(yt - ys) < 1e-9:
        return None                                       # directly behind (or ahead of) the skeg
    s = math.hypot(x_s - x_t, ys - yt) if x_s > x_t else abs(ys - yt)
    if s >= (8.0 if ducted else 15.0) * diameter:
        return None
    a_jet = math.atan(0.6 * diameter / s)
    # Table 3-7 for a thruster to port of the skeg; starboard (Table 3-8) is its mirror θ -> 2π − θ
    dy = ys - yt if yt > ys else -(ys - yt)
    a_flush = math.pi / 2 - math.atan((x_s - x_t) / dy)
    a_max = min(max(a_flush + a_jet, math.pi / 2), math.pi)
    a0, a1 = max(a_flush - a_jet, 0.0), min(a_max + 4.0 * a_jet, math.pi)
    ang = np.array([0.0, a0, a_max, a1, 2 * math.pi])
    fac = np.array([1.0, 1.0, 2.0 * a_max / math.pi - 1.0, 1.0, 1.0])
    port = yt > ys
    # DNV angle α (counter-clockwise, y to port) is the body direction φ = 2π − α.  The port table in α
    # becomes, in φ, the mirror; a starboard thruster's table is the mirror of the port one in α, i.e. the
    # port table itself in φ.
    if port:
        ang = (2 * math.pi - ang)[::-1]
        fac = fac[::-1]
        bottom = 2 * math.pi - a_max
    else:
        bottom = a_max
    return ang, fac, bottom


def skeg_factor(phi, tables) -> np.ndarray:
    """β_flush,skeg at thrust directions ``phi`` (rad, body frame): the minimum over the skeg tables."""
    phi = np.mod(np.asarray(phi, float), 2 * math.pi)
    out = np.ones_like(phi)
    for ang, fac, _ in tables:
        out = np.minimum(out, np.interp(phi, ang, fac))
    return out

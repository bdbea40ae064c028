"""DNV-ST-0111 Level 1: Table 2-1 environments, ventilation losses, DP capability numbers, notation.

The DP capability number at a heading is the last Beaufort number whose Table 2-1 environment
(wind, Hs, Tp, current; collinear) the thrusters balance with the 1.25 dynamic factor, every lower
number balancing too (2.2.2).  The notation is DP capability-L1(A, B, C, D) (2.5.1): A = the lowest
intact number within ±30° of the bow (edges included), B = the lowest intact number over 360°, C and D
the same for the worst-case single failure (the lowest number per heading over the redundancy groups);
C and D are NA for a vessel without redundancy groups.
"""
from __future__ import annotations

import math

import numpy as np

from shipid.environment.constants import DNV_DYNAMIC_FACTOR
from shipid.environment.waves import DnvWaveDrift
from shipid.thrusters import dnv as dnvf
from shipid.thrusters.cases import thrust_pair

__all__ = ["TABLE_2_1", "TABLE_WIND_MAX", "DYNAMIC_FACTOR", "table_environment", "notation", "format_notation", "ventilation_beta"]

# BF / DP number: wind (m/s, upper limit of the BF range, 10 m), Hs (m), Tp (s), current (m/s)
TABLE_2_1 = np.array([
    [0, 0.0, 0.0, 0.0, 0.0],
    [1, 1.5, 0.1, 3.5, 0.25],
    [2, 3.4, 0.4, 4.5, 0.50],
    [3, 5.4, 0.8, 5.5, 0.75],
    [4, 7.9, 1.3, 6.5, 0.75],
    [5, 10.7, 2.1, 7.5, 0.75],
    [6, 13.8, 3.1, 8.5, 0.75],
    [7, 17.1, 4.2, 9.0, 0.75],
    [8, 20.7, 5.7, 10.0, 0.75],
    [9, 24.4, 7.4, 10.5, 0.75],
    [10, 28.4, 9.5, 11.5, 0.75],
    [11, 32.6, 12.1, 12.0, 0.75],
])
DYNAMIC_FACTOR = DNV_DYNAMIC_FACTOR
TABLE_WIND_MAX = float(TABLE_2_1[-1, 1])   # m/s: the last row; limits are not searched beyond it


def table_environment(speed):
    """(Hs, Tp, current) for wind speed(s) ``speed``, interpolated linearly in Table 2-1 (for the
    limiting-wind plot; the DP numbers use the table rows themselves)."""
    v = np.asarray(speed, float)
    t = TABLE_2_1
    tp = np.interp(v, t[1:, 1], t[1:, 3])            # Tp is NA at BF 0: hold the BF 1 value below 1.5 m/s
    return np.interp(v, t[:, 1], t[:, 2]), tp, np.interp(v, t[:, 1], t[:, 4])


_VENT: dict = {}     # sea-state path -> {thruster: β column}: the last few paths' factors, shared by the cases
_VENT_PATHS = 4      # a case asks for two paths (the tabulated limit path and the Table 2-1 rows): keep both


def ventilation_beta(layout, names, lpp, hs, tp, direction):
    """β_vent per working thruster (M, T) for sea states (M,); 1 where depth or diameter is unknown.

    A thruster's factor depends on its own data and the sea state only, not on which others work: the
    factors of the last few paths asked for are kept, so the thruster cases of a study compute them once."""
    hs = np.atleast_1d(np.asarray(hs, float))
    tz = np.atleast_1d(np.asarray(tp, float)) / 1.4049
    direction = np.broadcast_to(np.asarray(direction, float), hs.shape)
    key = (float(lpp), hs.tobytes(), tz.tobytes(), np.ascontiguousarray(direction).tobytes())
    if key not in _VENT:
        while len(_VENT) >= _VENT_PATHS:
            del _VENT[next(iter(_VENT))]                  # the oldest path
        _VENT[key] = {}
    known = _VENT[key]
    out = np.ones((hs.size, len(names)))
    by_name = {t.name: t for t in layout.thrusters}
    for k, name in enumerate(names):
        t = by_name[name]
        if t.z is None or t.diameter is None or t.z <= 0:
            continue
        fwd, _ = thrust_pair(t, "dnv-l1")
        tkey = (name, fwd, t.diameter, t.z, t.x)          # the thruster's own inputs: an edited file misses
        if tkey not in known:
            known[tkey] = dnvf.ventilation_factor(fwd / dnvf.BETA_MISC, t.diameter, t.z, t.x, lpp, hs, tz, direction)
        out[:, k] = known[tkey]
    return out


def notation(intact, wcsf, theta_deg):
    """(A, B, C, D) from per-heading DP numbers; ``wcsf`` None (non-redundant) gives C = D = None."""
    theta_deg = np.mod(np.asarray(theta_deg, float), 360.0)
    bow = (theta_deg <= 30.0 + 1e-9) | (theta_deg >= 330.0 - 1e-9)
    a = int(np.min(np.asarray(intact)[bow])) if bow.any() else None
    b = int(np.min(intact))
    if wcsf is None:
        return a, b, None, None
    wcsf = np.asarray(wcsf)
    return a, b, int(np.min(wcsf[bow])) if bow.any() else None, int(np.min(wcsf))


def format_notation(abcd) -> str:
    return "DP capability-L1(" + ", ".join("NA" if v is None else str(v) for v in abcd) + ")"

"""Metrics of the standard manoeuvres from their time series, per IMO MSC.137(76) 4.2.

Plain numpy on arrays (t in s, positions in m in the earth frame, angles in rad), so the compiled
simulations, the numpy reference loop (:func:`shipid.simulate.manoeuvres.zigzag_of`) and measured
free-running trials all share one definition.  Crossing times are interpolated linearly between
samples and heading peaks refined with a parabola through the three samples around them, so the
numbers do not move with the step size.

Definitions (the midship point is the body origin of the vessel file; the original course is the
heading at the first sample, the rudder order at t = 0):

- advance: distance along the original course at 90° heading change; transfer: distance
  perpendicular to it at 90°; tactical diameter: perpendicular distance at 180°.
- steady turning diameter: the diameter of the circle fitted (least squares) to the track over the
  last 360° of heading change (at least the part after 180°, and at least 90° of arc).
- steady speed ratio: mean speed over ground on that part over the approach speed.
- zigzag overshoot k: the heading's peak beyond the switching angle after the (k+1)-th execute; the
  executes are the instants the heading passes the switching angle (interpolated between samples).
- initial turning: track distance travelled from the rudder order to 10° heading change (10° rudder).
"""
from __future__ import annotations

import numpy as np

__all__ = ["zigzag_metrics", "turning_metrics", "crossing", "fit_circle", "initial_turning"]


def crossing(t, s, level: float, start: int = 0):
    """(time, fractional index) where the rising signal ``s`` first reaches ``level`` at or after
    index ``start``, linearly interpolated; (None, None) if it never does."""
    s = np.asarray(s, float)
    above = np.flatnonzero(s[start:] >= level)
    if len(above) == 0:
        return None, None
    i = start + int(above[0])
    if i == 0 or s[i] == s[i - 1]:
        return float(t[i]), float(i)
    f = (level - s[i - 1]) / (s[i] - s[i - 1])
    return float(t[i - 1] + f * (t[i] - t[i - 1])), float(i - 1 + f)


def _at(values, fractional_index: float) -> float:
    i = int(np.floor(fractional_index))
    if i >= len(values) - 1:
        return float(values[-1])
    f = fractional_index - i
    return float((1 - f) * values[i] + f * values[i + 1])


def _peak(t, s, i: int):
    """Parabolic refinement of the extremum of ``s`` at sample ``i``: (time, value)."""
    if 0 < i < len(s) - 1:
        a, b, c = s[i - 1], s[i], s[i + 1]
        denom = a - 2 * b + c
        if denom != 0:
            x = 0.5 * (a - c) / denom
            if abs(x) <= 1:
                return float(t[i] + x * (t[i + 1] - t[i])), float(b - 0.25 * (a - c) * x)
    return float(t[i]), float(s[i])


def _track(t, x, y):
    return np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])


def initial_turning(t, heading_change, x, y, angle: float = np.deg2rad(10.0)) -> dict:
    """Track distance (m) and time (s) from the rudder order to a heading change of ``angle`` (rad);
    ``heading_change`` is signed so that it grows in the direction of the turn."""
    when, idx = crossing(t, heading_change, angle)
    if when is None:
        return {"initial_turning_m": None, "initial_turning_time_s": None}
    return {"initial_turning_m": _at(_track(t, x, y), idx), "initial_turning_time_s": when}


def fit_circle(x, y):
    """(x_c, y_c, R) of the least-squares circle through points (Kåsa's algebraic fit), m."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    xm, ym = x.mean(), y.mean()
    A = np.column_stack([x - xm, y - ym, np.ones_like(x)])
    b = (x - xm) ** 2 + (y - ym) ** 2
    (cx, cy, c), *_ = np.linalg.lstsq(A, b, rcond=None)
    cx, cy = cx / 2, cy / 2
    return float(cx + xm), float(cy + ym), float(np.sqrt(c + cx**2 + cy**2))


def zigzag_metrics(t, psi, turning, x, y, u, v, phi, psi_switch: float, delta: float) -> dict:
    """Overshoots, execute times and initial turning of a zigzag.

    ``psi`` heading (rad, original course 0 at the first sample), ``turning`` the side the rudder is
    ordered to (+1 starboard, −1 port) per sample, ``psi_switch`` and ``delta`` the zigzag's switching
    heading and rudder angle (rad).  Returns overshoot_k_deg (k = 1, 2, ...), overshoots_deg,
    time_to_second_execute_s, time_to_third_execute_s, cycle_period_s, initial_turning_m (10° rudder),
    max_heel_deg, min_speed_ratio; values not reached in the run are None.
    """
    t, psi, turning = (np.asarray(a, float) for a in (t, psi, turning))
    dpsi = psi - psi[0]
    switches = np.flatnonzero(np.diff(turning) != 0) + 1
    overshoots = []
    for k, start in enumerate(switches):
        stop = switches[k + 1] if k + 1 < len(switches) else len(dpsi)
        side = turning[start - 1]                    # the turn the overshoot continues
        seg = side * dpsi[start:stop]
        if len(seg) < 3:
            break
        i = int(np.argmax(seg))
        # complete only when the heading has come back from its peak (not still swinging at the end)
        if i >= len(seg) - 1 or seg[i] - seg[-1] < 1e-4:
            break
        _, peak = _peak(t[start:stop], seg, i)
        overshoots.append(float(np.rad2deg(peak - psi_switch)))
    executes = [0.0]
    for i in switches:
        # the heading passed the switching angle between samples i-1 and i: interpolate the instant
        a, b = turning[i - 1] * dpsi[i - 1], turning[i - 1] * dpsi[i]
        f = min(max((psi_switch - a) / (b - a), 0.0), 1.0) if b > a else 1.0
        executes.append(float(t[i - 1] + f * (t[i] - t[i - 1]) - t[0]))
    out = {f"overshoot_{k + 1}_deg": o for k, o in enumerate(overshoots)}
    out.setdefault("overshoot_1_deg", None)
    out.setdefault("overshoot_2_deg", None)
    out["overshoots_deg"] = overshoots
    out["time_to_second_execute_s"] = executes[1] if len(executes) > 1 else None
    out["time_to_third_execute_s"] = executes[2] if len(executes) > 2 else None
    out["cycle_period_s"] = executes[4] - executes[2] if len(executes) > 4 else None
    out["execute_times_s"] = executes
    if abs(np.rad2deg(delta) - 10.0) < 1e-9:
        first = turning[0] if len(turning) else 1.0
        out.update(initial_turning(t, first * dpsi, x, y))
    speed = np.hypot(u, v)
    out["max_heel_deg"] = float(np.rad2deg(np.max(np.abs(phi)))) if len(phi) else None
    out["min_speed_ratio"] = float(speed.min() / speed[0]) if len(speed) and speed[0] > 0 else None
    return out


def turning_metrics(t, psi, x, y, u, v, r, phi, side: float, delta: float) -> dict:
    """Advance, transfer, tactical and steady turning diameter, steady speed ratio and the times to
    90°, 180° and 360° of a turning circle to ``side`` (+1 starboard, −1 port) with rudder ``delta``
    (rad).  Positions in m (earth frame), the original course is the heading at the first sample."""
    t, psi, x, y, u, v, r, phi = (np.asarray(a, float) for a in (t, psi, x, y, u, v, r, phi))
    psi0 = psi[0]
    change = side * (psi - psi0)
    along_x, along_y = np.cos(psi0), np.sin(psi0)
    dx, dy = x - x[0], y - y[0]
    along = dx * along_x + dy * along_y
    across = side * (-dx * along_y + dy * along_x)       # positive towards the side of the turn
    out = {}
    for angle, name in ((90, "90"), (180, "180"), (360, "360")):
        when, idx = crossing(t, change, np.deg2rad(angle))
        out[f"time_to_{name}_deg_s"] = None if when is None else when - float(t[0])
        if name == "90":
            out["advance_m"] = None if idx is None else _at(along, idx)
            out["transfer_m"] = None if idx is None else _at(across, idx)
        elif name == "180":
            out["tactical_diameter_m"] = None if idx is None else _at(across, idx)
    total = float(change.max()) if len(change) else 0.0
    steady = change >= max(total - 2 * np.pi, np.pi)
    speed = np.hypot(u, v)
    if total - max(total - 2 * np.pi, np.pi) >= np.pi / 2 and steady.sum() >= 5:
        _, _, R = fit_circle(x[steady], y[steady])
        out["steady_turning_diameter_m"] = 2 * R
        out["steady_speed_ratio"] = float(speed[steady].mean() / speed[0])
        out["steady_yaw_rate_deg_s"] = float(np.rad2deg(np.mean(np.abs(r[steady]))))
        out["steady_drift_angle_deg"] = float(np.rad2deg(np.mean(np.arctan2(-side * v[steady], u[steady]))))
        out["steady_heel_deg"] = float(np.rad2deg(np.mean(phi[steady])))
        out["steady_part"] = [float(t[steady][0]), float(t[steady][-1])]
    else:
        for name in ("steady_turning_diameter_m", "steady_speed_ratio", "steady_yaw_rate_deg_s",
                     "steady_drift_angle_deg", "steady_heel_deg", "steady_part"):
            out[name] = None
    out["heading_change_deg"] = float(np.rad2deg(total))
    out["max_heel_deg"] = float(np.rad2deg(np.max(np.abs(phi)))) if len(phi) else None
    if abs(np.rad2deg(delta) - 10.0) < 1e-9:
        out.update(initial_turning(t, change, x, y))
    return out

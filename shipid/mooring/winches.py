"""Mooring winches: paid-out length and speed per line, under the AHP-K paper's limits (§3.6, §3.7).

State of winch i: [L_i (m), L̇_i (m/s)], L the unstretched paid-out length, **pay-out positive**.  For n
winches the state vector is [L_0 … L_{n−1}, L̇_0 … L̇_{n−1}] (SX(2n) or numpy (2n,)).

Each step of length dt (zero-order hold, as the winch drive sees a sampled command):

1. the maximum pull: a winch cannot haul in against more than ``max_pull`` (1471 kN).  The speed it may
   take is bounded below by

       v_min(T) = −v_max · clip((T_max − T)/T_band, −1, 1)

   so the full haul-in speed is available below T_max − T_band, the haul-in speed allowed falls
   linearly to zero at T_max (the winch approaches its limit gently instead of slamming into it), and
   above T_max the winch *renders*: it must pay out at least v_max·(T − T_max)/T_band, full speed
   from T_max + T_band on.  The forced pay-out vanishes when the tension is back at T_max, so a winch
   rendering against a load that keeps moving away at speed v settles at T_max + T_band·v/v_max;
2. the applied command is clip(v_cmd, v_min(T), v_max) (also ≥ −v_max);
3. the speed follows it at the acceleration limit: L̇' = L̇ + clip(v_applied − L̇, −a_max·dt, a_max·dt);
4. the length is integrated exactly for that constant acceleration: L' = L + dt·(L̇ + L̇')/2.

Guaranteed at every step (tested): |L̇'| ≤ v_max when |L̇| ≤ v_max, |L̇' − L̇| ≤ a_max·dt, and while
T ≥ T_max the winch is never asked to haul in (its speed only rises towards a pay-out speed).
**Not** guaranteed: T ≤ T_max.  The tension comes from the stretch of the line (rig motion and paid-out
length together) and the drive needs up to 2·v_max/a_max = 2 s to turn from full haul-in to full
pay-out, so the tension may exceed the maximum pull transiently (a wave or squall pulling the rig
away faster than the winch can render, or between two steps).  The loop logs the resulting tensions.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["WinchLimits", "haul_in_limit", "applied_command", "winch_step", "winch_state"]


@dataclass(frozen=True)
class WinchLimits:
    """The paper's winch limits (§3.6–3.7) and the width of the render band (a modelling choice).

    max_speed : pay-in/out speed limit (m/s), 1.0.
    max_acceleration : acceleration limit (m/s²), 1.0.
    max_pull : the largest tension a winch hauls in against (N), 1471 kN (= 150 tf).
    render_band : T_band (N), default 10 % of the maximum pull (147.1 kN): the tension range over which
        the allowed haul-in speed falls to zero below the limit and the forced pay-out rises to full
        speed above it.  The default covers the stopping margin of a full-speed haul-in on the study's
        line, (EA/L)·v_max²/(2·a_max) = 0.27 MN/m · 0.5 m = 136 kN, so such a haul-in stops at the limit
        instead of overshooting it (5 % overshoots by 75 kN); a wider band renders more softly (a load
        moving away at v settles T_band·v/v_max above the limit).
    """

    max_speed: float = 1.0
    max_acceleration: float = 1.0
    max_pull: float = 1471e3
    render_band: float | None = None

    def __post_init__(self):
        for name in ("max_speed", "max_acceleration", "max_pull"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name} must be a positive number")
        if self.render_band is None:
            object.__setattr__(self, "render_band", 0.1 * self.max_pull)
        if not (np.isfinite(self.render_band) and self.render_band > 0):
            raise ValueError("render_band must be a positive number")

    def to_dict(self) -> dict:
        return asdict(self)


def _ops(*xs):
    """(fmin, fmax) for casadi expressions (any argument symbolic) or numpy values."""
    import casadi as ca

    if any(isinstance(x, (ca.SX, ca.MX, ca.DM)) for x in xs):
        return ca.fmin, ca.fmax
    return np.minimum, np.maximum


def haul_in_limit(tension, limits: WinchLimits):
    """v_min(T) (m/s, pay-out positive): the lowest speed a winch may take at line tension ``tension`` (N):
    −v_max below T_max − T_band, 0 at T_max, +v_max (forced pay-out) from T_max + T_band on."""
    fmin, fmax = _ops(tension)
    ratio = (limits.max_pull - tension) / limits.render_band
    return -limits.max_speed * fmin(fmax(ratio, -1.0), 1.0)


def applied_command(speed_cmd, tension, limits: WinchLimits):
    """The speed the drive is asked (m/s, pay-out positive): the command within [v_min(T), v_max]."""
    fmin, fmax = _ops(speed_cmd, tension)
    return fmin(fmax(speed_cmd, haul_in_limit(tension, limits)), limits.max_speed)


def winch_step(state, speed_cmd, tension, dt: float, limits: WinchLimits = WinchLimits()):
    """Next winch state [L' (n), L̇' (n)] after ``dt`` (s) from ``state`` [L (n), L̇ (n)] (m, m/s), the
    commanded speeds ``speed_cmd`` (n, m/s, pay-out positive) and the line tensions ``tension`` (n, N) at
    the start of the step.  casadi SX in, SX out; numpy in, numpy out."""
    import casadi as ca

    symbolic = any(isinstance(x, (ca.SX, ca.MX)) for x in (state, speed_cmd, tension))
    if symbolic and not isinstance(state, (ca.SX, ca.MX)):
        state = ca.SX(ca.DM(np.asarray(state, float)))
    n = (state.numel() if symbolic else np.size(state)) // 2
    if symbolic:
        L, Ld = state[:n], state[n:]
    else:
        state = np.asarray(state, float)
        L, Ld = state[:n], state[n:]
        speed_cmd = np.asarray(speed_cmd, float)
        tension = np.asarray(tension, float)
    fmin, fmax = _ops(state, speed_cmd, tension)
    target = applied_command(speed_cmd, tension, limits)
    dv_max = limits.max_acceleration * dt
    Ld_next = Ld + fmin(fmax(target - Ld, -dv_max), dv_max)
    L_next = L + 0.5 * dt * (Ld + Ld_next)
    return ca.vertcat(L_next, Ld_next) if symbolic else np.concatenate([L_next, Ld_next])


def winch_state(lengths, speeds=None) -> np.ndarray:
    """A winch state vector [L (n), L̇ (n)] from paid-out lengths (m) and speeds (m/s, default at rest)."""
    lengths = np.asarray(lengths, float).ravel()
    speeds = np.zeros_like(lengths) if speeds is None else np.asarray(speeds, float).ravel()
    if speeds.shape != lengths.shape:
        raise ValueError("one speed per winch")
    return np.concatenate([lengths, speeds])

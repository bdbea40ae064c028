"""Winch control of the AHP-K study: the paper's eqs. 9–12 and the constant-tension lee and brake winches.

Active mode (§3.7).  In the earth frame (north, east):

    e_p = p_desired − p_current                                   (9)
    F = P·e_p + I·∫e_p dt − D·ṗ        (N; D on the measured velocity, as shipid.control.pid does:
                                         no derivative kick when the set-point moves)
    u_tot = k1·F                        (10)  (m/s; k1 the force-to-winch-speed factor)

The two *active* winches are the two whose line (horizontal bearing β_i fairlead → anchor, at the rig's
present position) points closest to the error bearing ∠e_p: the two largest cos(∠e_p − β_i).  For the
study's layout (lines 90° apart) these are exactly the lines within ±90° of ∠e_p; when ∠e_p lies along a
line the two neighbours tie at ±90° (both then get a zero speed) and the lower line index wins.  With
no error (∠e_p undefined) atan2 gives north: lines 0 and 1.  Each active winch hauls in at

    u_i = û_i · u_tot = cos(∠u_tot − β_i)·‖u_tot‖   ("vector", default)
    u_i = cos(∠e_p − β_i)·‖u_tot‖                    ("paper": eqs. 11–12 as printed)

The two are the same whenever the PID output lies along the error (P only, or at rest).  The vector
form is the default because a winch commands a *speed*: the line length integrates it, so P on the speed
acts as an integral force and D as a spring, and only the sign of the D-term lets the winches brake the
rig as it closes on its target; the printed form hauls in at ‖u_tot‖ whatever that sign.
The other (*lee*) winches keep their lines at ``lee_tension`` (constant-tension control): pay-out speed
g·(T − T_lee), paying out above, hauling in below.  DP mode (§3.6): every winch holds ``brake_tension``
(294 kN) the same way.  All commands are clipped to ±max_speed; the winch model
(:mod:`shipid.mooring.winches`) adds the acceleration and maximum-pull limits.

Default gains (:func:`default_winch_gains`), from a linear model of the rig along the error: mass m,
hull damping, the two active lines' stiffness plus the lee lines' stiffness K (together the locked
system's 326 kN/m), the force rate c = (EA/L)·cos ε per m/s of haul-in (210 kN/m), and the lee lines as a
spring in series with the yielding winch (time constant τ = 1/(g·EA/L)): a Maxwell element, the only
damping the winches can give.  Searching the gains for the fastest removal of a 5 m offset with no
overshoot (rig 36 000 t + 0.7 added mass = 6.12e7 kg, hull damping 5e5 N·s/m), normalised by
ω0 = √(K/m) = 0.073 rad/s:

    c·k1·D = 0.5·K           (the D-term adds half the mooring stiffness)
    c·k1·P = 0.12·m·ω0³      (the slow integral action of the speed's P-term)
    τ      = 1.1/ω0 = 15 s   (the lee winches damp best near the moored natural frequency)
    I      = 0               (the winch already integrates: an I-term would integrate twice and force
                              an overshoot, since the error integral must return to zero at rest)

with k1 = max_speed/max_pull (asking one winch's maximum pull asks its full speed).  Default layout and
rig: P = 20.0 kN/m, D = 1.14 MN·s/m, I = 0, k1 = 6.80e-7 (m/s)/N, g = 0.244 (m/s)/MN (τ = 15.1 s).  The
closed loop (:class:`~shipid.mooring.loop.MooringLoop`, a LinearPlant of 6.2e7 kg) removes a 5 m offset
monotonically, to 0.25 m in 333 s and 5 cm in 500 s, in every direction; with these gains held, the
overshoot stays below 3 cm for mass ±20 %, hull damping 0.5–4× and EA 1–1.5× (up to 1 m with half the
EA and half the damping: recompute the gains for another rope).  The oscillatory mode of the linear
model has ζ ≈ 0.12, so a disturbance near its period (≈ 80 s) is damped only lightly.
Behaviour to know: under a sustained load the error settles at zero and its bearing is then decided by
tiny residuals; each time it flips, the loaded (formerly active) lines become lee lines and pay out
towards ``lee_tension`` until the rig moves back (the paper's algorithm has no hysteresis).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["WinchGains", "default_winch_gains", "active_mask", "constant_tension_commands", "active_mode_commands",
           "brake_commands", "PROJECTIONS"]

PROJECTIONS = ("vector", "paper")


@dataclass(frozen=True)
class WinchGains:
    """Gains of the winch position controller (earth-frame north/east, the same in both).

    P (N/m), D (N·s/m), I (N/(m·s)) of the PID force; k1 ((m/s)/N) the force-to-winch-speed factor;
    tension_gain g ((m/s)/N) of the constant-tension (lee, brake) controllers; F_max (N) the anti-windup
    bound |I·∫e| ≤ F_max; projection "vector" | "paper" (module notes).
    """

    P: float
    D: float
    k1: float
    tension_gain: float
    I: float = 0.0
    F_max: float = 2 * 1471e3
    projection: str = "vector"
    notes: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        if self.projection not in PROJECTIONS:
            raise ValueError(f"projection must be one of {', '.join(PROJECTIONS)}")
        for name in ("P", "D", "I", "k1", "tension_gain", "F_max"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) >= 0):
                raise ValueError(f"gain {name} must be a finite number ≥ 0")

    def to_dict(self) -> dict:
        return {"P": self.P, "D": self.D, "I": self.I, "k1": self.k1, "tension_gain": self.tension_gain,
                "F_max": self.F_max, "projection": self.projection, **self.notes}


def default_winch_gains(lines, mass: float = 36000e3 * 1.7, stiffness_fraction: float = 0.5,
                        integral_fraction: float = 0.12, lee_time: float = 1.1, projection: str = "vector") -> WinchGains:
    """Gains by the rules of the module notes for the lines ``lines`` (:class:`~shipid.mooring.lines.MooringLines`)
    and the rig's surge/sway mass ``mass`` (kg, rigid body + added; default 36 000 t × 1.7)."""
    layout = lines.layout
    limits = layout.winch
    L = lines.initial_lengths()
    d = lines.stretched_lengths()
    horizontal = np.hypot(lines.anchors[:, 0] - lines.fairleads[:, 0], lines.anchors[:, 1] - lines.fairleads[:, 1])
    k_axial = float(np.mean(lines.EA / L))                 # N/m along one line
    cos_eps = float(np.mean(horizontal / d))
    K = lines.stiffness()
    K_moor = 0.5 * float(K[0, 0] + K[1, 1])
    omega0 = np.sqrt(K_moor / mass)
    c = k_axial * cos_eps                                 # N/m of horizontal force per m of haul-in
    k1 = limits.max_speed / limits.max_pull
    D = stiffness_fraction * K_moor / (c * k1)
    P = integral_fraction * mass * omega0**3 / (c * k1)
    tau = lee_time / omega0
    g = 1.0 / (k_axial * tau)
    notes = {"rule": "shipid.mooring.winch_control (linear model of the rig along the error)", "mass_kg": float(mass),
             "mooring_stiffness_N_per_m": K_moor, "line_axial_stiffness_N_per_m": k_axial, "cos_elevation": cos_eps,
             "omega0_rad_s": float(omega0), "lee_time_constant_s": float(tau), "stiffness_fraction": stiffness_fraction,
             "integral_fraction": integral_fraction, "lee_time": lee_time}
    return WinchGains(P=float(P), D=float(D), k1=float(k1), tension_gain=float(g), I=0.0,
                      F_max=2.0 * limits.max_pull, projection=projection, notes=notes)


def active_mask(error_bearing, bearings, n_active: int = 2, tol: float = 1e-9):
    """SX(n) of 1 for the ``n_active`` winches whose line bearing (SX(n), rad) is closest to
    ``error_bearing`` (rad): largest cos(∠e − β_i); scores within ``tol`` tie and the lower index wins."""
    import casadi as ca

    n = bearings.numel()
    score = [ca.cos(error_bearing - bearings[i]) for i in range(n)]
    mask = []
    for i in range(n):
        ahead = 0
        for j in range(n):
            if j == i:
                continue
            ahead = ahead + (score[j] > score[i] + tol)
            if j < i:
                ahead = ahead + ca.logic_and(score[j] <= score[i] + tol, score[j] >= score[i] - tol)
        mask.append(ahead < n_active)
    return ca.vertcat(*mask)


def _clip(x, limit):
    import casadi as ca

    return ca.fmin(ca.fmax(x, -limit), limit)


def constant_tension_commands(tensions, target, gain: float, max_speed: float):
    """Pay-out speeds (SX(n), m/s) holding ``target`` (N): g·(T − target), clipped to ±max_speed."""
    return _clip(gain * (tensions - target), max_speed)


def brake_commands(layout, gains: WinchGains, tensions):
    """DP mode: every winch holds the layout's ``brake_tension`` (SX(n) pay-out speeds, m/s)."""
    return constant_tension_commands(tensions, layout.brake_tension, gains.tension_gain, layout.winch.max_speed)


def active_mode_commands(gains: WinchGains, lines, eta, nu, setpoint, tensions, integral, dt: float):
    """The paper's active mode as casadi expressions.

    eta SX(3) [x_n, y_n, ψ] (m, rad); nu SX(3) [u, v, r] (body frame, m/s, rad/s); setpoint SX(2)
    [north, east] (m); tensions SX(n) (N, measured at the step start); integral SX(2) ∫e_p dt (m·s).
    Returns (pay-out speed commands SX(n) (m/s), next integral SX(2), info) with info holding SX:
    ``active_mask`` (n: 1 active, 0 lee), ``bearings`` (n, rad), ``error`` (2, m), ``error_bearing`` (rad),
    ``force`` (2, N: the PID output), ``u_tot`` (2, m/s).
    """
    import casadi as ca

    layout = lines.layout
    n = lines.n
    c, s = ca.cos(eta[2]), ca.sin(eta[2])
    e = ca.vertcat(setpoint[0] - eta[0], setpoint[1] - eta[1])
    p_dot = ca.vertcat(c * nu[0] - s * nu[1], s * nu[0] + c * nu[1])
    z_next = integral + e * dt
    if gains.I > 0:
        z_next = _clip(z_next, gains.F_max / gains.I)
    else:
        z_next = 0.0 * z_next
    force = gains.P * e + gains.I * z_next - gains.D * p_dot
    u_tot = gains.k1 * force
    theta = ca.atan2(e[1], e[0])
    beta = lines.bearings(eta)
    mask = active_mask(theta, beta)
    if gains.projection == "vector":
        haul = ca.vertcat(*[u_tot[0] * ca.cos(beta[i]) + u_tot[1] * ca.sin(beta[i]) for i in range(n)])
    else:
        speed = ca.sqrt(u_tot[0] ** 2 + u_tot[1] ** 2)
        haul = ca.vertcat(*[ca.cos(theta - beta[i]) * speed for i in range(n)])
    lee = gains.tension_gain * (tensions - layout.lee_tension)
    cmd = _clip(mask * (-haul) + (1 - mask) * lee, layout.winch.max_speed)
    info = {"active_mask": mask, "bearings": beta, "error": e, "error_bearing": theta, "force": force, "u_tot": u_tot}
    return cmd, z_next, info

"""The AHP-K study's closed loop: rig + HMPE ropes on winches + thruster, in three modes (the paper's §3.6).

One compiled step serves every mode (the mode is a parameter, so the three runs share one build):

- **active** — two winches under the position PID (eqs. 9–12), two lee winches at constant tension; no thruster;
- **dp** — the thruster under a DP PID (one perfect azimuth: any force up to its maximum, in any direction,
  at once, at the rig's barycentre), every winch on its brake: it holds its line while the tension is
  below the 294 kN brake force and renders (pays out) when it is above — so the braked lines take small
  loads and steady the heading, and the thruster holds the rest;
- **ahpk** — winches as in active; the thruster engages when the offset exceeds ``engage_offset`` or a
  winch reaches its maximum pull, and releases when the offset is back inside ``disengage_offset``; its
  PID gains ramp linearly over ``gain_ramp`` s on engaging and releasing.

Each step (dt, 20 Hz in the paper): line tensions at the step start → winch commands and thruster force
→ winches move within their limits → the plant (the rig's vessel file: hull forces at the velocity
relative to the 0.44 m/s current) is integrated by RK4 with the line loads evaluated at every stage at
the mid-step lengths, and the wind and slowly varying wave drift of the weather sequence held over the
step.  Wind: the rig's load model at the relative direction of the moment; drift: the mean-drift formula
on the rig's waterline times R² (``drift_reflection``) per Hs², times Hs²(t) of each (cross-faded) sea.
The controllers see the low-frequency position (no wave-frequency motion, no sensor noise).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shipid.control.pid import rule_of_thumb_gains
from shipid.environment.directional import DirectionalTable
from shipid.mooring.costs import CostModel
from shipid.mooring.lines import MooringLines
from shipid.mooring.winch_control import active_mode_commands, default_winch_gains
from shipid.mooring.winches import winch_state, winch_step
from shipid.simulate.engine import SteppedSystem
from shipid.simulate.integrators import rk4_step

__all__ = ["StudyOptions", "AhpkLoop", "MODE_PARAMS", "INPUT_NAMES", "PARAM_NAMES"]

# mode -> (winches active 1 / braked 0, thruster 0 off / 1 always / 2 hybrid)
MODE_PARAMS = {"active": (1.0, 0.0), "dp": (0.0, 1.0), "ahpk": (1.0, 2.0)}
INPUT_NAMES = ("wind_speed", "wind_dir", "hs2_out", "wave_dir_out", "hs2_in", "wave_dir_in")
PARAM_NAMES = ("current_x", "current_y", "sp_x", "sp_y", "winch_mode", "thruster_mode")
ACTIVE_THRUST = 0.01      # of the maximum thrust: above it the thruster counts as active (cost, noise)


@dataclass
class StudyOptions:
    dt: float = 0.05
    engage_offset: float = 2.0            # m
    disengage_offset: float = 0.05        # m
    gain_ramp: float = 30.0               # s
    thrust_max: float = 6 * 696.61e3      # N: six 4 MW units' bollard pull as one perfect azimuth
    watch_circle: float = 14.0            # m
    dp_stiffness_fraction: float = 0.6    # P: the thrust limit at 60 % of the watch circle (Serraris' rule)
    dp_damping_fraction: float = 0.7      # D: 70 % of critical


class AhpkLoop:
    """plant : the rig's 3-DOF :class:`~shipid.simulate.Plant`; lines : :class:`MooringLines`;
    wind_unit, drift_unit : θ_rel -> [X, Y, N] per (m/s)² and per m² of Hs²; cost : :class:`CostModel`."""

    def __init__(self, plant, lines: MooringLines, wind_unit, drift_unit, cost: CostModel, options: StudyOptions,
                 winch_gains=None, compile: str = "auto", thrusters=None, layout=None):
        """``thrusters`` (a :class:`shipid.thrusters.timedomain.ThrusterSystem`, with its ``layout``): the
        rig's real thrusters instead of the perfect azimuth — allocation, rate limits, losses, and a
        heading PID (the perfect azimuth has no moment); their shaft power feeds the cost model."""
        import casadi as ca

        if getattr(plant, "ndof", 3) != 3:
            raise ValueError("the AHP-K study needs a 3-DOF rig (surge, sway, yaw)")
        self.plant, self.lines, self.cost, self.options = plant, lines, cost, options
        self.thrusters = thrusters
        M = plant.horizontal_mass
        mass = 0.5 * float(M[0, 0] + M[1, 1])
        self.winch_gains = winch_gains or default_winch_gains(lines, mass=mass)
        f_max = np.array([options.thrust_max, options.thrust_max, 1.0])
        if thrusters is not None:
            from shipid.thrusters.capacity import max_force_per_dof

            f_max = max_force_per_dof(layout)
            options.thrust_max = float(min(f_max[0], f_max[1]))
        self.dp_gains = rule_of_thumb_gains(np.array([mass, mass, float(M[2, 2])]), f_max,
                                            excursion=options.watch_circle, stiffness_fraction=options.dp_stiffness_fraction,
                                            damping_fraction=options.dp_damping_fraction, integral=True)
        self.wind = DirectionalTable(wind_unit, 2.0, "rig_wind")
        self.drift = DirectionalTable(drift_unit, 2.0, "rig_drift")
        n = lines.n
        self.n = n
        self.state_names = (tuple(plant.state_names) + tuple(f"L_{i}" for i in range(n))
                            + tuple(f"Ldot_{i}" for i in range(n)) + ("wint_n", "wint_e", "dpint_n", "dpint_e",
                                                                        "engaged", "gain")
                            + (tuple(f"thr_{i}" for i in range(thrusters.state_size)) + ("dpint_psi",)
                               if thrusters is not None else ()))
        z = ca.SX.sym("z", len(self.state_names))
        w = ca.SX.sym("w", len(INPUT_NAMES))
        p = ca.SX.sym("p", len(PARAM_NAMES))
        z_next, y, names, units = self._step(z, w, p)
        self.system = SteppedSystem(z, w, p, z_next, y, options.dt, self.state_names, INPUT_NAMES, PARAM_NAMES, names,
                                    units, name="ahpk_step", compile=compile)

    def _step(self, z, w, p):
        import casadi as ca

        n, dt, lines, plant, opts = self.n, self.options.dt, self.lines, self.plant, self.options
        sn = plant.state_names
        ix, iy, ipsi = sn.index("x"), sn.index("y"), sn.index("psi")
        xp = z[0:6]
        wst = z[6:6 + 2 * n]
        wint = z[6 + 2 * n:8 + 2 * n]
        dpint = z[8 + 2 * n:10 + 2 * n]
        engaged, gain = z[10 + 2 * n], z[11 + 2 * n]
        eta = ca.vertcat(xp[ix], xp[iy], xp[ipsi])
        nu = ca.vertcat(xp[sn.index("u")], xp[sn.index("v")], xp[sn.index("r")])
        setpoint = p[2:4]
        winch_mode, thruster_mode = p[4], p[5]
        L = wst[:n]
        _, T = lines.line_loads(eta, L)
        # winches: the active PID with lee winches, or braked (DP mode)
        active_cmd, wint_next, info = active_mode_commands(self.winch_gains, lines, eta, nu, setpoint, T, wint, dt)
        # a brake that slips above its holding force: pay out in proportion to the excess, never haul in
        brake_cmd = ca.fmin(self.winch_gains.tension_gain * ca.fmax(T - lines.layout.brake_tension, 0.0),
                            lines.layout.winch.max_speed)
        cmd = ca.if_else(winch_mode > 0.5, active_cmd, brake_cmd)
        wint_next = ca.if_else(winch_mode > 0.5, wint_next, 0.0 * wint)
        wst_next = winch_step(wst, cmd, T, dt, lines.layout.winch)
        # thruster: a DP PID in the earth frame, its magnitude capped (direction kept)
        c, s = ca.cos(eta[2]), ca.sin(eta[2])
        e = ca.vertcat(setpoint[0] - eta[0], setpoint[1] - eta[1])
        offset = ca.sqrt(e[0] ** 2 + e[1] ** 2)
        p_dot = ca.vertcat(c * nu[0] - s * nu[1], s * nu[0] + c * nu[1])
        t_max = float(lines.layout.winch.max_pull)
        at_limit = ca.mmax(T) >= t_max
        engage = ca.logic_or(offset > opts.engage_offset, at_limit)
        engaged_next = ca.if_else(engaged > 0.5, offset > opts.disengage_offset, engage)
        if opts.gain_ramp > 0:
            gain_next = ca.fmin(ca.fmax(gain + (2.0 * engaged_next - 1.0) * dt / opts.gain_ramp, 0.0), 1.0)
        else:
            gain_next = engaged_next
        factor = ca.if_else(thruster_mode > 1.5, gain_next, ca.if_else(thruster_mode > 0.5, 1.0, 0.0))
        g = self.dp_gains
        dpint_next = ca.if_else(factor > 0.0, dpint + e * dt, 0.0 * dpint)
        lim = opts.thrust_max / max(float(g.I[0]), 1e-12)
        dpint_next = ca.fmin(ca.fmax(dpint_next, -lim), lim)
        force = g.P[0] * e + g.I[0] * dpint_next - g.D[0] * p_dot
        mag = ca.sqrt(force[0] ** 2 + force[1] ** 2)
        cap = ca.fmin(1.0, opts.thrust_max / ca.fmax(mag, 1e-9))
        f_thr = factor * cap * force                               # earth frame, N
        X_thr, Y_thr = c * f_thr[0] + s * f_thr[1], -s * f_thr[0] + c * f_thr[1]
        N_thr, extra_next = 0.0, []
        if self.thrusters is None:
            thrust = ca.sqrt(f_thr[0] ** 2 + f_thr[1] ** 2)
            power = self.cost.power(thrust)
            active = thrust > ACTIVE_THRUST * opts.thrust_max
        else:
            # the real thrusters: the demand (with a heading PID) allocated, rate-limited, with their losses
            thr = self.thrusters
            xt = z[12 + 2 * n:12 + 2 * n + thr.state_size]
            ipsi_int = z[12 + 2 * n + thr.state_size]
            psi_err = ca.atan2(ca.sin(eta[2]), ca.cos(eta[2]))
            ipsi_next = ca.if_else(factor > 0.0, ipsi_int + psi_err * dt, 0.0)
            n_req = factor * (-g.P[2] * psi_err - g.D[2] * nu[2] - g.I[2] * ipsi_next)
            a_cmd, t_cmd, _ = thr.allocate(ca.vertcat(X_thr, Y_thr, n_req), frozenset(), xt)
            xt_next = thr.actuate(xt, a_cmd, t_cmd, ca.DM.ones(thr.n), dt)
            u_c = p[0] * c + p[1] * s
            v_c = -p[0] * s + p[1] * c
            tau_t, t_eff, p_shaft = thr.forces(xt_next, ca.vertcat(nu[0] - u_c, nu[1] - v_c, nu[2]), ca.DM.ones(thr.n))
            X_thr, Y_thr, N_thr = tau_t[0], tau_t[1], tau_t[2]
            thrust = ca.sqrt(X_thr**2 + Y_thr**2)
            power = ca.sum1(p_shaft)
            rated = ca.DM([r[0] for r in thr.rated])
            active = ca.mmax(ca.fabs(t_eff) / rated) > ACTIVE_THRUST
            extra_next = [xt_next, ipsi_next]
        # environment: wind at the relative direction of the moment, the two seas' slowly varying drift
        tau_wind = w[0] ** 2 * self.wind.casadi(w[1] - eta[2])
        tau_drift = w[2] * self.drift.casadi(w[3] - eta[2]) + w[4] * self.drift.casadi(w[5] - eta[2])
        ext = ca.vertcat(X_thr + tau_wind[0] + tau_drift[0], Y_thr + tau_wind[1] + tau_drift[1],
                         N_thr + tau_wind[2] + tau_drift[2])
        L_mid = 0.5 * (L + wst_next[:n])
        f = plant.function()

        def rhs(xx, uu, pp):
            tau, _ = lines.line_loads(ca.vertcat(xx[ix], xx[iy], xx[ipsi]), L_mid)
            return f(xx, ca.vertcat(uu[0] + tau[0], uu[1] + tau[1], 0.0, uu[2] + tau[2], 0.0, 0.0), pp)

        xp_next = rk4_step(rhs, xp, ext, p[0:2], dt)
        z_next = ca.vertcat(xp_next, wst_next, wint_next, dpint_next, engaged_next, gain_next, *extra_next)
        outputs = [("x", eta[0], "m"), ("y", eta[1], "m"), ("psi", eta[2], "rad"), ("R", offset, "m"),
                   ("thrust", thrust, "N"), ("thrust_dir", ca.atan2(f_thr[1], f_thr[0]), "rad"),
                   ("power", power, "W"),
                   # "active" as a cost or a noise source: delivering more than 1 % of its maximum thrust
                   ("thruster_on", ca.if_else(active, 1.0, 0.0), "-"),
                   ("engaged", engaged_next, "-"), ("gain", factor, "-"), ("T_max_line", ca.mmax(T), "N"),
                   ("X_wind", tau_wind[0], "N"), ("Y_wind", tau_wind[1], "N"), ("X_drift", tau_drift[0], "N"),
                   ("Y_drift", tau_drift[1], "N")]
        for i in range(n):
            outputs += [(f"T_{i}", T[i], "N"), (f"L_{i}", L[i], "m"), (f"Ldot_{i}", wst[n + i], "m/s"),
                        (f"active_{i}", info["active_mask"][i] * (winch_mode > 0.5), "-")]
        names = [o[0] for o in outputs]
        return z_next, ca.vertcat(*[o[1] for o in outputs]), names, {o[0]: o[2] for o in outputs}

    def initial_state(self, eta0=(0.0, 0.0, 0.0)) -> np.ndarray:
        """At rest at ``eta0``, ropes at their pretension, controllers at zero, thruster released."""
        eta0 = np.asarray(eta0, float)
        L = self.lines.initial_lengths(eta0)
        xp = self.plant.state(x=eta0[0], y=eta0[1], psi=eta0[2])
        extra = [] if self.thrusters is None else [self.thrusters.initial_state(), [0.0]]
        return np.concatenate([xp, winch_state(L), np.zeros(4), [0.0, 0.0], *extra])

    def params(self, mode: str, current_earth, setpoint=(0.0, 0.0)) -> np.ndarray:
        winch, thruster = MODE_PARAMS[mode]
        return np.array([current_earth[0], current_earth[1], setpoint[0], setpoint[1], winch, thruster], float)

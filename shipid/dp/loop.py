"""The DP closed loop as one compiled step (Serraris 2009, Fig. 1).

Each control step of length dt, with the plant state x_k:

1. the position reference measures y_k = η(x_k) + η_WF,k + noise_k (earth frame);
2. the observer (passive or EKF) updates its LF estimate from y_k and the thrust of the last step;
3. the PID (with wind feed-forward) asks τ_req from the estimate;
4. the allocation turns τ_req into azimuth and thrust commands (over the thrusters it knows to work);
5. the thrusters follow their commands at their rate limits and deliver thrust (current, hull and
   thruster–thruster interaction applied; a failed thruster delivers nothing);
6. the environment loads at the heading of the moment: wind (mean + gust) and slowly varying wave
   drift through the direction tables, the current through the plant's relative velocity;
7. the plant is integrated over dt (RK4, loads held).

Everything is one casadi expression compiled by :class:`shipid.simulate.SteppedSystem` and run with
``mapaccum`` in chunks.  The per-step inputs w_k (gust speed, drift factor, WF motion, noise, alive
mask; a failure-known flag the loop does not use — the simulator switches to the loop of the new
allocation at the step a failure becomes known) are prescribed signals generated chunk by chunk by
:mod:`shipid.dp.scenario`; parameters p hold the current, the environment directions and the set-point.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shipid.control.pid import PIDGains, pid_force
from shipid.control.observers import make_observer, ObserverSettings
from shipid.environment.directional import DirectionalTable
from shipid.simulate.engine import SteppedSystem
from shipid.simulate.integrators import rk4_step

__all__ = ["LoopOptions", "DPLoop", "PARAM_NAMES"]

PARAM_NAMES = ("current_x", "current_y", "wind_dir", "wave_dir", "sp_x", "sp_y", "sp_psi")


@dataclass
class LoopOptions:
    """Structure of the loop (what is compiled): observer kind and tuning, feed-forward, failures known."""

    dt: float = 0.1
    observer: str = "passive"
    observer_settings: ObserverSettings = field(default_factory=ObserverSettings)
    wind_feed_forward: bool = True
    feed_forward_time: float = 10.0          # s, low-pass time constant of the measured wind (moving average)
    demand_filter_time: float = 0.0          # s, first-order filter of the thrust demand (0: none)
    known_failed: frozenset = frozenset()    # the failed thrusters the allocation knows of (it leaves them out)
    table_step_deg: float = 1.0


class DPLoop:
    """The compiled DP step for a plant, a thruster system, load tables and gains.

    plant : :class:`shipid.simulate.Plant` (or any object with ``rhs``, ``state_names``, ``horizontal_mass``).
    thrusters : a time-domain thruster system (``shipid.thrusters``: allocate / actuate / forces).
    wind_unit : callable θ_rel -> [X, Y, N] per (m/s)² (the capability wind model's ``unit``).
    drift_mean : callable θ_rel -> [X, Y, N] mean wave drift (N) of the sea state, or None.
    gains : :class:`PIDGains`.
    """

    def __init__(self, plant, thrusters, wind_unit, drift_mean, gains: PIDGains, options: LoopOptions | None = None,
                 observer_damping=None, wind_height: float = 0.0):
        import casadi as ca

        self.plant = plant
        self.thrusters = thrusters
        self.gains = gains
        self.options = opts = options or LoopOptions()
        self.wind_table = DirectionalTable(wind_unit, opts.table_step_deg, "wind")
        self.drift_table = None if drift_mean is None else DirectionalTable(drift_mean, opts.table_step_deg, "drift")
        M3 = plant.horizontal_mass
        D3 = observer_damping if observer_damping is not None else _horizontal(plant.linear_damping(), plant)
        self.observer = make_observer(opts.observer, M3, D3, opts.observer_settings)
        self.n_thr = thrusters.n
        nx = len(plant.state_names)
        self.sizes = {"plant": nx, "observer": self.observer.state_size, "integral": 3,
                      "thrusters": thrusters.state_size, "wind_filter": 1, "demand": 3}
        offs, k = {}, 0
        for name, size in self.sizes.items():
            offs[name] = (k, k + size)
            k += size
        self.offsets = offs
        n_aug = k
        self.input_names = ("wind_speed", "drift_factor", "wf_surge", "wf_sway", "wf_yaw", "wf_roll",
                            "noise_x", "noise_y", "noise_psi", *[f"alive_{n}" for n in thrusters.names], "failure_known")
        z = ca.SX.sym("z", n_aug)
        w = ca.SX.sym("w", len(self.input_names))
        p = ca.SX.sym("p", len(PARAM_NAMES))
        z_next, y, names, units = self._step(z, w, p, wind_height)
        self.system = SteppedSystem(z, w, p, z_next, y, opts.dt, self._state_names(), self.input_names, PARAM_NAMES,
                                    names, units, name="dp_step")

    def _state_names(self):
        out = list(self.plant.state_names)
        out += [f"obs_{i}" for i in range(self.sizes["observer"])]
        out += ["int_x", "int_y", "int_psi"]
        out += [f"thr_{i}" for i in range(self.sizes["thrusters"])]
        out += ["wind_filtered", "demand_x", "demand_y", "demand_n"]
        return out

    def part(self, z, name):
        a, b = self.offsets[name]
        return z[a:b]

    # --- the step --------------------------------------------------------------------------------
    def _step(self, z, w, p, wind_height):
        import casadi as ca

        opts, plant, thr = self.options, self.plant, self.thrusters
        dt = opts.dt
        xp = self.part(z, "plant")
        xo = self.part(z, "observer")
        zi = self.part(z, "integral")
        xt = self.part(z, "thrusters")
        vf = self.part(z, "wind_filter")[0]
        demand = self.part(z, "demand")
        sn = plant.state_names
        pos = ca.vertcat(xp[sn.index("x")], xp[sn.index("y")], xp[sn.index("psi")])
        u_, v_, r_ = xp[sn.index("u")], xp[sn.index("v")], xp[sn.index("r")]
        psi = pos[2]
        wind_speed, drift_factor = w[0], w[1]
        wf = w[2:5]
        noise = w[6:9]
        n = self.n_thr
        alive = w[9:9 + n]
        current = p[0:2]
        wind_dir, wave_dir = p[2], p[3]
        setpoint = p[4:7]

        # 1. measurement: LF position + WF motion (body-frame displacement rotated to earth) + noise
        c, s = ca.cos(psi), ca.sin(psi)
        y_meas = ca.vertcat(pos[0] + c * wf[0] - s * wf[1] + noise[0], pos[1] + s * wf[0] + c * wf[1] + noise[1],
                            pos[2] + wf[2] + noise[2])
        # velocity relative to the water (for the thrusters) and the delivered thrust of this state
        u_c = current[0] * c + current[1] * s
        v_c = -current[0] * s + current[1] * c
        nu_r = ca.vertcat(u_ - u_c, v_ - v_c, r_)
        tau_thr_prev, _, _ = thr.forces(xt, nu_r, alive)
        # wind: measured speed low-passed for the feed-forward, its load at the measured heading
        a_ff = dt / (opts.feed_forward_time + dt)
        vf_next = vf + a_ff * (wind_speed - vf)
        tau_ff = ca.SX.zeros(3)
        if opts.wind_feed_forward:
            tau_ff = vf_next**2 * self.wind_table.casadi(wind_dir - y_meas[2])
        # 2. observer: known forces = thrust (+ the wind the feed-forward models)
        xo_next = self.observer.step(xo, y_meas, tau_thr_prev + tau_ff, dt)
        if self.observer.state_size:
            est = self.observer.estimates(xo_next)
        else:
            est = {"eta": y_meas, "nu": ca.vertcat(u_, v_, r_), "bias": ca.SX.zeros(3), "wave": ca.SX.zeros(3)}
        # 3. PID + feed-forward
        tau_pid, zi_next = pid_force(self.gains, est["eta"], est["nu"], setpoint, zi, dt)
        tau_req = tau_pid - tau_ff
        if opts.demand_filter_time > 0:
            # the thrusters are not asked to follow the demand's high-frequency jitter (sensor noise through
            # P and D); the lag this adds is small next to the DP's natural periods
            tau_req = demand + dt / (opts.demand_filter_time + dt) * (tau_req - demand)
        # 4. allocation over the thrusters it knows to work (a failure it learns of starts a new loop:
        # the simulator switches loops at that step, so one allocation is built per loop, not two)
        a_cmd, t_cmd, info = thr.allocate(tau_req, opts.known_failed, xt)
        scale = info["scale"]
        # 5. thrusters move at their rates and deliver
        xt_next = thr.actuate(xt, a_cmd, t_cmd, alive, dt)
        tau_thr, T_eff, power = thr.forces(xt_next, nu_r, alive)
        # 6. environment at the heading of the moment
        tau_wind = wind_speed**2 * self.wind_table.casadi(wind_dir - psi)
        tau_drift = ca.SX.zeros(3) if self.drift_table is None else drift_factor * self.drift_table.casadi(wave_dir - psi)
        tau3 = tau_thr + tau_wind + tau_drift
        # roll moment of the thrusters (below the waterline) and of the wind (above it): K = −z·F_y
        K = 0.0
        if plant.ndof == 4:
            K = -ca.mtimes(self._thruster_z(), _lateral(T_eff, xt_next, thr)) + wind_height * tau_wind[1]
        u_in = ca.vertcat(tau3[0], tau3[1], K, tau3[2], 0.0, 0.0)
        f = plant.function()
        xp_next = rk4_step(lambda xx, uu, pp: f(xx, uu, pp), xp, u_in, current, dt)
        z_next = ca.vertcat(xp_next, xo_next, zi_next, xt_next, vf_next, tau_req)

        # outputs at step k
        R = ca.sqrt((pos[0] - setpoint[0]) ** 2 + (pos[1] - setpoint[1]) ** 2)
        psi_err = ca.atan2(ca.sin(psi - setpoint[2]), ca.cos(psi - setpoint[2]))
        tmax = ca.DM([max(r[0], 1e-9) for r in thr.rated])
        util = ca.fabs(T_eff) / tmax
        outputs = [("x", pos[0], "m"), ("y", pos[1], "m"), ("psi", psi, "rad"), ("u", u_, "m/s"), ("v", v_, "m/s"),
                   ("r", r_, "rad/s"), ("R", R, "m"), ("psi_error", psi_err, "rad"),
                   ("x_meas", y_meas[0], "m"), ("y_meas", y_meas[1], "m"), ("psi_meas", y_meas[2], "rad"),
                   ("x_hat", est["eta"][0], "m"), ("y_hat", est["eta"][1], "m"), ("psi_hat", est["eta"][2], "rad"),
                   ("u_hat", est["nu"][0], "m/s"), ("v_hat", est["nu"][1], "m/s"), ("r_hat", est["nu"][2], "rad/s"),
                   ("bias_x", est["bias"][0], "N"), ("bias_y", est["bias"][1], "N"), ("bias_n", est["bias"][2], "N m"),
                   ("X_req", tau_req[0], "N"), ("Y_req", tau_req[1], "N"), ("N_req", tau_req[2], "N m"),
                   ("X_thr", tau_thr[0], "N"), ("Y_thr", tau_thr[1], "N"), ("N_thr", tau_thr[2], "N m"),
                   ("X_wind", tau_wind[0], "N"), ("Y_wind", tau_wind[1], "N"), ("N_wind", tau_wind[2], "N m"),
                   ("X_drift", tau_drift[0], "N"), ("Y_drift", tau_drift[1], "N"), ("N_drift", tau_drift[2], "N m"),
                   ("alloc_scale", scale, "-"), ("power", ca.sum1(power), "W")]
        if plant.ndof == 4:
            outputs.insert(3, ("phi", xp[sn.index("phi")], "rad"))
        for i, name in enumerate(thr.names):
            outputs.append((f"T_{name}", T_eff[i], "N"))
            outputs.append((f"alpha_{name}", xt_next[i], "rad"))
            outputs.append((f"util_{name}", util[i], "-"))
            outputs.append((f"P_{name}", power[i], "W"))
        names = [o[0] for o in outputs]
        units = {o[0]: o[2] for o in outputs}
        y = ca.vertcat(*[o[1] for o in outputs])
        return z_next, y, names, units

    def _thruster_z(self):
        import casadi as ca

        return ca.DM([[getattr(t, "z", None) or 0.0 for t in self.thrusters.layout.thrusters]])

    # --- initial state ---------------------------------------------------------------------------
    def _steady_thrusters(self, tau):
        """Thruster state [α (n), T (n)] delivering ``tau`` (body frame) as the allocation commands it."""
        if getattr(self, "_alloc", None) is None:
            self._alloc = _allocation_function(self.thrusters)
        a, t = self._alloc(np.asarray(tau, float))
        return np.concatenate([np.asarray(a).ravel(), np.asarray(t).ravel()])

    def initial_state(self, setpoint, offset=(0.0, 0.0, 0.0), tau_env=None, wind_speed=0.0, wind_dir_rel=0.0):
        """Augmented state at the set-point (+ ``offset`` [dx, dy, dψ] earth frame), at rest.

        ``tau_env`` (3, body frame at the set-point heading): the mean environmental load; when given,
        the observer's bias, the integral and the thrusters start where they are in steady station
        keeping (a DP system already on station), so the statistics need no long start-up.
        ``wind_speed``, ``wind_dir_rel`` (rad): the mean wind, for the feed-forward's share of the load.
        With an ``offset`` the thrusters start set for the controller's demand there (the DP was on when
        the vessel was displaced), so a decay test starts with the azimuths turned the right way.
        """
        plant, thr = self.plant, self.thrusters
        sp = np.asarray(setpoint, float)
        psi0 = sp[2] + offset[2]
        xp = plant.state(x=sp[0] + offset[0], y=sp[1] + offset[1], psi=psi0)
        eta0 = np.array([xp[plant.index("x")], xp[plant.index("y")], psi0])
        bias0 = None
        zi = np.zeros(3)
        xt = np.asarray(thr.initial_state(), float)
        if tau_env is not None:
            tau_env = np.asarray(tau_env, float)
            c, s = np.cos(sp[2]), np.sin(sp[2])
            ff = np.zeros(3)
            tau_env = np.asarray(tau_env, float)
            if self.options.wind_feed_forward:
                ff = wind_speed**2 * self.wind_table(wind_dir_rel)
            bias0 = np.array([c * (tau_env[0] - ff[0]) - s * (tau_env[1] - ff[1]),
                              s * (tau_env[0] - ff[0]) + c * (tau_env[1] - ff[1]), tau_env[2] - ff[2]])
            with np.errstate(divide="ignore", invalid="ignore"):
                zi = np.where(self.gains.I > 0, (tau_env - ff) / self.gains.I, 0.0)
        c, s = np.cos(psi0), np.sin(psi0)
        e = np.array([c * offset[0] + s * offset[1], -s * offset[0] + c * offset[1], offset[2]])
        demand = -self.gains.P * e - (tau_env if tau_env is not None else 0.0)
        if tau_env is not None or np.any(e != 0):
            xt = self._steady_thrusters(demand)
        xo = self.observer.initial_state(eta0, bias0=bias0)
        return np.concatenate([xp, xo, zi, xt, [wind_speed], demand])


def _allocation_function(thr):
    import casadi as ca

    tau = ca.SX.sym("tau", 3)
    a, t, _ = thr.allocate(tau, frozenset())
    return ca.Function("alloc", [tau], [a, t])


def _horizontal(D, plant):
    """3x3 surge-sway-yaw block of a plant-sized matrix."""
    idx = [0, 1, 2] if plant.ndof == 3 else [0, 1, 3]
    return np.asarray(D)[np.ix_(idx, idx)]


def _lateral(T_eff, xt, thr):
    """Lateral force of each thruster (SX(n)): T·sin α of its actual azimuth."""
    import casadi as ca

    return ca.vertcat(*[T_eff[i] * ca.sin(xt[i]) for i in range(thr.n)])

"""The winch-only closed loop as one compiled step (the AHP-K paper's Active mode, or its winches braked).

Each step of length dt, with the rig's plant state x_k and the winch state [L_k, L̇_k]:

1. the winches measure their line tensions T_k at (η_k, L_k);
2. the controller commands pay-out speeds: mode "active" — the paper's eqs. 9–12 with constant-tension
   lee winches; mode "brake" — every winch holds the brake tension (the DP mode's winches);
3. the winches move within their limits to [L_{k+1}, L̇_{k+1}];
4. the plant is integrated over dt (RK4) with the line loads evaluated at every stage (the ropes are
   stiff springs: holding their load over a step would pump energy into the moored oscillation) at
   the mid-step lengths (L_k + L_{k+1})/2, plus the external load w_k held over the step.

Per-step inputs w = [F_n, F_e, N] (N, N, N·m): an external load on the rig in the earth frame (wind,
drift, a test push), turned into the body frame at the heading of the step start.  Parameters
p = [current_x, current_y, sp_x, sp_y]: the current (m/s, north, east) and the set-point (m).  The
study composes its own loops (thruster, weather) from the same builders; this one is the reference
for the mooring physics alone and for the cost of one mooring step.
"""
from __future__ import annotations

import numpy as np

from shipid.mooring.lines import MooringLines
from shipid.mooring.winch_control import WinchGains, active_mode_commands, brake_commands, default_winch_gains
from shipid.mooring.winches import winch_state, winch_step
from shipid.simulate.engine import SteppedSystem
from shipid.simulate.integrators import rk4_step

__all__ = ["MooringLoop", "MODES", "PARAM_NAMES", "INPUT_NAMES"]

MODES = ("active", "brake")
PARAM_NAMES = ("current_x", "current_y", "sp_x", "sp_y")
INPUT_NAMES = ("F_n_ext", "F_e_ext", "N_ext")


class MooringLoop:
    """plant : a 3-DOF :class:`shipid.simulate.Plant` or :class:`~shipid.simulate.LinearPlant`;
    lines : :class:`MooringLines` (default: the study's layout); gains : :class:`WinchGains` (default:
    :func:`default_winch_gains` for the plant's surge/sway mass); mode : "active" | "brake"; dt (s)."""

    def __init__(self, plant, lines: MooringLines | None = None, gains: WinchGains | None = None, mode: str = "active",
                 dt: float = 0.1, compile: str = "auto"):
        import casadi as ca

        if mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}")
        if getattr(plant, "ndof", 3) != 3:
            raise ValueError("the mooring loop needs a 3-DOF plant (surge, sway, yaw)")
        self.plant = plant
        self.lines = lines or MooringLines()
        M = plant.horizontal_mass
        self.gains = gains or default_winch_gains(self.lines, mass=0.5 * float(M[0, 0] + M[1, 1]))
        self.mode = mode
        self.dt = float(dt)
        n = self.lines.n
        self.n = n
        self.state_names = (tuple(plant.state_names) + tuple(f"L_{i}" for i in range(n))
                            + tuple(f"Ldot_{i}" for i in range(n)) + ("int_n", "int_e"))
        z = ca.SX.sym("z", len(self.state_names))
        w = ca.SX.sym("w", len(INPUT_NAMES))
        p = ca.SX.sym("p", len(PARAM_NAMES))
        z_next, y, names, units = self._step(z, w, p)
        self.output_units = units
        self.system = SteppedSystem(z, w, p, z_next, y, self.dt, self.state_names, INPUT_NAMES, PARAM_NAMES, names,
                                    units, name=f"mooring_{mode}_step", compile=compile)

    def _step(self, z, w, p):
        import casadi as ca

        n, dt, lines, plant = self.n, self.dt, self.lines, self.plant
        sn = plant.state_names
        xp = z[0:6]
        wst = z[6:6 + 2 * n]
        zi = z[6 + 2 * n:8 + 2 * n]
        eta = ca.vertcat(xp[sn.index("x")], xp[sn.index("y")], xp[sn.index("psi")])
        nu = ca.vertcat(xp[sn.index("u")], xp[sn.index("v")], xp[sn.index("r")])
        L = wst[:n]
        tau_m, T = lines.line_loads(eta, L)
        if self.mode == "active":
            cmd, zi_next, info = active_mode_commands(self.gains, lines, eta, nu, p[2:4], T, zi, dt)
            active = info["active_mask"]
        else:
            cmd, zi_next, active = brake_commands(lines.layout, self.gains, T), 0.0 * zi, ca.SX.zeros(n)
        wst_next = winch_step(wst, cmd, T, dt, lines.layout.winch)
        L_mid = 0.5 * (L + wst_next[:n])
        c, s = ca.cos(eta[2]), ca.sin(eta[2])
        X_ext, Y_ext = c * w[0] + s * w[1], -s * w[0] + c * w[1]
        f = plant.function()
        ix, iy, ipsi = sn.index("x"), sn.index("y"), sn.index("psi")

        def rhs(xx, uu, pp):
            tau, _ = lines.line_loads(ca.vertcat(xx[ix], xx[iy], xx[ipsi]), L_mid)
            return f(xx, ca.vertcat(uu[0] + tau[0], uu[1] + tau[1], 0.0, uu[2] + tau[2], 0.0, 0.0), pp)

        xp_next = rk4_step(rhs, xp, ca.vertcat(X_ext, Y_ext, w[2]), p[0:2], dt)
        z_next = ca.vertcat(xp_next, wst_next, zi_next)
        R = ca.sqrt((eta[0] - p[2]) ** 2 + (eta[1] - p[3]) ** 2)
        outputs = [("x", eta[0], "m"), ("y", eta[1], "m"), ("psi", eta[2], "rad"), ("u", nu[0], "m/s"),
                   ("v", nu[1], "m/s"), ("r", nu[2], "rad/s"), ("R", R, "m"),
                   ("X_moor", tau_m[0], "N"), ("Y_moor", tau_m[1], "N"), ("N_moor", tau_m[2], "N m")]
        for i in range(n):
            outputs += [(f"T_{i}", T[i], "N"), (f"L_{i}", L[i], "m"), (f"Ldot_{i}", wst[n + i], "m/s"),
                        (f"cmd_{i}", cmd[i], "m/s"), (f"active_{i}", active[i], "-")]
        names = [o[0] for o in outputs]
        return z_next, ca.vertcat(*[o[1] for o in outputs]), names, {o[0]: o[2] for o in outputs}

    def initial_state(self, eta0=(0.0, 0.0, 0.0), lengths=None) -> np.ndarray:
        """Rig at rest at ``eta0`` [x_n, y_n, ψ], winches at rest with ``lengths`` (default: the
        pretension there), no integral."""
        eta0 = np.asarray(eta0, float)
        L = self.lines.initial_lengths(eta0) if lengths is None else np.asarray(lengths, float)
        xp = self.plant.state(x=eta0[0], y=eta0[1], psi=eta0[2])
        return np.concatenate([xp, winch_state(L), np.zeros(2)])

    def simulate(self, duration: float, x0=None, force=(0.0, 0.0, 0.0), setpoint=(0.0, 0.0), current=(0.0, 0.0),
                 chunk: int = 6000):
        """Run ``duration`` s from ``x0`` (default: at rest at the set-point) under a constant earth-frame
        external load ``force`` [F_n, F_e, N]: a :class:`~shipid.simulate.SimulationResult`."""
        if x0 is None:
            x0 = self.initial_state((setpoint[0], setpoint[1], 0.0))
        params = np.array([current[0], current[1], setpoint[0], setpoint[1]], float)
        n_steps = int(round(duration / self.dt))
        settings = {"mode": self.mode, "dt": self.dt, "gains": self.gains.to_dict(), "layout": self.lines.layout.to_dict()}
        return self.system.simulate(x0, n_steps, inputs=np.asarray(force, float), params=params, chunk=chunk,
                                    settings=settings)

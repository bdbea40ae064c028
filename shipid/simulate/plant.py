"""The plant every time-domain simulation integrates: ν̇ = f(t, x, u, params) from a vessel file.

Equations of motion (body frame at the vessel's reference point, x forward, y to starboard, z down):

    M_RB ν̇ + C_RB(ν) ν = τ_H(ν_r, ν̇_r, φ, δ, T) + τ_ext,        ν_r = ν − ν_c

τ_H is the identified hydrodynamic model of the vessel file, evaluated at the velocity relative to
the water.  It is linear in the accelerations, τ_H(ν_r, ν̇_r) = τ_H(ν_r, 0) − M_A ν̇_r, so with a
current that is uniform and constant in the earth frame (ν̇_c = [r v_c, −r u_c, 0, 0] in the body
frame) the system is solved as

    (M_RB + M_A) ν̇ = τ_H(ν_r, 0, φ, δ, T) + M_A ν̇_c − C_RB(ν) ν + τ_ext.

M_A = −∂τ_H/∂ν̇ is read off the model itself (exact, one evaluation per unit acceleration).  A vessel
whose M_RB + M_A is not positive definite is refused: it would accelerate the wrong way.

State (earth frame NED positions, body velocities)
    4 DOF: x = [u, v, p, r, x_n, y_n, φ, ψ]      3 DOF: x = [u, v, r, x_n, y_n, ψ]
Inputs
    u = [X_ext, Y_ext, K_ext, N_ext, δ, T]: external force (N, N·m, body frame; K ignored in 3 DOF),
    rudder angle δ (rad), propeller thrust T (N) for models with a thrust term.
Parameters
    params = [V_cx, V_cy]: velocity of the water in the earth frame (m/s, towards north and east).

Kinematics: ẋ_n = u cos ψ − v cos φ sin ψ, ẏ_n = u sin ψ + v cos φ cos ψ, φ̇ = p, ψ̇ = r cos φ.
Simplification: the current is resolved in the horizontal plane only (its heel component is neglected).

The right-hand side is built once as a casadi SX expression: every user (manoeuvres, DP, mooring)
closes its own loop around it and compiles one step function (see :mod:`shipid.simulate.engine`).
"""
from __future__ import annotations

import numpy as np

from shipid.errors import VesselFileError
from shipid.kinetics import inertial_force, rigid_body_inertia_matrix

__all__ = ["Plant", "added_mass_matrix_of", "current_velocity_earth", "STATE_NAMES", "INPUT_NAMES", "PARAM_NAMES"]

STATE_NAMES = {4: ("u", "v", "p", "r", "x", "y", "phi", "psi"), 3: ("u", "v", "r", "x", "y", "psi")}
INPUT_NAMES = ("X_ext", "Y_ext", "K_ext", "N_ext", "delta", "thrust")
PARAM_NAMES = ("current_x", "current_y")
STATE_UNITS = {"u": "m/s", "v": "m/s", "p": "rad/s", "r": "rad/s", "x": "m", "y": "m", "phi": "rad", "psi": "rad"}
_DOF4 = (0, 1, 2, 3)
_DOF3 = (0, 1, 3)


def added_mass_matrix_of(vessel, nu) -> np.ndarray:
    """4x4 M_A = −∂τ_H/∂ν̇ of the vessel's model at the state ``nu`` (exact: τ_H is linear in ν̇)."""
    base = vessel.forces(nu)
    M = np.zeros((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = 1.0
        M[:, j] = -(vessel.forces(nu, nudot=e) - base)
    return M


def current_velocity_earth(speed: float, direction_from: float) -> np.ndarray:
    """[V_x, V_y] (m/s, north and east) of a current of ``speed`` coming FROM the earth-frame
    direction ``direction_from`` (rad, clockwise from north): the water moves the other way."""
    return -float(speed) * np.array([np.cos(direction_from), np.sin(direction_from)])


class Plant:
    """ν̇ = f(t, x, u, params) of a vessel file, symbolic (casadi) and numeric (python-control style).

    Parameters
    ----------
    vessel : :class:`shipid.vessel.Vessel`.
    roll : integrate roll (4 DOF); default when the vessel's model has a K equation.
    source : the vessel file's path, for error messages.
    """

    def __init__(self, vessel, roll: bool | None = None, source=None):
        import casadi as ca

        self.vessel = vessel
        self.source = source
        has_roll = "K" in vessel.dofs
        self.roll = has_roll if roll is None else bool(roll) and has_roll
        self.ndof = 4 if self.roll else 3
        self.state_names = STATE_NAMES[self.ndof]
        self.input_names = INPUT_NAMES
        self.param_names = PARAM_NAMES
        part = vessel.particulars
        self.M_rb6 = rigid_body_inertia_matrix(part.mass, part.Ix, part.Iz, part.xG, part.zG)
        idx = (0, 1, 3, 5)
        self.M_rb = self.M_rb6[np.ix_(idx, idx)]
        # τ_H is linear in ν̇ with speed-independent M_A for both model kinds; a prime (Taylor) model
        # cannot be evaluated at rest, so it is read at the service speed
        U_ref = 0.0 if vessel.valid_at_low_speed else float(part.U0)
        self.M_A = added_mass_matrix_of(vessel, np.array([U_ref, 0.0, 0.0, 0.0]))
        dofs = _DOF4 if self.roll else _DOF3
        self.dof_index = dofs
        self.M = (self.M_rb + self.M_A)[np.ix_(dofs, dofs)]
        self._check_mass_matrix()
        self.M_inv = np.linalg.inv(self.M)
        self._tau_H = vessel.to_casadi()
        x = ca.SX.sym("x", len(self.state_names))
        u = ca.SX.sym("u", len(INPUT_NAMES))
        p = ca.SX.sym("p", len(PARAM_NAMES))
        self._f = ca.Function("plant", [x, u, p], [self.rhs(x, u, p)], ["x", "u", "p"], ["xdot"])

    # --- checks ----------------------------------------------------------------------------------
    def _check_mass_matrix(self):
        names = ("surge", "sway", "roll", "yaw")
        dof_names = [names[i] for i in self.dof_index]
        sym = 0.5 * (self.M + self.M.T)
        eig = np.linalg.eigvalsh(sym)
        scale = np.sqrt(np.outer(np.abs(np.diag(sym)), np.abs(np.diag(sym)))) + 1e-300
        if not np.all(np.isfinite(self.M)) or eig.min() <= 1e-9 * np.abs(np.diag(sym)).max():
            diag_A = np.diag(self.M_A[np.ix_(self.dof_index, self.dof_index)])
            bad = [f"{n}: M_RB {self.M_rb[i, i]:.4g} + M_A {a:.4g}" for n, i, a in zip(dof_names, self.dof_index, diag_A)
                   if self.M_rb[i, i] + a <= 0]
            detail = "; ".join(bad) if bad else f"smallest eigenvalue {eig.min():.4g} (couplings too large: " \
                f"largest normalised off-diagonal {np.max(np.abs(sym - np.diag(np.diag(sym))) / scale):.3g})"
            raise VesselFileError(
                f"the mass matrix M_RB + M_A is not positive definite ({detail}): the vessel would accelerate "
                "against the force pushing it, so it cannot be simulated",
                file=self.source, column="coefficients (added mass: Xudot, Yvdot, Yrdot, Nrdot, ...)",
                expected="added-mass derivatives that make M_RB + M_A positive definite (Xudot, Yvdot, Nrdot < 0 "
                         "for a real hull; refit with --estimator constrained, or --fix them)")

    # --- the equations ---------------------------------------------------------------------------
    def rhs(self, x, u, p):
        """ẋ as a casadi expression of the state ``x``, inputs ``u`` and parameters ``p`` (SX)."""
        import casadi as ca

        if self.roll:
            uu, vv, pp, rr, _, _, phi, psi = (x[i] for i in range(8))
        else:
            uu, vv, rr, _, _, psi = (x[i] for i in range(6))
            pp, phi = 0.0, 0.0
        c, s = ca.cos(psi), ca.sin(psi)
        u_c = p[0] * c + p[1] * s
        v_c = -p[0] * s + p[1] * c
        nu_r = ca.vertcat(uu - u_c, vv - v_c, pp, rr)
        tau = self._tau_H(nu_r, ca.SX.zeros(4), phi, u[4], u[5])
        rhs = []
        coriolis = inertial_force(self.M_rb6, uu, vv, pp, rr, 0.0, 0.0, 0.0, 0.0)
        nudot_c = (rr * v_c, -rr * u_c, 0.0, 0.0)
        for i in self.dof_index:
            added = sum(self.M_A[i, j] * nudot_c[j] for j in (0, 1) if self.M_A[i, j] != 0.0)
            rhs.append(tau[i] + added - coriolis[i] + u[i])
        nudot = ca.mtimes(ca.DM(self.M_inv), ca.vertcat(*rhs))
        cphi = ca.cos(phi) if self.roll else 1.0
        xdot_n = uu * c - vv * cphi * s
        ydot_n = uu * s + vv * cphi * c
        if self.roll:
            return ca.vertcat(nudot, xdot_n, ydot_n, pp, rr * cphi)
        return ca.vertcat(nudot, xdot_n, ydot_n, rr)

    def function(self):
        """The casadi Function ``plant(x, u, p) -> xdot``."""
        return self._f

    def updfcn(self, t, x, u, params=None) -> np.ndarray:
        """python-control style ``updfcn(t, x, u, params)`` -> ẋ (numpy); ``params`` is [V_cx, V_cy]
        or a dict with ``current`` (default: no current)."""
        if params is None:
            params = (0.0, 0.0)
        elif isinstance(params, dict):
            params = params.get("current", (0.0, 0.0))
        u = np.zeros(len(INPUT_NAMES)) if u is None else np.asarray(u, float)
        return np.asarray(self._f(np.asarray(x, float), u, np.asarray(params, float))).ravel()

    # --- helpers for users -----------------------------------------------------------------------
    def state(self, u=0.0, v=0.0, p=0.0, r=0.0, x=0.0, y=0.0, phi=0.0, psi=0.0) -> np.ndarray:
        """A state vector from named values (roll entries dropped in 3 DOF)."""
        values = {"u": u, "v": v, "p": p, "r": r, "x": x, "y": y, "phi": phi, "psi": psi}
        return np.array([float(values[n]) for n in self.state_names])

    def index(self, name: str) -> int:
        return self.state_names.index(name)

    def linear_damping(self, nu=None) -> np.ndarray:
        """D = −∂τ_H/∂ν (ndof × ndof, SI) at ``nu`` (default: at rest): the linearised hydrodynamic
        damping (for tuning and for checking decay tests)."""
        import casadi as ca

        nu0 = np.zeros(4) if nu is None else np.asarray(nu, float)
        sym = ca.SX.sym("nu", 4)
        tau = self._tau_H(sym, ca.SX.zeros(4), 0.0, 0.0, 0.0)
        J = np.asarray(ca.Function("J", [sym], [ca.jacobian(tau, sym)])(nu0))
        return -J[np.ix_(self.dof_index, self.dof_index)]

    @property
    def horizontal_mass(self) -> np.ndarray:
        """3x3 surge-sway-yaw block of M_RB + M_A (kg, kg m, kg m²)."""
        M = self.M_rb + self.M_A
        return M[np.ix_(_DOF3, _DOF3)]


class LinearPlant:
    """A linear low-speed 3-DOF plant M ν̇ + D ν_r = τ (Fossen 2021 §7.5 DP model, no Coriolis terms),
    with the same state, inputs and parameters as :class:`Plant` in 3 DOF: for published DP benchmark
    vessels given as matrices (e.g. Fossen's supply vessel) rather than as a vessel file.

    M, D : 3x3 surge-sway-yaw mass (rigid body + added) and linear damping matrices (SI).
    """

    ndof = 3
    roll = False
    dof_index = _DOF3

    def __init__(self, M, D, name: str = "linear DP model"):
        import casadi as ca

        self.name = name
        self.M = np.asarray(M, float)
        self.D = np.asarray(D, float)
        if self.M.shape != (3, 3) or self.D.shape != (3, 3):
            raise ValueError("M and D must be 3x3 (surge, sway, yaw)")
        if np.linalg.eigvalsh(0.5 * (self.M + self.M.T)).min() <= 0:
            raise ValueError("the mass matrix M is not positive definite")
        self.M_inv = np.linalg.inv(self.M)
        self.state_names = STATE_NAMES[3]
        self.input_names = INPUT_NAMES
        self.param_names = PARAM_NAMES
        x = ca.SX.sym("x", 6)
        u = ca.SX.sym("u", len(INPUT_NAMES))
        p = ca.SX.sym("p", len(PARAM_NAMES))
        self._f = ca.Function("linear_plant", [x, u, p], [self.rhs(x, u, p)], ["x", "u", "p"], ["xdot"])

    def rhs(self, x, u, p):
        import casadi as ca

        uu, vv, rr, psi = x[0], x[1], x[2], x[5]
        c, s = ca.cos(psi), ca.sin(psi)
        nu_r = ca.vertcat(uu - (p[0] * c + p[1] * s), vv - (-p[0] * s + p[1] * c), rr)
        tau = ca.vertcat(u[0], u[1], u[3])
        nudot = ca.mtimes(ca.DM(self.M_inv), tau - ca.mtimes(ca.DM(self.D), nu_r))
        return ca.vertcat(nudot, uu * c - vv * s, uu * s + vv * c, rr)

    function = Plant.function
    updfcn = Plant.updfcn
    state = Plant.state
    index = Plant.index

    def linear_damping(self, nu=None) -> np.ndarray:
        return self.D.copy()

    @property
    def horizontal_mass(self) -> np.ndarray:
        return self.M.copy()

"""The DP controller: a PID on the observer's low-frequency estimate, with optional wind feed-forward.

Serraris (2009) eq. (9), in the body frame at the estimated heading ψ̂:

    τ_req = −P e − D ν̂ − I ∫ e dt − τ̂_wind,       e = [Rᵀ(ψ̂)(η̂_xy − η_sp,xy), wrap(ψ̂ − ψ_sp)]

Rules of thumb (eqs. 10–11) give the default gains per DOF:
    P = F_max / (f_P · R_max)           f_P = 0.5–0.7 (default 0.6): the maximum available force F_max
                                        is reached at 50–70 % of the allowed excursion R_max
    D = f_D · D_crit, D_crit = 2 √((M + a) P)      f_D = 0.5–0.7 (default 0.6)
    T_P = 2π √((M + a)/P)               the natural period of the DP system (eq. 12)
    I = P · ω_n / 10                    (ω_n = 2π/T_P; a slow integral, as in Fossen's DP designs;
                                        the paper notes I is often zero in basins: ``integral=False``)
The integral is clamped so that I ∫e never asks more than F_max (anti-windup).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["PIDGains", "rule_of_thumb_gains", "pid_force", "DOF_NAMES"]

DOF_NAMES = ("surge", "sway", "yaw")


@dataclass
class PIDGains:
    """Diagonal gains: P (N/m, N/m, N·m/rad), D (N·s/m, …), I (N/(m·s), …); F_max (N, N, N·m)."""

    P: np.ndarray
    D: np.ndarray
    I: np.ndarray
    F_max: np.ndarray
    mass: np.ndarray                         # M + a per DOF (kg, kg, kg·m²)
    notes: dict = field(default_factory=dict)

    @property
    def natural_period(self) -> np.ndarray:
        """T_P = 2π √((M + a)/P) (s), eq. (12)."""
        return 2 * np.pi * np.sqrt(self.mass / self.P)

    @property
    def damping_ratio(self) -> np.ndarray:
        """D / D_crit of the controller alone (the hull's own damping adds to it)."""
        return self.D / (2 * np.sqrt(self.mass * self.P))

    def to_dict(self) -> dict:
        return {"P": self.P.tolist(), "D": self.D.tolist(), "I": self.I.tolist(), "F_max": self.F_max.tolist(),
                "mass": self.mass.tolist(), "natural_period_s": self.natural_period.tolist(),
                "damping_ratio": self.damping_ratio.tolist(), **self.notes}


def rule_of_thumb_gains(mass, F_max, excursion: float = 10.0, heading_excursion: float = np.deg2rad(5.0),
                        stiffness_fraction: float = 0.6, damping_fraction: float = 0.6, integral: bool = True,
                        P=None, D=None, I=None) -> PIDGains:
    """Gains from Serraris (2009) eqs. (10)–(11).

    mass : (M + a) per DOF (3,); F_max : the largest force (N, N) and moment (N·m) the thrusters can
    deliver in each DOF alone (3,); excursion : allowed horizontal excursion R_max (m);
    heading_excursion : allowed heading excursion (rad).  Explicit ``P``, ``D``, ``I`` (3,) override.
    """
    mass = np.asarray(mass, float)
    F_max = np.asarray(F_max, float)
    if not (0.0 < stiffness_fraction <= 1.0 and 0.0 <= damping_fraction <= 2.0):
        raise ValueError("stiffness fraction must be in (0, 1] and damping fraction in [0, 2]")
    limits = np.array([excursion, excursion, heading_excursion], float)
    P_rule = F_max / (stiffness_fraction * limits)
    P_ = P_rule if P is None else np.asarray(P, float)
    D_ = damping_fraction * 2 * np.sqrt(mass * P_) if D is None else np.asarray(D, float)
    omega_n = np.sqrt(P_ / mass)
    I_ = (P_ * omega_n / 10.0 if integral else np.zeros(3)) if I is None else np.asarray(I, float)
    notes = {"rule": "Serraris (2009) eqs. (10)-(11)", "excursion_m": float(excursion),
             "heading_excursion_deg": float(np.rad2deg(heading_excursion)), "stiffness_fraction": stiffness_fraction,
             "damping_fraction": damping_fraction, "integral": bool(np.any(I_ > 0))}
    return PIDGains(P_, D_, I_, F_max, mass, notes)


def _wrap(a):
    import casadi as ca

    return ca.atan2(ca.sin(a), ca.cos(a))


def pid_force(gains: PIDGains, eta_hat, nu_hat, setpoint, integral_state, dt):
    """(τ_req SX(3), next integral state SX(3)) of the PID (casadi expressions).

    eta_hat (3): estimated [x_n, y_n, ψ]; nu_hat (3): [u, v, r]; setpoint (3): [x_sp, y_sp, ψ_sp];
    integral_state (3): ∫e dt (m·s, m·s, rad·s), clamped so that |I ∫e| ≤ F_max.
    """
    import casadi as ca

    c, s = ca.cos(eta_hat[2]), ca.sin(eta_hat[2])
    dx, dy = eta_hat[0] - setpoint[0], eta_hat[1] - setpoint[1]
    e = ca.vertcat(c * dx + s * dy, -s * dx + c * dy, _wrap(eta_hat[2] - setpoint[2]))
    z_next = []
    for k in range(3):
        zk = integral_state[k] + e[k] * dt
        if gains.I[k] > 0:
            lim = gains.F_max[k] / gains.I[k]
            zk = ca.fmin(ca.fmax(zk, -lim), lim)
        else:
            zk = 0.0 * zk
        z_next.append(zk)
    z_next = ca.vertcat(*z_next)
    tau = ca.vertcat(*[-gains.P[k] * e[k] - gains.D[k] * nu_hat[k] - gains.I[k] * z_next[k] for k in range(3)])
    return tau, z_next

"""DP observers: the Fossen–Strand passive nonlinear observer and an extended Kalman filter.

Both estimate, from the measured position and heading y = [x_n, y_n, ψ] (earth frame, m, m, rad) and
the known thrust τ (body frame, N, N, N·m), the low-frequency (LF) position and heading η̂, the body
velocities ν̂ = [u, v, r], a slowly varying bias force b̂ (earth frame: current, mean wave drift,
unmodelled wind) and the wave-frequency (WF) motion ξ̂, so that the controller sees the LF motion
only (Fossen & Strand 1999; Fossen 2011 ch. 11; Serraris 2009's "Kalman filter" role):

    ξ̇ = A_w ξ,  A_w = [[0, I], [−Ω², −2ΛΩ]],  η_w = C_w ξ = ξ₂         (2nd-order WF model per DOF)
    η̇ = R(ψ) ν,   ḃ = −T_b⁻¹ b,   M ν̇ = −D ν + R(ψ)ᵀ b + τ,   y = η + η_w (+ noise)

Passive observer (output injection with ỹ = y − η̂ − ξ̂₂, heading error wrapped to ±π):
    ξ̂̇ = A_w ξ̂ + K1 ỹ,  η̂̇ = R(y_ψ) ν̂ + K2 ỹ,  b̂̇ = −T_b⁻¹ b̂ + K3 ỹ,
    M ν̂̇ = −D ν̂ + R(y_ψ)ᵀ b̂ + τ + R(y_ψ)ᵀ K4 ỹ
with the notch gain rule K1 = [diag(−2(ζ_n − λ) ω_c/ω0); diag(2 ω0 (ζ_n − λ))], K2 = diag(ω_c),
K4 = diag(M)·ω_4² and K3 = K4/T_3, chosen so that 1/T_b < 1/T_3 < ω0 < ω_c (the passivity conditions).

EKF: the same model with process noise on ξ, b and ν, discretised by RK4 with its Jacobian, Joseph-form
update.  State and covariance are part of the compiled step (225 covariance entries).

Both are casadi expression builders: ``step(state, y, tau, dt) -> new state`` on SX symbols.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shipid.simulate.integrators import rk4_step

__all__ = ["ObserverSettings", "PassiveObserver", "ExtendedKalmanFilter", "NoObserver", "make_observer", "N_OBS"]

N_OBS = 15  # ξ (6), η (3), b (3), ν (3)


@dataclass
class ObserverSettings:
    """Tuning shared by both observers (defaults after Fossen & Strand 1999 and MSS ExPassiveObs).

    wave_frequency : ω0 (rad/s), the WF model's peak frequency (2π/Tp of the sea state).
    wave_damping : λ of the WF model.  notch_damping : ζ_n of the notch.
    cutoff_ratio : ω_c/ω0 (> 1).  bias_time : T_b (s).
    velocity_frequency : ω_4 (rad/s) of K4 = diag(M) ω_4² (LF observer bandwidth, below ω0).
    bias_gain_time : T_3 (s), K3 = K4/T_3 (1/T_b < 1/T_3 < ω0).
    EKF: position_noise (m), heading_noise (rad) measurement σ; bias_noise (N/√s), wave_noise, velocity_noise.
    """

    wave_frequency: float = 0.8
    wave_damping: float = 0.1
    notch_damping: float = 1.0
    cutoff_ratio: float = 1.1
    bias_time: float = 1000.0
    velocity_frequency: float = 0.1
    bias_gain_time: float = 10.0
    position_noise: float = 0.3
    heading_noise: float = np.deg2rad(0.1)
    bias_noise: float = 0.0           # N/√s for surge and sway; 0: 2e-4·(M + a)_sway (see ExtendedKalmanFilter)
    wave_noise: float = 0.5
    velocity_noise: float = 1e-3

    def check(self):
        if not (self.wave_frequency > 0 and self.cutoff_ratio > 1 and self.bias_time > 0 and self.bias_gain_time > 0):
            raise ValueError("observer: need ω0 > 0, ω_c/ω0 > 1, T_b > 0, T_3 > 0")
        if not 1.0 / self.bias_time < 1.0 / self.bias_gain_time < self.wave_frequency:
            raise ValueError("observer: the passivity conditions need 1/T_b < 1/T_3 < ω0")


def _initial_estimate(eta0, nu0=None, bias0=None) -> np.ndarray:
    """[ξ (6) = 0, η̂ = eta0, b̂ = bias0 or 0, ν̂ = nu0 or 0]."""
    x = np.zeros(N_OBS)
    x[6:9] = eta0
    if nu0 is not None:
        x[12:15] = nu0
    if bias0 is not None:
        x[9:12] = bias0
    return x


def _rot(psi):
    import casadi as ca

    c, s = ca.cos(psi), ca.sin(psi)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def _wrap(a):
    import casadi as ca

    return ca.atan2(ca.sin(a), ca.cos(a))


class _Model:
    """The observer model's pieces: M, D (3x3 surge-sway-yaw), WF model matrices."""

    def __init__(self, M, D, settings: ObserverSettings):
        settings.check()
        self.settings = settings
        self.M = np.asarray(M, float)
        self.D = np.asarray(D, float)
        self.M_inv = np.linalg.inv(self.M)
        w0, lam = settings.wave_frequency, settings.wave_damping
        self.A_w = np.block([[np.zeros((3, 3)), np.eye(3)], [-w0**2 * np.eye(3), -2 * lam * w0 * np.eye(3)]])

    def deriv(self, x, y, tau, injection):
        """ẋ of the model with output injection ``injection(ytilde) -> (k1 (6), k2, k3, k4)`` (or None)."""
        import casadi as ca

        xi, eta, b, nu = x[0:6], x[6:9], x[9:12], x[12:15]
        R = _rot(y[2] if injection is not None else eta[2])
        dxi = ca.mtimes(ca.DM(self.A_w), xi)
        deta = ca.mtimes(R, nu)
        db = -b / self.settings.bias_time
        force = -ca.mtimes(ca.DM(self.D), nu) + ca.mtimes(R.T, b) + tau
        if injection is not None:
            yt = ca.vertcat(y[0] - eta[0] - xi[3], y[1] - eta[1] - xi[4], _wrap(y[2] - eta[2] - xi[5]))
            k1, k2, k3, k4 = injection(yt)
            dxi, deta, db = dxi + k1, deta + k2, db + k3
            force = force + ca.mtimes(R.T, k4)
        dnu = ca.mtimes(ca.DM(self.M_inv), force)
        return ca.vertcat(dxi, deta, db, dnu)


class PassiveObserver:
    """Fossen–Strand passive nonlinear observer; state [ξ (6), η̂ (3), b̂ (3), ν̂ (3)]."""

    kind = "passive"

    def __init__(self, M, D, settings: ObserverSettings | None = None):
        self.settings = settings or ObserverSettings()
        self.model = _Model(M, D, self.settings)
        s = self.settings
        w0, wc = s.wave_frequency, s.cutoff_ratio * s.wave_frequency
        dz = s.notch_damping - s.wave_damping
        self.K1 = np.vstack([np.diag([-2 * dz * wc / w0] * 3), np.diag([2 * w0 * dz] * 3)])
        self.K2 = np.diag([wc] * 3)
        self.K4 = np.diag(np.diag(self.model.M)) * s.velocity_frequency**2
        self.K3 = self.K4 / s.bias_gain_time
        self.state_size = N_OBS

    def initial_state(self, eta0, nu0=None, bias0=None) -> np.ndarray:
        return _initial_estimate(eta0, nu0, bias0)

    def step(self, x, y, tau, dt):
        """Next state after ``dt`` (s) with measurement y and known thrust τ held (RK4)."""
        import casadi as ca

        K1, K2, K3, K4 = (ca.DM(k) for k in (self.K1, self.K2, self.K3, self.K4))

        def injection(yt):
            return ca.mtimes(K1, yt), ca.mtimes(K2, yt), ca.mtimes(K3, yt), ca.mtimes(K4, yt)

        return rk4_step(lambda xx, yy, tt: self.model.deriv(xx, yy, tt, injection), x, y, tau, dt)

    @staticmethod
    def estimates(x) -> dict:
        return {"eta": x[6:9], "bias": x[9:12], "nu": x[12:15], "wave": x[3:6]}


class ExtendedKalmanFilter:
    """Discrete EKF on the same 15-state model; state [x̂ (15), P (15×15, column-major)]."""

    kind = "ekf"

    def __init__(self, M, D, settings: ObserverSettings | None = None):
        self.settings = settings or ObserverSettings()
        self.model = _Model(M, D, self.settings)
        s = self.settings
        m = np.diag(self.model.M)
        # yaw is scaled by the radius of gyration r_g = √(I_z/m): a moment is a force times ~r_g and a
        # heading a displacement over ~r_g, so one tuning fits every DOF of a vessel of any size
        r_g = float(np.sqrt(m[2] / m[1]))
        arm = np.array([1.0, 1.0, r_g])
        # bias random walk of 2e-4·m per √s: b̂ follows a change of the mean load (~5 % of the available
        # thrust over 100 s for a typical DP vessel) without chasing the slowly varying drift
        q_b = s.bias_noise * arm if s.bias_noise > 0 else 2e-4 * m[1] * arm
        q_w = s.wave_noise / arm
        q = np.concatenate([np.zeros(3), q_w, np.zeros(3), q_b, s.velocity_noise / arm])
        self.Q = np.diag(q**2)
        self.Rm = np.diag([s.position_noise**2, s.position_noise**2, s.heading_noise**2])
        self.H = np.zeros((3, N_OBS))
        self.H[:, 6:9] = np.eye(3)
        self.H[:, 3:6] = np.eye(3)
        self.state_size = N_OBS + N_OBS * N_OBS

    def initial_state(self, eta0, nu0=None, bias0=None, p0=None) -> np.ndarray:
        x = _initial_estimate(eta0, nu0, bias0)
        if p0 is None:
            m = np.diag(self.model.M)
            r_g = float(np.sqrt(m[2] / m[1]))
            arm = np.array([1.0, 1.0, r_g])
            p0 = np.diag(np.concatenate([np.full(3, 1.0), 1.0 / arm**2, 1.0 / arm**2, (1e-3 * m[1] * arm) ** 2,
                                         0.01 / arm**2]))
        return np.concatenate([x, np.asarray(p0, float).ravel(order="F")])

    def step(self, z, y, tau, dt):
        import casadi as ca

        x = z[:N_OBS]
        P = ca.reshape(z[N_OBS:], N_OBS, N_OBS)
        xs = ca.SX.sym("xs", N_OBS)
        ts = ca.SX.sym("ts", 3)
        f = lambda xx, uu, pp: self.model.deriv(xx, None, uu, None)  # noqa: E731
        x_pred_sym = rk4_step(f, xs, ts, None, dt)
        F = ca.Function("ekf_pred", [xs, ts], [x_pred_sym, ca.jacobian(x_pred_sym, xs)])
        x_pred, Phi = F(x, tau)
        P_pred = ca.mtimes([Phi, P, Phi.T]) + ca.DM(self.Q) * dt
        H, Rm = ca.DM(self.H), ca.DM(self.Rm)
        innovation = ca.vertcat(y[0] - x_pred[6] - x_pred[3], y[1] - x_pred[7] - x_pred[4],
                                _wrap(y[2] - x_pred[8] - x_pred[5]))
        S = ca.mtimes([H, P_pred, H.T]) + Rm
        K = ca.mtimes([P_pred, H.T, ca.inv(S)])
        x_new = x_pred + ca.mtimes(K, innovation)
        IKH = ca.DM.eye(N_OBS) - ca.mtimes(K, H)
        P_new = ca.mtimes([IKH, P_pred, IKH.T]) + ca.mtimes([K, Rm, K.T])
        P_new = 0.5 * (P_new + P_new.T)
        return ca.vertcat(x_new, ca.reshape(P_new, N_OBS * N_OBS, 1))

    @staticmethod
    def estimates(z) -> dict:
        return {"eta": z[6:9], "bias": z[9:12], "nu": z[12:15], "wave": z[3:6]}


class NoObserver:
    """Perfect state feedback: the controller sees the measured position and the true velocity (for
    comparisons with simulators that have no observer)."""

    kind = "none"
    state_size = 0

    def initial_state(self, eta0, nu0=None, bias0=None) -> np.ndarray:
        return np.zeros(0)

    def step(self, x, y, tau, dt):
        return x


def make_observer(kind: str, M, D, settings: ObserverSettings | None = None):
    if kind == "none":
        return NoObserver()
    if kind == "passive":
        return PassiveObserver(M, D, settings)
    if kind == "ekf":
        return ExtendedKalmanFilter(M, D, settings)
    raise ValueError(f"unknown observer '{kind}' (passive | ekf | none)")

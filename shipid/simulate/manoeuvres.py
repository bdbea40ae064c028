"""Manoeuvring simulation of a vessel model: the IMO zigzag and free runs.

Equations of motion (body frame, 4 or 3 DOF): M_RB ν̇ + C_RB(ν) ν = τ_H(ν, ν̇, φ, δ, T) + τ_prop.
τ_H is linear in ν̇ (its added-mass part), so M_A = −∂τ_H/∂ν̇ is read off the model itself (one
evaluation per unit acceleration) and the system is solved as (M_RB + M_A) ν̇ = τ_H(ν, 0, ...) −
C_RB ν + τ_prop.  The propeller holds the approach condition: for a model with a thrust term the
thrust T₀ that balances surge at the approach speed, otherwise a constant surge force equal to the
approach resistance.  The rudder follows its command at a limited rate.  Fixed-step RK4, vectorised
over nothing but the state: the cost is a few model evaluations per step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from shipid.kinetics import inertial_force, rigid_body_inertia_matrix

from shipid.simulate.plant import added_mass_matrix_of

__all__ = ["zigzag", "zigzag_of", "vessel_accelerations"]

_DOF_INDEX = {"X": 0, "Y": 1, "K": 2, "N": 3}


@dataclass
class SimulationResult:
    """Time series of a simulation: t (s), u, v, p, r (m/s, rad/s), phi, psi, delta (rad), x, y (m, NED),
    turning (+1 while steering to starboard, −1 to port)."""

    t: np.ndarray
    signals: dict
    settings: dict

    def to_pandas(self) -> pd.DataFrame:
        frame = pd.DataFrame({"t": self.t, **self.signals})
        for name in ("phi", "psi", "delta"):
            frame[f"{name}_deg"] = np.rad2deg(frame[name])
        return frame

    def overshoots_deg(self) -> list:
        """Heading overshoot angles (deg) after each rudder reversal of a zigzag."""
        psi = np.rad2deg(self.signals["psi"])
        turning = self.signals["turning"]
        switches = np.flatnonzero(np.diff(turning) != 0) + 1
        out = []
        for i, start in enumerate(switches):
            stop = switches[i + 1] if i + 1 < len(switches) else len(psi)
            segment = psi[start:stop]
            if len(segment) == 0:
                continue
            target = self.settings["psi_switch_deg"] * turning[start - 1]
            peak = segment.max() if target > 0 else segment.min()
            out.append(float(abs(peak) - abs(target)))
        return out


def vessel_accelerations(vessel, U: float):
    """ν̇(ν, φ, δ) of a vessel model with the propeller holding the approach condition at U (m/s).

    Returns ``(accelerations, info)`` where ``accelerations(nu, phi, delta) -> nudot`` (numpy, (4,)).
    """
    part = vessel.particulars
    roll = "K" in vessel.dofs
    M_rb6 = rigid_body_inertia_matrix(part.mass, part.Ix, part.Iz, part.xG, part.zG)
    M_rb = M_rb6[np.ix_((0, 1, 3, 5), (0, 1, 3, 5))]
    nu0 = np.array([U, 0.0, 0.0, 0.0])
    thrust0, surge0 = 0.0, 0.0
    if "XT" in vessel.model.names:
        x0 = vessel.forces(nu0)[0]
        xt = vessel.forces(nu0, thrust=1.0)[0] - x0
        thrust0 = -x0 / xt if xt != 0 else 0.0
    else:
        surge0 = -vessel.forces(nu0)[0]
    M = M_rb + added_mass_matrix_of(vessel, nu0)
    if not roll:
        M[2, :] = M[:, 2] = 0.0
        M[2, 2] = 1.0
    M_inv = np.linalg.inv(M)
    tau_H = vessel.to_casadi()  # compiled once: a few microseconds per evaluation
    zero4 = np.zeros(4)
    propulsion = np.array([surge0, 0.0, 0.0, 0.0])

    def accelerations(nu, phi, delta):
        u, v, p, r = nu
        tau = np.asarray(tau_H(nu, zero4, phi, delta, thrust0)).ravel()
        coriolis = np.array(inertial_force(M_rb6, u, v, p, r, 0.0, 0.0, 0.0, 0.0), dtype=float)
        nudot = M_inv @ (tau - coriolis + propulsion)
        if not roll:
            nudot[2] = 0.0
        return nudot

    # which way a positive rudder angle turns this ship (conventions differ between published sets)
    steer = 1.0 if vessel.forces(nu0, delta=0.01, thrust=thrust0)[3] >= vessel.forces(nu0, thrust=thrust0)[3] else -1.0
    return accelerations, {"thrust": thrust0, "surge_force": surge0, "steer": steer, "roll": roll}


def zigzag(vessel, U=None, delta_deg: float = 10.0, psi_switch_deg: float = 10.0, duration: float | None = None,
           dt: float = 0.1, rudder_rate_deg: float = 2.5, first: int = 1) -> SimulationResult:
    """IMO zigzag δ/ψ (default 10/10) at the approach speed U (default U0, m/s) with a vessel model;
    ``first`` = +1 turns to starboard first, −1 to port; the rudder moves at ``rudder_rate_deg``
    (deg/s).  Returns a :class:`SimulationResult`; ``overshoots_deg()`` gives the overshoot angles."""
    part = vessel.particulars
    U = part.U0 if U is None else float(U)
    duration = duration if duration is not None else 20.0 * part.L / U
    accelerations, info = vessel_accelerations(vessel, U)
    result = zigzag_of(accelerations, U, steer=info["steer"], roll=info["roll"], delta_deg=delta_deg,
                       psi_switch_deg=psi_switch_deg, duration=duration, dt=dt, rudder_rate_deg=rudder_rate_deg, first=first)
    result.settings.update(thrust=info["thrust"], surge_force=info["surge_force"], model=vessel.model_kind)
    return result


def zigzag_of(accelerations, U: float, steer: float = 1.0, roll: bool = True, delta_deg: float = 10.0,
              psi_switch_deg: float = 10.0, duration: float = 500.0, dt: float = 0.1, rudder_rate_deg: float = 2.5,
              first: int = 1) -> SimulationResult:
    """The zigzag manoeuvre for any dynamics ``accelerations(nu, phi, delta) -> nudot`` (e.g. a
    published model, to compare an identified model with it); ``steer`` = +1 when a positive rudder
    angle turns to starboard."""
    rate = np.deg2rad(rudder_rate_deg)
    d_max, psi_sw = np.deg2rad(delta_deg), np.deg2rad(psi_switch_deg)

    def rhs(state, delta):
        u, v, p, r, phi, psi = state[:6]
        nudot = accelerations(state[:4], phi, delta)
        c, s_ = np.cos(psi), np.sin(psi)
        return np.array([*nudot, p if roll else 0.0, np.cos(phi) * r, c * u - s_ * np.cos(phi) * v, s_ * u + c * np.cos(phi) * v])

    n = int(round(duration / dt)) + 1
    t = np.arange(n) * dt
    states = np.zeros((n, 8))
    states[0, 0] = U
    deltas = np.zeros(n)
    turning_log = np.zeros(n)
    turning = 1.0 if first >= 0 else -1.0
    with np.errstate(all="ignore"):
        last = _integrate(n, dt, states, deltas, turning_log, turning, 0.0, psi_sw, steer, d_max, rate, rhs)
    diverged = last < n - 1
    if diverged:
        t, states, deltas, turning_log = t[: last + 1], states[: last + 1], deltas[: last + 1], turning_log[: last + 1]
    names = ("u", "v", "p", "r", "phi", "psi", "x", "y")
    signals = {name: states[:, i] for i, name in enumerate(names)}
    signals["delta"] = deltas
    signals["turning"] = turning_log
    settings = {"U": U, "delta_deg": delta_deg, "psi_switch_deg": psi_switch_deg, "dt": dt,
                "rudder_rate_deg": rudder_rate_deg, "diverged": bool(diverged)}
    return SimulationResult(t, signals, settings)


def _integrate(n, dt, states, deltas, turning_log, turning, delta, psi_sw, steer, d_max, rate, rhs) -> int:
    """RK4 with the zigzag rudder logic; returns the last finite step (the run stops if the model's
    motion leaves all bounds: a model used far outside its envelope can do that)."""
    U = abs(states[0, 0])
    for i in range(n - 1):
        psi = states[i, 5]
        if turning > 0 and psi >= psi_sw:
            turning = -1.0
        elif turning < 0 and psi <= -psi_sw:
            turning = 1.0
        turning_log[i] = turning
        command = turning * steer * d_max
        delta += np.clip(command - delta, -rate * dt, rate * dt)
        deltas[i] = delta
        y = states[i]
        k1 = rhs(y, delta)
        k2 = rhs(y + 0.5 * dt * k1, delta)
        k3 = rhs(y + 0.5 * dt * k2, delta)
        k4 = rhs(y + dt * k3, delta)
        states[i + 1] = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if not np.all(np.isfinite(states[i + 1])) or abs(states[i + 1, 1]) > 5 * U + 1 or abs(states[i + 1, 4]) > 1.5:
            return i
    turning_log[-1], deltas[-1] = turning, delta
    return n - 1

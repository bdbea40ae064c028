"""DP studies on top of :class:`~shipid.dp.simulator.DPSimulator`: decay tests, station keeping and the
heading sweep of Serraris (2009).

- :func:`decay_test`: calm water, released from an offset in surge, sway or yaw; the response
  non-dimensionalised by the natural period T_P = 2π√((M + a)/P) (the paper's Fig. 2), with the period
  and damping ratio fitted to the response and compared with the linearised loop
  (M + a) q̈ + (D + d_hull) q̇ + P q = 0.
- :func:`heading_sweep`: the environment fixed in the earth frame, the set-point heading stepped away
  from it (the paper's Fig. 11: σ(R) and σ(ψ) against the set-point heading), with the first heading
  at which the vessel drifts off or saturates persistently.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from shipid.dp.scenario import DPScenario

__all__ = ["decay_test", "DecayResult", "heading_sweep", "SweepResult", "DECAY_DOFS"]

DECAY_DOFS = {"surge": 0, "sway": 1, "yaw": 2}


@dataclass
class DecayResult:
    dof: str
    t: np.ndarray                    # s
    response: np.ndarray             # offset in the DOF (m or rad), body axes of the set-point
    thrust: np.ndarray               # delivered force or moment in that DOF (N, N·m)
    amplitude: float
    predicted: dict                  # natural_period_s, damping_ratio, damped_period_s of the linearised loop
    measured: dict                   # the same, fitted to the response
    force_max: float                 # the thrusters' largest force in that DOF (the paper's N·T_ow)

    def to_dict(self) -> dict:
        return {"dof": self.dof, "amplitude": self.amplitude, "predicted": self.predicted, "measured": self.measured,
                "force_max": self.force_max}


def _fit_decay(t, q, q0, omega_guess, zeta_guess):
    """Fit q(t) = q0·e^(−ζωt)(cos ω_d t + ζω/ω_d sin ω_d t) (release from rest, ζ < 1) or its
    overdamped counterpart; returns (ω_n, ζ)."""
    from scipy.optimize import least_squares

    def model(params):
        w, z = params
        if z < 1.0:
            wd = w * np.sqrt(1 - z * z)
            return q0 * np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))
        z = max(z, 1.0 + 1e-6)
        r1, r2 = -w * (z - np.sqrt(z * z - 1)), -w * (z + np.sqrt(z * z - 1))
        return q0 * (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r2 - r1)

    fit = least_squares(lambda p: model(p) - q, x0=[omega_guess, min(max(zeta_guess, 0.05), 0.95)],
                        bounds=([1e-4, 0.0], [10.0, 3.0]), x_scale=[omega_guess, 0.5])
    return float(fit.x[0]), float(fit.x[1])


def decay_test(sim, dof: str, amplitude: float | None = None, periods: float = 2.5) -> DecayResult:
    """Release the vessel from an offset ``amplitude`` (m, or deg for yaw; default 40 % of the allowed
    excursion) in ``dof`` in calm water with a perfect position reference, and analyse the decay.

    As in the paper, the decay test analyses P and D: the integral term is off.  The thrusters start
    set for the controller's demand at the offset.  The prediction is the linear loop with instant
    thrust; thrust and azimuth rate limits slow the real loop and lower its damping (the fitted values
    show by how much)."""
    if dof not in DECAY_DOFS:
        raise ValueError(f"decay test dof must be one of {', '.join(DECAY_DOFS)}")
    if sim.options.integral:
        sim = sim.decay_variant()
    k = DECAY_DOFS[dof]
    g = sim.gains
    opts = sim.options
    if amplitude is None:
        amplitude = 0.4 * (opts.excursion if k < 2 else opts.heading_excursion_deg)
    T_P = float(g.natural_period[k])
    D = sim.plant.linear_damping()
    idx = [0, 1, 2] if sim.plant.ndof == 3 else [0, 1, 3]
    d_hull = float(D[idx[k], idx[k]])
    m = float(g.mass[k])
    zeta = (float(g.D[k]) + d_hull) / (2 * np.sqrt(m * g.P[k]))
    wn = 2 * np.pi / T_P
    predicted = {"natural_period_s": T_P, "damping_ratio": zeta,
                 "damped_period_s": T_P / np.sqrt(1 - zeta**2) if zeta < 1 else None,
                 "controller_damping_ratio": float(g.damping_ratio[k]), "hull_damping": d_hull}
    offset = [0.0, 0.0, 0.0]
    offset[k] = amplitude
    scenario = DPScenario(duration=periods * T_P, position_noise=0.0, heading_noise_deg=0.0, gusts=None,
                          offset=tuple(offset))
    run = sim.run(scenario, keep=True, stop_on_drift_off=False)
    res = run.result
    t = res.t
    if k == 0:
        q, thrust = res["x"], res["X_thr"]
    elif k == 1:
        q, thrust = res["y"], res["Y_thr"]
    else:
        q, thrust = np.rad2deg(res["psi"]), res["N_thr"]
    w_fit, z_fit = _fit_decay(t, q, amplitude, wn, zeta)
    measured = {"natural_period_s": 2 * np.pi / w_fit, "damping_ratio": z_fit,
                "damped_period_s": 2 * np.pi / (w_fit * np.sqrt(1 - z_fit**2)) if z_fit < 1 else None,
                "overshoot": float(-q.min() / amplitude) if amplitude > 0 else None}
    from shipid.dp.simulator import max_force_per_dof

    return DecayResult(dof, t, q, thrust, float(amplitude), predicted, measured, float(max_force_per_dof(sim.layout)[k]))


@dataclass
class SweepResult:
    headings_deg: np.ndarray
    stats: list                       # one stats dict per heading
    drift_off_heading_deg: float | None
    timing: dict

    def table(self):
        import pandas as pd

        rows = []
        for h, s in zip(self.headings_deg, self.stats):
            rows.append({"heading_deg": h, **{k: s.get(k) for k in ("mean_R", "sigma_R", "max_R", "sigma_psi_deg",
                                                                      "max_abs_psi_deg", "mean_utilisation", "fuel_kg",
                                                                      "saturated_fraction", "drift_off", "persistent_saturation")}})
        return pd.DataFrame(rows)


def _rotated(base: DPScenario, heading: float) -> DPScenario:
    """The base scenario's environment (fixed in the earth frame) seen from set-point heading ``heading``."""
    turn = heading - base.heading_deg
    return replace(base, heading_deg=heading, wind_dir_deg=base.wind_dir_deg - turn,
                   current_dir_deg=base.current_dir_deg - turn, wave_dir_deg=base.wave_dir_deg - turn)


def heading_sweep(sim, base: DPScenario, headings_deg, progress=None) -> SweepResult:
    """Run ``base`` at each set-point heading (deg), the environment fixed in the earth frame."""
    headings = np.asarray(list(headings_deg), float)
    t0 = time.perf_counter()
    stats, simulated = [], 0.0
    for h in headings:
        run = sim.run(_rotated(base, float(h)))
        stats.append(run.stats)
        simulated += run.timing["steps"] * sim.options.dt
        if progress is not None:
            progress.update(1)
    wall = time.perf_counter() - t0
    off = [h for h, s in zip(headings, stats) if s["drift_off"] or s["persistent_saturation"]]
    timing = {"wall_s": wall, "simulated_s": simulated, "real_time_factor": simulated / wall if wall > 0 else None}
    return SweepResult(headings, stats, float(min(off, key=lambda h: abs(h - base.heading_deg))) if off else None, timing)

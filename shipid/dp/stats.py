"""Station-keeping statistics computed while a run streams, so memory stays bounded.

Serraris (2009): positioning accuracy is the standard deviation of the horizontal offset R (eq. 19,
from the control point to the required position) and of the heading; the start-up is excluded from the
analysis.  Here, per run and after ``transient`` seconds: mean, σ and maximum of R and of the heading
error, thrust utilisation |T_i|/T_max,i (mean over time; ``mean_utilisation`` is the mean over the
thrusters), power, energy and fuel (∫ P dt · SFOC), the fraction of steps with the demand scaled down
by the allocation (saturation), and drift-off: R beyond ``drift_off_radius`` or the heading error
beyond ``heading_limit`` at any time (the run may stop there).
"""
from __future__ import annotations

import numpy as np

__all__ = ["StationKeepingStats", "DEFAULT_SFOC"]

DEFAULT_SFOC = 210.0   # g/kWh, a medium-speed diesel generator set at typical DP part load [assumption]


class _Moments:
    """Count, mean and M2 of a stream (Chan et al.'s parallel update: stable for long runs)."""

    def __init__(self, size=1):
        self.n = 0
        self.mean = np.zeros(size)
        self.m2 = np.zeros(size)
        self.max = np.full(size, -np.inf)

    def add(self, x):
        x = np.atleast_2d(x)                 # (size, n)
        nb = x.shape[1]
        if nb == 0:
            return
        mb = x.mean(axis=1)
        m2b = ((x - mb[:, None]) ** 2).sum(axis=1)
        delta = mb - self.mean
        n = self.n + nb
        self.mean = self.mean + delta * nb / n
        self.m2 = self.m2 + m2b + delta**2 * self.n * nb / n
        self.n = n
        self.max = np.maximum(self.max, x.max(axis=1))

    @property
    def std(self):
        return np.sqrt(self.m2 / self.n) if self.n else np.full_like(self.mean, np.nan)


class StationKeepingStats:
    """A sink for :meth:`SteppedSystem.run`: statistics, drift-off and decimated traces of a DP run."""

    TRACE = ("x", "y", "psi", "R", "psi_error", "X_thr", "Y_thr", "N_thr", "X_req", "Y_req", "N_req", "power",
             "alloc_scale", "bias_x", "bias_y", "bias_n", "x_hat", "y_hat", "psi_hat", "x_meas", "y_meas", "psi_meas")

    def __init__(self, names, dt: float, thruster_names, transient: float = 0.0, drift_off_radius: float = np.inf,
                 heading_limit: float = np.inf, sfoc: float = DEFAULT_SFOC, decimate: int = 10, stop_on_drift_off=True,
                 azimuths=()):
        self.names = list(names)
        self.idx = {n: i for i, n in enumerate(self.names)}
        self.dt = float(dt)
        self.thrusters = list(thruster_names)
        self.transient = float(transient)
        self.drift_off_radius = float(drift_off_radius)
        self.heading_limit = float(heading_limit)
        self.sfoc = float(sfoc)
        self.decimate = max(1, int(decimate))
        self.stop_on_drift_off = stop_on_drift_off
        self.R = _Moments()
        self.psi = _Moments()
        self.abs_psi = _Moments()
        self.util = _Moments(len(self.thrusters))
        self.power = _Moments()
        self.energy = 0.0            # J, after the transient
        self.energy_total = 0.0      # J, whole run
        self.saturated = 0
        self.saturated_late = []     # per chunk: (n_saturated, n) for the persistence test
        self.drift_off_time = None
        self.t_end = 0.0
        self._trace = {n: [] for n in self.TRACE if n in self.idx}
        self._trace_t = []
        self._k = 0
        # azimuth travel (rad) after the transient: how hard the allocation works the slewing gear
        self.azimuths = [a for a in azimuths if f"alpha_{a}" in self.idx]
        self.travel = np.zeros(len(self.azimuths))
        self._last_alpha = None

    def write(self, t, y):
        idx = self.idx
        keep = t >= self.transient
        R = y[idx["R"]]
        pe = y[idx["psi_error"]]
        power = y[idx["power"]]
        self.energy_total += float(power.sum()) * self.dt
        if self.drift_off_time is None:
            bad = (R > self.drift_off_radius) | (np.abs(pe) > self.heading_limit) | ~np.isfinite(R)
            if bad.any():
                self.drift_off_time = float(t[np.argmax(bad)])
        if keep.any():
            self.R.add(R[keep])
            self.psi.add(pe[keep])
            self.abs_psi.add(np.abs(pe[keep]))
            self.power.add(power[keep])
            self.energy += float(power[keep].sum()) * self.dt
            self.util.add(np.vstack([y[idx[f"util_{n}"]][keep] for n in self.thrusters]))
            if self.azimuths:
                alpha = np.vstack([y[idx[f"alpha_{a}"]][keep] for a in self.azimuths])
                prev = alpha[:, :1] if self._last_alpha is None else self._last_alpha
                steps = np.diff(np.hstack([prev, alpha]), axis=1)
                self.travel += np.abs(np.arctan2(np.sin(steps), np.cos(steps))).sum(axis=1)
                self._last_alpha = alpha[:, -1:]
            sat = y[idx["alloc_scale"]][keep] < 0.999
            self.saturated += int(sat.sum())
            self.saturated_late.append((float(t[keep][0]), int(sat.sum()), int(keep.sum())))
        # decimated traces on a fixed grid of the whole run (for the figures)
        pick = (np.arange(self._k, self._k + len(t)) % self.decimate) == 0
        self._k += len(t)
        self._trace_t.append(t[pick])
        for n in self._trace:
            self._trace[n].append(y[idx[n]][pick])
        self.t_end = float(t[-1]) + self.dt

    def stop(self, t, y, x) -> bool:
        return self.stop_on_drift_off and self.drift_off_time is not None

    def traces(self) -> dict:
        out = {"t": np.concatenate(self._trace_t) if self._trace_t else np.zeros(0)}
        for n, parts in self._trace.items():
            out[n] = np.concatenate(parts) if parts else np.zeros(0)
        return out

    def persistent_saturation(self, share: float = 0.5) -> bool:
        """True when, over the last quarter of the analysed time, more than ``share`` of the steps had
        their demand scaled down (the thrusters cannot hold the mean load)."""
        if not self.saturated_late:
            return False
        t0 = self.saturated_late[0][0]
        late = [(s, n) for (tc, s, n) in self.saturated_late if tc >= t0 + 0.75 * (self.t_end - t0) - 1e-9]
        if not late:
            late = [(s, n) for (_, s, n) in self.saturated_late[-1:]]
        s, n = sum(a for a, _ in late), sum(b for _, b in late)
        return n > 0 and s / n > share

    def summary(self) -> dict:
        n = self.R.n
        fuel = self.energy / 3.6e6 * self.sfoc / 1000.0
        util_mean = self.util.mean if self.util.n else np.full(len(self.thrusters), np.nan)
        out = {
            "analysed_s": n * self.dt, "transient_s": self.transient, "simulated_s": self.t_end,
            "mean_R": float(self.R.mean[0]) if n else None, "sigma_R": float(self.R.std[0]) if n else None,
            "max_R": float(self.R.max[0]) if n else None,
            "mean_psi_deg": float(np.rad2deg(self.psi.mean[0])) if n else None,
            "sigma_psi_deg": float(np.rad2deg(self.psi.std[0])) if n else None,
            "max_abs_psi_deg": float(np.rad2deg(self.abs_psi.max[0])) if n else None,
            "drift_off": self.drift_off_time is not None, "drift_off_time_s": self.drift_off_time,
            "drift_off_radius_m": self.drift_off_radius if np.isfinite(self.drift_off_radius) else None,
            "mean_utilisation": float(np.mean(util_mean)) if n else None,
            "utilisation": {name: {"mean": float(util_mean[i]), "max": float(self.util.max[i])}
                            for i, name in enumerate(self.thrusters)} if n else {},
            "mean_power_kW": float(self.power.mean[0]) / 1e3 if n else None,
            "energy_kWh": self.energy / 3.6e6, "fuel_kg": fuel, "sfoc_g_per_kWh": self.sfoc,
            "fuel_rate_kg_per_h": fuel / (n * self.dt / 3600.0) if n else None,
            "saturated_fraction": self.saturated / n if n else None,
            "persistent_saturation": self.persistent_saturation(),
            "azimuth_travel_deg_per_h": {a: float(np.rad2deg(self.travel[i]) / (n * self.dt / 3600.0)) if n else None
                                         for i, a in enumerate(self.azimuths)},
        }
        return out

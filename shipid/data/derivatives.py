"""Accelerations for runs that did not measure them.

Harmonic PMM runs (pure sway, pure yaw, yaw with drift, forced roll) are driven at one known
frequency ω, so their velocities are smooth periodic signals: a least-squares fit of a constant and
the first three harmonics of ω, differentiated analytically, gives accelerations free of the noise
amplification of finite differences.  Other runs (and harmonic runs whose velocities the harmonic
series does not describe to 2 % of their spread) get a Savitzky-Golay derivative (cubic, ~1 s window),
or a central difference if the sampling is not uniform.  The method used for each run is recorded.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.signal import savgol_filter

__all__ = ["derive_accelerations", "dominant_frequency", "HARMONIC_TESTS"]

HARMONIC_TESTS = ("pure_sway", "pure_yaw", "yaw_drift", "pure_roll")
_PAIRS = (("u", "udot"), ("v", "vdot"), ("p", "pdot"), ("r", "rdot"))
_N_HARMONICS = 3
_HARMONIC_TOLERANCE = 0.02


def dominant_frequency(t: np.ndarray, x: np.ndarray) -> float:
    """Angular frequency (rad/s) of the largest spectral peak of ``x`` (mean removed)."""
    n = len(t)
    dt = (t[-1] - t[0]) / (n - 1)
    spectrum = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(n), n=8 * n))
    freqs = np.fft.rfftfreq(8 * n, dt)
    spectrum[0] = 0.0
    return float(2 * np.pi * freqs[np.argmax(spectrum)])


def _harmonic_derivative(t, x, omega):
    cols = [np.ones_like(t)]
    dcols = [np.zeros_like(t)]
    for k in range(1, _N_HARMONICS + 1):
        w = k * omega
        cols += [np.cos(w * t), np.sin(w * t)]
        dcols += [-w * np.sin(w * t), w * np.cos(w * t)]
    A = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    fit = A @ coef
    spread = np.ptp(x)
    ok = spread == 0 or np.sqrt(np.mean((x - fit) ** 2)) <= _HARMONIC_TOLERANCE * spread
    return np.column_stack(dcols) @ coef, ok


def _savgol_derivative(t, x):
    dt = np.diff(t)
    uniform = np.allclose(dt, dt.mean(), rtol=1e-3, atol=0)
    if not uniform:
        return np.gradient(x, t), "gradient"
    n = len(t)
    window = int(round(1.0 / dt.mean())) | 1
    window = max(7, min(window, (n - 1) | 1 if n % 2 == 0 else n))
    if window > n:
        window = n if n % 2 == 1 else n - 1
    poly = min(3, window - 1)
    return savgol_filter(x, window, poly, deriv=1, delta=dt.mean(), mode="interp"), "savgol"


def derive_accelerations(samples: pd.DataFrame, runs: pd.DataFrame, method: str = "auto"):
    """Return (samples with udot, vdot, pdot, rdot, {run: method}) — measured columns are kept as they are."""
    if method not in ("auto", "harmonic", "savgol"):
        raise ValueError(f"unknown derivation method {method!r}; use auto, harmonic or savgol")
    present = [a for _, a in _PAIRS if a in samples.columns]
    if present:
        out = samples.copy()
        for v, a in _PAIRS:
            if a not in out.columns:
                out[a] = 0.0
        return out, {run: "measured" for run in runs.index}
    out = samples.copy()
    derived = {a: np.zeros(len(out)) for _, a in _PAIRS}
    sources = {}
    run_values = out["run"].to_numpy()
    boundaries = np.flatnonzero(run_values[1:] != run_values[:-1]) + 1
    starts = np.concatenate([[0], boundaries])
    stops = np.concatenate([boundaries, [len(out)]])
    t_all = out["t"].to_numpy()
    for start, stop in zip(starts, stops):
        run_id = run_values[start]
        info = runs.loc[run_id]
        t = t_all[start:stop]
        harmonic = method == "harmonic" or (method == "auto" and info["test_type"] in HARMONIC_TESTS)
        omega = float(info["omega"]) if "omega" in runs.columns and np.isfinite(info.get("omega", np.nan)) else None
        used = set()
        for v, a in _PAIRS:
            if v not in out.columns:
                continue
            x = out[v].to_numpy()[start:stop]
            if harmonic:
                w = omega if omega else dominant_frequency(t, x if np.ptp(x) > 0 else t)
                d, ok = _harmonic_derivative(t, x, w) if w > 0 else (None, False)
                if ok:
                    derived[a][start:stop] = d
                    used.add("harmonic")
                    continue
            d, how = _savgol_derivative(t, x)
            derived[a][start:stop] = d
            used.add(how)
        sources[run_id] = "+".join(sorted(used)) if used else "none"
    for a, values in derived.items():
        out[a] = values
    return out, sources

"""Accelerations for runs that did not measure them.

Harmonic PMM runs (pure sway, pure yaw, yaw with drift, forced roll) are driven at one known
frequency ω, so their velocities are smooth periodic signals: a least-squares fit of a constant and
the first three harmonics of ω, differentiated analytically, gives accelerations free of the noise
amplification of finite differences.  Other runs (and harmonic runs whose velocities the harmonic
series does not describe to 2 % of their spread) get a Savitzky-Golay derivative (cubic, ~1 s window),
or a central difference if the sampling is not uniform.  The method used for each run is recorded.

A signal that is constant over a run (relative to its own scale: its peak, its campaign-wide rms and,
for u and v, the run's speed U) gets an acceleration of exactly 0, never the round-off a filter
leaves on a constant (u = 7.97 m/s gives up to ~3e-14 m/s² from Savitzky-Golay, which a fit would take for
excitation); a run whose every velocity is constant is recorded as "constant".  Static runs (one
sample of mean values, ``runs["static"]``) get exactly 0 and "static".
"""
from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["derive_accelerations", "dominant_frequency", "HARMONIC_TESTS"]

HARMONIC_TESTS = ("pure_sway", "pure_yaw", "yaw_drift", "pure_roll")
_PAIRS = (("u", "udot"), ("v", "vdot"), ("p", "pdot"), ("r", "rdot"))
_N_HARMONICS = 3
_HARMONIC_TOLERANCE = 0.02
#: a signal whose peak-to-peak over a run is below this fraction of its scale is constant (why 1e-9:
#: values written with 10 significant digits differ by ~1e-10 at most; measured noise is >= 1e-6)
_CONSTANT_RTOL = 1e-9


def dominant_frequency(t: np.ndarray, x: np.ndarray) -> float:
    """Angular frequency (rad/s) of the largest spectral peak of ``x`` (mean removed)."""
    n = len(t)
    dt = (t[-1] - t[0]) / (n - 1)
    spectrum = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(n), n=8 * n))
    freqs = np.fft.rfftfreq(8 * n, dt)
    spectrum[0] = 0.0
    return float(2 * np.pi * freqs[np.argmax(spectrum)])


def _harmonic_derivative(t, X, omega):
    """Analytic derivative of a constant + 3-harmonic least-squares fit at ω, for the columns of X
    (n, k) at once; returns (derivatives (n, k), ok (k,) — whether the harmonic series describes each)."""
    X = X.reshape(len(t), -1)
    cols = [np.ones_like(t)]
    dcols = [np.zeros_like(t)]
    for k in range(1, _N_HARMONICS + 1):
        w = k * omega
        c, s = np.cos(w * t), np.sin(w * t)
        cols += [c, s]
        dcols += [-w * s, w * c]
    A = np.column_stack(cols)
    # normal equations: the harmonic basis over whole periods is near-orthogonal, and one 7x7 solve
    # per run for all signals avoids LAPACK's per-call overhead on hundreds of runs
    coef = np.linalg.solve(A.T @ A, A.T @ X)
    fit = A @ coef
    spread = np.ptp(X, axis=0)
    residual = np.sqrt(np.mean((X - fit) ** 2, axis=0))
    # a good harmonic description, or a steady signal (e.g. the drift velocity of a yaw-with-drift
    # run) whose fitted oscillation is within its noise: its derivative is then ≈ 0, as it should be
    steady = np.ptp(fit, axis=0) <= 4.0 * residual
    ok = (spread == 0) | (residual <= _HARMONIC_TOLERANCE * spread) | steady
    return np.column_stack(dcols) @ coef, ok


def _savgol_window(dt: float, n: int) -> int:
    window = max(7, int(round(1.0 / dt)) | 1)
    return min(window, n if n % 2 == 1 else n - 1)


def _savgol_derivative(t, x):
    """Cubic Savitzky-Golay derivative over ~1 s; one convolution, the half-window at each end from
    scipy's polynomial edge fit (or a central difference when the sampling is not uniform)."""
    dt = np.diff(t)
    if not np.allclose(dt, dt.mean(), rtol=1e-3, atol=0):
        return np.gradient(x, t), "gradient"
    window = _savgol_window(dt.mean(), len(t))
    poly = min(3, window - 1)
    from scipy.signal import savgol_filter      # scipy.signal costs ~0.8 s to import: only where used

    return savgol_filter(x, window, poly, deriv=1, delta=dt.mean(), mode="interp"), "savgol"


def derive_accelerations(samples: pd.DataFrame, runs: pd.DataFrame, method: str = "auto"):
    """Return (samples with udot, vdot, pdot, rdot, {run: method}) — measured columns are kept as they are."""
    if method not in ("auto", "harmonic", "savgol"):
        raise ValueError(f"unknown derivation method {method!r}; use auto, harmonic or savgol")
    static = set(runs.index[runs["static"].astype(bool).to_numpy()]) if "static" in runs.columns else set()
    present = [a for _, a in _PAIRS if a in samples.columns]
    if present:
        for v, a in _PAIRS:
            if a not in samples.columns:
                samples[a] = 0.0
        return samples, {run: "static" if run in static else "measured" for run in runs.index}
    out = samples
    derived = {a: np.zeros(len(out)) for _, a in _PAIRS}
    sources = {}
    run_values = out["run"].to_numpy()
    boundaries = np.flatnonzero(run_values[1:] != run_values[:-1]) + 1
    starts = np.concatenate([[0], boundaries])
    stops = np.concatenate([boundaries, [len(out)]])
    t_all = out["t"].to_numpy()
    columns = {v: out[v].to_numpy() for v, _ in _PAIRS if v in out.columns}
    test_type = runs["test_type"].to_dict()
    omegas = runs["omega"].to_dict() if "omega" in runs.columns else {}
    savgol_runs = []
    for start, stop in zip(starts, stops):
        run_id = run_values[start]
        if run_id in static or stop - start == 1:
            sources[run_id] = "static"  # one sample of mean values: nothing to differentiate, exactly 0
            continue
        t = t_all[start:stop]
        harmonic = method == "harmonic" or (method == "auto" and test_type[run_id] in HARMONIC_TESTS)
        if not harmonic:
            savgol_runs.append((start, stop))
            continue
        omega = omegas.get(run_id, np.nan)
        used = set()
        names = [(v, a) for v, a in _PAIRS if v in columns]
        X = np.column_stack([columns[v][start:stop] for v, _ in names])
        if not (np.isfinite(omega) and omega > 0):
            moving = X[:, int(np.argmax(np.ptp(X, axis=0)))]
            omega = dominant_frequency(t, moving if np.ptp(moving) > 0 else t)
        if omega > 0:
            D, ok = _harmonic_derivative(t, X, omega)
        else:
            D, ok = np.zeros_like(X), np.zeros(X.shape[1], dtype=bool)
        for j, (v, a) in enumerate(names):
            if ok[j]:
                derived[a][start:stop] = D[:, j]
                used.add("harmonic")
            else:
                d, how = _savgol_derivative(t, X[:, j])
                derived[a][start:stop] = d
                used.add(how)
        sources[run_id] = "+".join(sorted(used)) if used else "none"
    _savgol_many(t_all, columns, derived, savgol_runs, run_values, sources)
    if len(out):
        _zero_constant_signals(columns, derived, starts, stops, run_values, runs, sources)
    for a, values in derived.items():
        out[a] = values
    return out, sources


def _zero_constant_signals(columns, derived, starts, stops, run_values, runs, sources):
    """Exactly 0 for the acceleration of each signal that is constant over its run (see the module
    docstring for the scale); "constant" for a run whose every velocity is."""
    lengths = stops - starts
    U = runs["U"].reindex(run_values[starts]).to_numpy(dtype=float) if "U" in runs.columns else np.zeros(len(starts))
    every = np.ones(len(starts), dtype=bool)
    for v, a in _PAIRS:
        if v not in columns:
            continue
        x = np.asarray(columns[v], dtype=float)
        spread = np.maximum.reduceat(x, starts) - np.minimum.reduceat(x, starts)
        scale = np.maximum(np.maximum.reduceat(np.abs(x), starts), np.sqrt(np.mean(x**2)))
        if v in ("u", "v"):
            scale = np.maximum(scale, np.nan_to_num(U))
        constant = spread <= _CONSTANT_RTOL * scale
        derived[a][np.repeat(constant, lengths)] = 0.0
        every &= constant
    for j in np.flatnonzero(every):
        run_id = run_values[starts[j]]
        if sources.get(run_id) != "static":
            sources[run_id] = "constant"


def _edge_operators(window: int, poly: int, dt: float):
    """Matrices giving the derivative at the first / last half-window samples from a polynomial fit
    to the first / last ``window`` samples (what scipy's mode='interp' does, as one matrix each)."""
    half = window // 2
    tau = np.arange(window) * dt
    V = np.vander(tau, poly + 1, increasing=True)
    P = np.linalg.pinv(V)  # polynomial coefficients from samples
    dV = np.column_stack([k * tau ** (k - 1) if k > 0 else np.zeros_like(tau) for k in range(poly + 1)])
    D = dV @ P  # derivative at every sample of the window
    return D[:half], D[window - half:]


def _savgol_many(t_all, columns, derived, spans, run_values, sources):
    """Savitzky-Golay derivatives of many runs with one convolution per signal (runs of the same
    sampling interval), each run's ends then redone on its own data so no run sees another's samples."""
    by_dt = {}
    for start, stop in spans:
        t = t_all[start:stop]
        dt = np.diff(t)
        if len(t) < 7 or not np.allclose(dt, dt.mean(), rtol=1e-3, atol=0):
            for v, a in _PAIRS:
                if v in columns:
                    derived[a][start:stop] = np.gradient(columns[v][start:stop], t)
            sources[run_values[start]] = "gradient"
            continue
        by_dt.setdefault(round(float(dt.mean()), 12), []).append((start, stop))
    from scipy.signal import savgol_coeffs

    for dt, group in by_dt.items():
        window = _savgol_window(dt, min(stop - start for start, stop in group))
        half = window // 2
        poly = min(3, window - 1)
        coeffs = savgol_coeffs(window, poly, deriv=1, delta=dt, use="conv")
        head, tail = _edge_operators(window, poly, dt)
        starts = np.array([start for start, _ in group])
        stops = np.array([stop for _, stop in group])
        first = starts[:, None] + np.arange(window)
        last = stops[:, None] - window + np.arange(window)
        inside = np.zeros(len(t_all), dtype=bool)
        for start, stop in group:
            inside[start:stop] = True
        for v, a in _PAIRS:
            if v not in columns:
                continue
            x = columns[v]
            full = np.convolve(x, coeffs, mode="same")
            derived[a][inside] = full[inside]
            derived[a][first[:, :half]] = x[first] @ head.T
            derived[a][last[:, window - half:]] = x[last] @ tail.T
        for start, stop in group:
            sources[run_values[start]] = "savgol"

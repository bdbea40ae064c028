"""Sums of harmonic components evaluated on arbitrary time arrays, fast and in bounded memory.

Every time-domain environment signal of shipid is built on

    C_k(t) = Σ_j W_jk cos(ω_j t + ε_j),      S_k(t) = Σ_j W_jk sin(ω_j t + ε_j).

Each sample is a function of its own t alone (no recurrence in time), so a long record evaluated
chunk by chunk equals the record evaluated whole to rounding (≈1e-15 relative; only the order of
floating-point summation differs between chunkings).

Every time is split exactly as t = τ + d, with τ = 8 s·⌊t/8 s⌋ an anchor (a function of t alone),
and θ_j = a_j + b_j with a_j = ω_j τ + ε_j, b_j = ω_j d, cos θ = cos a cos b − sin a sin b.  Two
evaluations follow, chosen per block of times and equal to rounding:

* per sample — cos b, sin b for every (time, component): any t.
* on a grid (used for regularly sampled t, where it is far cheaper) — d is rounded to a power-of-two
  quantum q, d = d_q + ρ with |ρ| ≤ q/2.  A regular grid has few distinct τ and d_q, so the sums over
  components are formed once per (τ, d_q) cell as small matrix products, and ρ enters to first
  order, cos(θ + ωρ) ≈ cos θ − ωρ sin θ; q is chosen so that ω_max·q/2 ≤ 5e-9, which leaves the
  neglected (ωρ)²/2 below 1.3e-17.

The absolute accuracy is that of float64 time itself: ω·t carries a rounding of ~ω·t·1.1e-16 rad
(≈3e-12 rad at ω = 2 rad/s, t = 3 h), as any evaluation in float64 does.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["harmonic_sums", "ANCHOR_SPACING"]

ANCHOR_SPACING = 8.0       # s; a power of two, so τ = 8⌊t/8⌋ and t − τ are exact
BLOCK_SAMPLES = 1 << 14    # times per block: bounds the memory of long records
BLOCK_ELEMENTS = 1 << 18   # ≈ 2 MiB per (times × components) temporary of the per-sample evaluation


def harmonic_sums(t, omega, phase, weights, *, sines: bool = True):
    """(C, S) of the module docstring for times ``t`` (s, any shape).

    ``omega`` (n,) rad/s, ``phase`` (n,) rad, ``weights`` (n,) or (n, k).  Returns arrays of shape
    ``t.shape`` (+ ``(k,)`` for 2-D weights); S is ``None`` when ``sines`` is false.
    """
    t = np.asarray(t, dtype=float)
    omega = np.asarray(omega, dtype=float)
    phase = np.asarray(phase, dtype=float)
    w = np.asarray(weights, dtype=float)
    vector = w.ndim == 1
    w2 = w[:, None] if vector else w
    n, k = w2.shape
    if omega.shape != (n,) or phase.shape != (n,):
        raise ValueError(f"omega {omega.shape}, phase {phase.shape} and weights {w.shape} disagree in length")
    if not np.all(np.isfinite(t)):
        raise ValueError("times must be finite")
    flat = t.reshape(-1)
    cos_sum = np.zeros((flat.size, k))
    sin_sum = np.zeros((flat.size, k))
    if n and flat.size:
        q = 2.0 ** math.floor(math.log2(1e-8 / max(float(np.max(np.abs(omega))), 1e-300)))
        for start in range(0, flat.size, BLOCK_SAMPLES):
            part = flat[start:start + BLOCK_SAMPLES]
            stop = start + part.size
            cos_sum[start:stop], sin_sum[start:stop] = _block_sums(part, omega, phase, w2, q)
    shape = t.shape if vector else t.shape + (k,)
    return cos_sum.reshape(shape), (sin_sum.reshape(shape) if sines else None)


def _block_sums(t, omega, phase, w, q):
    tau = np.floor(t / ANCHOR_SPACING) * ANCHOR_SPACING
    d = t - tau
    anchors, a_idx = np.unique(tau, return_inverse=True)
    a = np.multiply.outer(omega, anchors)                         # (n, na)
    a += phase[:, None]
    ca, sa = np.cos(a), np.sin(a)
    steps = np.round(d / q)
    offset_steps, o_idx = np.unique(steps, return_inverse=True)
    # a grid cell costs ~8k·n multiply-adds in BLAS, a sample 2n cos/sin (~20 ns each):
    # the grid wins by far while cells·k ≲ 16·samples (regular grids give cells ≈ samples)
    if anchors.size * offset_steps.size * w.shape[1] <= 16 * t.size:
        return _grid_sums(ca, sa, a_idx, offset_steps * q, o_idx, d - steps * q, omega, w)
    return _sample_sums(np.ascontiguousarray(ca.T), np.ascontiguousarray(sa.T), a_idx, d, omega, w)


def _grid_sums(ca, sa, a_idx, offsets, o_idx, rho, omega, w):
    n, na = ca.shape
    no, k = offsets.size, w.shape[1]
    b = np.multiply.outer(offsets, omega)
    w_all = np.hstack([w, omega[:, None] * w])                    # (n, 2k): W and ωW
    cb_sb = np.vstack([np.cos(b), np.sin(b)])                     # (2 no, n)
    # one matrix product per anchor factor; rows: offsets (cos b, then sin b), columns: anchor × weight
    ca_w = (ca[:, :, None] * w_all[:, None, :]).reshape(n, na * 2 * k)
    sa_w = (sa[:, :, None] * w_all[:, None, :]).reshape(n, na * 2 * k)
    r1 = (cb_sb @ ca_w).reshape(2 * no, na, 2 * k)
    r2 = (cb_sb @ sa_w).reshape(2 * no, na, 2 * k)
    cos_grid = (r1[:no] - r2[no:]).reshape(no * na, 2 * k)        # Σ W cos(a + b), Σ ωW cos(a + b)
    sin_grid = (r2[:no] + r1[no:]).reshape(no * na, 2 * k)
    cell = o_idx * na + a_idx
    cos_cell = np.take(cos_grid, cell, axis=0)
    sin_cell = np.take(sin_grid, cell, axis=0)
    r = rho[:, None]
    return cos_cell[:, :k] - r * sin_cell[:, k:], sin_cell[:, :k] + r * cos_cell[:, k:]


def _sample_sums(ca, sa, a_idx, d, omega, w):
    cos_sum = np.empty((d.size, w.shape[1]))
    sin_sum = np.empty((d.size, w.shape[1]))
    rows = max(1, BLOCK_ELEMENTS // omega.size)
    for start in range(0, d.size, rows):
        stop = min(start + rows, d.size)
        b = np.multiply.outer(d[start:stop], omega)
        cb, sb = np.cos(b), np.sin(b)
        ca_s, sa_s = ca[a_idx[start:stop]], sa[a_idx[start:stop]]
        cos_sum[start:stop] = (ca_s * cb - sa_s * sb) @ w
        sin_sum[start:stop] = (sa_s * cb + ca_s * sb) @ w
    return cos_sum, sin_sum

"""Irregular long-crested seas in the time domain: elevation, Newman slow drift, their realisation.

A sea is a sum of n harmonic components (:class:`WaveComponents`) at the vessel's reference point
(the fixed point it keeps station about)::

    ζ(t) = Σ_j A_j cos(ω_j t + ε_j)        (m),   m0 = ½ Σ_j A_j²,   Hs = 4√m0.

Every signal here is a pure function of the time array: evaluate any chunk of a long run and you get
the values the whole run would give (see :mod:`shipid.environment.harmonics`).

Discretisation (:func:`sea_components`): n bands of equal width Δω over ``omega_range``; in each
band the frequency is drawn uniformly (ω_j = ω_lo + (j + u_j) Δω, u_j ~ U[0, 1)), so the record does
not repeat with period 2π/Δω; A_j = √(2 S(ω_j) Δω); ε_j ~ U[0, 2π).  All random numbers come from
``numpy.random.default_rng(seed)`` (frequencies first, then phases), so a seed gives one sea.
Default range: [0.5 ω_p, 3.5 ω_p], ω_p = 2π/Tp.  It holds ≥ 99 % of m0 for PM and every JONSWAP γ
(PM's energy below ω is m0·exp(−5/4 (ω_p/ω)⁴), so the range holds exp(−5/4·3.5⁻⁴) − exp(−5/4·0.5⁻⁴)
= 99.17 %; the γ peak only adds energy inside it); ``WaveComponents.m0`` is what the realisation holds.

Slowly varying drift (Newman 1974).  With Z(t) = Σ_j A_j e^{i(ω_j t + ε_j)}, ζ = Re Z and
ζ² = ½|Z|² + ½ Re(Z²): the first part holds the difference frequencies ω_k − ω_j only, the second
the sum frequencies.  So the difference-frequency part of a squared signal is written exactly,
without a low-pass filter:

* :meth:`WaveComponents.slow_drift_factor` = ½|Z(t)|² / m0 — mean 1 (the time average of ½|Z|² is
  ½ΣA_j² = m0).  A drift force whose transfer does not depend on frequency is F̄ × this factor, with
  F̄ the mean drift (e.g. the capability pipeline's F̄(θ_rel, Hs, Tp)).  Its spectrum is that of the
  envelope, ∝ ∫ S(ω) S(ω + μ) dω: concentrated below the spectral width; near μ = 2ω_p only pairs of
  peak and far-tail components remain (≈1–2 % of its variance for JONSWAP γ = 3.3, against ≈30 % of
  ζ²'s variance, its sum-frequency peak, there).
* :func:`newman_drift` — per-component mean-drift transfer T_jj (N/m² per DOF, the mean force in a
  regular wave of amplitude a is T a²).  The full difference-frequency force is
  F(t) = Σ_j Σ_k A_j A_k T_jk cos((ω_j − ω_k)t + ε_j − ε_k); Newman takes T_jk from T_jj and T_kk.
  Sign-preserving square form: with s_j = √|T_jj| and σ_j = sign T_jj,

      X(t) = Σ_j A_j s_j e^{iθ_j},   Y(t) = Σ_j A_j σ_j s_j e^{iθ_j},   θ_j = ω_j t + ε_j,
      F(t) = difference-frequency part of 2·Re X·Re Y = Re(X · conj Y),

  i.e. T_jk = ½ s_j s_k (σ_j + σ_k): √(T_jj T_kk) where both have the same sign, 0 where they differ,
  and T_jj on the diagonal.  Its mean is Σ_j A_j² T_jj (= 2 ∫ S(ω) T(ω) dω), the mean drift.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shipid.environment.harmonics import harmonic_sums
from shipid.environment.spectra import WAVE_SPECTRA, wave_spectrum

__all__ = ["WaveComponents", "sea_components", "default_omega_range", "newman_drift",
           "DEFAULT_OMEGA_RANGE_FACTORS"]

DEFAULT_OMEGA_RANGE_FACTORS = (0.5, 3.5)  # × ω_p, see the module docstring


@dataclass(frozen=True, eq=False)   # arrays: element-wise == would make equality ambiguous
class WaveComponents:
    """Harmonic components of a long-crested sea at the vessel's reference point.

    ``omega`` (n,) rad/s, ``amplitude`` (n,) m, ``phase`` (n,) rad: ζ(t) = Σ A_j cos(ω_j t + ε_j).
    """

    omega: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray

    def __post_init__(self):
        for name in ("omega", "amplitude", "phase"):
            value = np.array(getattr(self, name), dtype=float).reshape(-1)
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if not (self.omega.shape == self.amplitude.shape == self.phase.shape):
            raise ValueError("omega, amplitude and phase must have the same length")
        if not np.all(np.isfinite(self.omega) & np.isfinite(self.amplitude) & np.isfinite(self.phase)):
            raise ValueError("wave components must be finite")
        if np.any(self.omega <= 0.0) or np.any(self.amplitude < 0.0):
            raise ValueError("wave components need omega > 0 rad/s and amplitude >= 0 m")

    @property
    def n(self) -> int:
        return int(self.omega.size)

    @property
    def m0(self) -> float:
        """Variance of the realised elevation, ½ Σ A_j² (m²)."""
        return 0.5 * float(np.sum(self.amplitude ** 2))

    @property
    def hs(self) -> float:
        """Significant wave height of the realisation, 4√m0 (m)."""
        return 4.0 * np.sqrt(self.m0)

    def elevation(self, t) -> np.ndarray:
        """ζ(t) (m) at times ``t`` (s, any shape)."""
        zeta, _ = harmonic_sums(t, self.omega, self.phase, self.amplitude, sines=False)
        return zeta

    def slow_drift_factor(self, t) -> np.ndarray:
        """½|Σ_j A_j e^{i(ω_j t + ε_j)}|² / m0 (dimensionless, ≥ 0, mean 1): the difference-frequency
        part of ζ²/m0.  Ones for a calm sea (m0 = 0), so F̄ × factor stays F̄ = 0."""
        m0 = self.m0
        if m0 == 0.0:
            return np.ones(np.shape(t))
        c, s = harmonic_sums(t, self.omega, self.phase, self.amplitude)
        return (c * c + s * s) / (2.0 * m0)

    def elevation_and_drift_factor(self, t):
        """(ζ(t), slow_drift_factor(t)) from one pass over the components (cheaper than two calls)."""
        c, s = harmonic_sums(t, self.omega, self.phase, self.amplitude)
        m0 = self.m0
        factor = (c * c + s * s) / (2.0 * m0) if m0 > 0.0 else np.ones_like(c)
        return c, factor


def default_omega_range(tp: float) -> tuple[float, float]:
    """[0.5 ω_p, 3.5 ω_p] (rad/s) for peak period ``tp`` (s)."""
    wp = 2.0 * np.pi / float(tp)
    return DEFAULT_OMEGA_RANGE_FACTORS[0] * wp, DEFAULT_OMEGA_RANGE_FACTORS[1] * wp


def sea_components(hs: float, tp: float, spectrum="jonswap", gamma: float | None = None, n: int = 100,
                   seed=0, omega_range: tuple[float, float] | None = None) -> WaveComponents:
    """A random realisation of the sea (Hs in m, Tp in s) as :class:`WaveComponents`.

    ``spectrum``: ``"jonswap"`` (``gamma=None``: DNV default from Tp/√Hs), ``"pm"``, or a callable
    S(ω) → m²·s/rad (then ``hs``, ``gamma`` are not used for the spectrum, ``tp`` still sets the
    default range).  ``n`` components on equal-width bands of ``omega_range`` (rad/s; default
    :func:`default_omega_range`) with random frequency inside each band and random phase, drawn from
    ``numpy.random.default_rng(seed)``.
    """
    n = int(n)
    if n < 1:
        raise ValueError(f"need at least one wave component, got n={n}")
    lo, hi = default_omega_range(tp) if omega_range is None else (float(omega_range[0]), float(omega_range[1]))
    if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 < lo < hi):
        raise ValueError(f"omega_range must be 0 < low < high (rad/s), got {omega_range!r}")
    if callable(spectrum):
        density = lambda w: np.asarray(spectrum(w), dtype=float)  # noqa: E731
    elif str(spectrum).lower() in WAVE_SPECTRA:
        density = lambda w: wave_spectrum(spectrum, w, hs, tp, gamma)  # noqa: E731
    else:
        raise ValueError(f"unknown wave spectrum '{spectrum}' (expected one of {', '.join(WAVE_SPECTRA)} "
                         "or a callable S(omega))")
    rng = np.random.default_rng(seed)
    d_omega = (hi - lo) / n
    omega = lo + (np.arange(n) + rng.random(n)) * d_omega
    phase = rng.uniform(0.0, 2.0 * np.pi, n)
    s = density(omega)
    if s.shape != omega.shape or np.any(~np.isfinite(s)) or np.any(s < 0.0):
        raise ValueError("the wave spectrum must give finite values >= 0 at every component frequency")
    return WaveComponents(omega, np.sqrt(2.0 * s * d_omega), phase)


def newman_drift(components: WaveComponents, t, transfer) -> np.ndarray:
    """Slowly varying drift force by Newman's approximation, sign-preserving square form.

    ``transfer``: T_jj at the component frequencies (N/m², or N·m/m² for moments), shape (n,) or
    (n, ndof) — the mean drift in a regular wave of amplitude a is T·a².  Returns shape ``t.shape``
    (+ ``(ndof,)``), in N (N·m); its long-run mean is Σ_j A_j² T_jj.  Formula: module docstring.
    """
    T = np.asarray(transfer, dtype=float)
    vector = T.ndim == 1
    T2 = T[:, None] if vector else T
    if T2.ndim != 2 or T2.shape[0] != components.n:
        raise ValueError(f"transfer must have shape ({components.n},) or ({components.n}, ndof), got {T.shape}")
    root = np.sqrt(np.abs(T2)) * components.amplitude[:, None]
    k = T2.shape[1]
    c, s = harmonic_sums(t, components.omega, components.phase, np.hstack([root, np.sign(T2) * root]))
    force = c[..., :k] * c[..., k:] + s[..., :k] * s[..., k:]
    return force[..., 0] if vector else force

"""Wind gusts in the time domain: a random realisation of a gust spectrum.

    V(t) = V̄ + Σ_i a_i cos(2π f_i t + φ_i),   a_i = √(2 S(f_i) Δf_i)   (m/s)

with S(f) from :func:`shipid.environment.spectra.wind_spectrum` ((m/s)²/Hz).  The frequencies are
spread over ``f_range`` in n bands of equal width in log f (a gust spectrum spans decades: 1 s to
hours), f_i drawn uniformly inside its band so the record never repeats; φ_i ~ U[0, 2π).  Random
numbers come from ``numpy.random.default_rng(seed)`` (frequencies first, then phases).

The default ``f_range`` = (1e-4, 1) Hz keeps the gusts a DP vessel answers to (periods from 1 s to
about 3 hours).  For the NPD spectrum at U0 = 20 m/s it holds ≈ 89 % of the spectrum's variance: the
rest is turbulence above 1 Hz (the f^(−5/3) tail), which the superstructure averages out and the
vessel's inertia filters; :attr:`GustRealisation.variance` says what the realisation holds.
"""
from __future__ import annotations

import numpy as np

from shipid.environment.harmonics import harmonic_sums
from shipid.environment.spectra import WIND_SPECTRA, mean_wind_at_height, wind_spectrum

__all__ = ["GustRealisation", "DEFAULT_F_RANGE"]

DEFAULT_F_RANGE = (1e-4, 1.0)  # Hz
_HEIGHT_DEPENDENT = ("npd", "api")


class GustRealisation:
    """One realisation of the gusty wind speed at height ``z`` (m).

    ``mean_speed``: U0, the 1-hour mean at 10 m (m/s); ``spectrum``: ``"npd" | "api" | "harris" |
    "davenport"``; ``n`` components over ``f_range`` (Hz); ``params``: the spectrum's constants.
    :attr:`mean` is the mean speed of the series: U(z) of ISO 19901-1 for the height-dependent NPD
    and API spectra (= U0 at z = 10 m), U0 for Harris and Davenport (10 m forms; z ignored).
    """

    def __init__(self, mean_speed: float, spectrum: str = "npd", z: float = 10.0, n: int = 200, seed=0,
                 f_range: tuple[float, float] = DEFAULT_F_RANGE, **params):
        key = str(spectrum).lower()
        if key not in WIND_SPECTRA:
            raise ValueError(f"unknown wind spectrum '{spectrum}' (expected one of {', '.join(WIND_SPECTRA)})")
        n = int(n)
        if n < 1:
            raise ValueError(f"need at least one gust component, got n={n}")
        lo, hi = float(f_range[0]), float(f_range[1])
        if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 < lo < hi):
            raise ValueError(f"f_range must be 0 < low < high (Hz), got {f_range!r}")
        self.spectrum = key
        self.mean_speed = float(mean_speed)
        self.z = float(z)
        self.params = dict(params)
        self.mean = mean_wind_at_height(self.mean_speed, self.z) if key in _HEIGHT_DEPENDENT else self.mean_speed
        rng = np.random.default_rng(seed)
        edges = np.geomspace(lo, hi, n + 1)
        width = np.diff(edges)
        self.frequency = edges[:-1] + rng.random(n) * width
        self.phase = rng.uniform(0.0, 2.0 * np.pi, n)
        density = wind_spectrum(key, self.frequency, self.mean_speed, self.z, **params)
        self.amplitude = np.sqrt(2.0 * density * width)
        self.f_range = (lo, hi)
        for array in (self.frequency, self.phase, self.amplitude):
            array.setflags(write=False)

    @property
    def variance(self) -> float:
        """Variance of the realised gust, ½ Σ a_i² ((m/s)²)."""
        return 0.5 * float(np.sum(self.amplitude ** 2))

    def gust(self, t) -> np.ndarray:
        """The fluctuation V(t) − V̄ (m/s) at times ``t`` (s, any shape)."""
        value, _ = harmonic_sums(t, 2.0 * np.pi * self.frequency, self.phase, self.amplitude, sines=False)
        return value

    def speed(self, t) -> np.ndarray:
        """Wind speed V(t) = V̄ + gust (m/s) at times ``t`` (s, any shape)."""
        return self.mean + self.gust(t)

"""Wave and wind-gust spectra (one-sided), the inputs of the time-domain realisations in
:mod:`shipid.environment.seastate` and :mod:`shipid.environment.gusts`.

Wave spectra are S(ω) in m²·s/rad (ω in rad/s), so that m0 = ∫ S dω (m²) and Hs = 4√m0.
Wind gust spectra are S(f) in (m/s)²/Hz (f in Hz), so that the gust variance σ² = ∫ S df (m²/s²).
The ω form of a wind spectrum is S(ω) = S(f = ω/2π)/(2π) in (m/s)²·s/rad (same variance), given by
:func:`wind_spectrum_omega`.

Wave spectra
------------
Modified Pierson–Moskowitz (ITTC/ISSC, Bretschneider) in Hs and Tp, ω_p = 2π/Tp::

    S_PM(ω) = (5/16) Hs² ω_p⁴ ω⁻⁵ exp(−(5/4)(ω_p/ω)⁴)

(identical to A ω⁻⁵ exp(−B ω⁻⁴) with A = 487 Hs²/Tp⁴, B = 1949/Tp⁴; m0 = Hs²/16 exactly).
JONSWAP in the DNV-RP-C205 form::

    S_J(ω) = A_γ S_PM(ω) γ^exp(−(ω − ω_p)²/(2 σ² ω_p²)),   A_γ = 1 − 0.287 ln γ,
    σ = 0.07 for ω ≤ ω_p, 0.09 for ω > ω_p.

A_γ is DNV's approximate normalisation: 4√m0 is Hs within 0.2 % for 1 ≤ γ ≤ 5 (0.9 % at γ = 7).
``gamma=None`` takes DNV-RP-C205's default from k = Tp/√Hs (Tp in s, Hs in m): γ = 5 for k ≤ 3.6,
exp(5.75 − 1.15 k) for 3.6 < k < 5, 1 for k ≥ 5.

Wind gust spectra (along-wind component)
----------------------------------------
``mean_speed`` is always U0, the 1-hour mean wind speed at 10 m; ``z`` (m) is the height of interest.

* ``"npd"`` — NPD/Frøya (ISO 19901-1, NORSOK N-003, DNV-RP-C205), n = 0.468::

      S(f) = 320 (U0/10)² (z/10)^0.45 / (1 + f̃ⁿ)^(5/(3n)),  f̃ = 172 f (z/10)^(2/3) (U0/10)^(−3/4)

* ``"api"`` — API RP 2A (20th ed.) spectrum, f_p = a U(z)/z with a = 0.025 (0.01 ≤ a ≤ 0.1)::

      S(f) = σ(z)² / (f_p (1 + 1.5 f/f_p)^(5/3)),   σ(z) = I(z) U(z),
      I(z) = 0.15 (z/20)^(−0.125) for z ≤ 20 m, 0.15 (z/20)^(−0.275) above.

  We put the 1.5 inside the 5/3 power because that form integrates to exactly σ(z)²
  (∫₀^∞ (1 + 1.5x)^(−5/3) dx = 1), which is what a spectrum built on a turbulence intensity must
  do; the variant 1 + 1.5 (f/f_p)^(5/3) seen in some codes would hold ≈ 1.55 σ².  U(z) is the ISO 19901-1 mean
  profile (:func:`mean_wind_at_height`), which API RP 2A-WSD shares.
* ``"harris"`` — Harris (1971), L = 1800 m, κ = 0.0025 (surface drag coefficient)::

      S(f) = 4 κ L U0 / (2 + x²)^(5/6),   x = f L/U0      (not meant for f < ~0.01 Hz)

* ``"davenport"`` — Davenport (1961), L = 1200 m, κ = 0.0025::

      S(f) = 4 κ L U0 x / (1 + x²)^(4/3),   x = f L/U0    (σ² = 6 κ U0²)

  Harris and Davenport are height-independent forms written for the 10 m wind; ``z`` is ignored.
"""
from __future__ import annotations

import numpy as np

__all__ = [
    "pierson_moskowitz",
    "jonswap",
    "dnv_default_gamma",
    "wave_spectrum",
    "WAVE_SPECTRA",
    "npd_spectrum",
    "api_spectrum",
    "harris_spectrum",
    "davenport_spectrum",
    "wind_spectrum",
    "wind_spectrum_omega",
    "mean_wind_at_height",
    "WIND_SPECTRA",
]

NPD_N = 0.468


def _check_sea(hs, tp):
    hs, tp = float(hs), float(tp)
    if not (np.isfinite(hs) and hs >= 0.0):
        raise ValueError(f"Hs must be a finite number >= 0 m, got {hs!r}")
    if not (np.isfinite(tp) and tp > 0.0):
        raise ValueError(f"Tp must be a finite number > 0 s, got {tp!r}")
    return hs, tp


def pierson_moskowitz(omega, hs: float, tp: float) -> np.ndarray:
    """Modified Pierson–Moskowitz S(ω) (m²·s/rad) for Hs (m), Tp (s) at ω (rad/s); 0 at ω ≤ 0."""
    hs, tp = _check_sea(hs, tp)
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * np.pi / tp
    pos = w > 0.0
    # ω⁻⁵ overflows at tiny ω while the exponential underflows first; evaluate only where ω > 0
    safe = np.where(pos, w, 1.0)
    value = 0.3125 * hs ** 2 * wp ** 4 * safe ** -5 * np.exp(-1.25 * (wp / safe) ** 4)
    return np.where(pos, value, 0.0)


def dnv_default_gamma(hs: float, tp: float) -> float:
    """DNV-RP-C205 default JONSWAP peak enhancement γ from k = Tp/√Hs (Tp in s, Hs in m)."""
    hs, tp = _check_sea(hs, tp)
    if hs == 0.0:
        return 1.0
    k = tp / np.sqrt(hs)
    if k <= 3.6:
        return 5.0
    if k >= 5.0:
        return 1.0
    return float(np.exp(5.75 - 1.15 * k))


def jonswap(omega, hs: float, tp: float, gamma: float | None = None) -> np.ndarray:
    """JONSWAP S(ω) (m²·s/rad), DNV form; ``gamma=None`` uses :func:`dnv_default_gamma`."""
    hs, tp = _check_sea(hs, tp)
    g = dnv_default_gamma(hs, tp) if gamma is None else float(gamma)
    if not (np.isfinite(g) and g >= 1.0):
        raise ValueError(f"JONSWAP gamma must be >= 1, got {gamma!r}")
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * np.pi / tp
    sigma = np.where(w <= wp, 0.07, 0.09)
    peak = g ** np.exp(-((w - wp) ** 2) / (2.0 * sigma ** 2 * wp ** 2))
    return (1.0 - 0.287 * np.log(g)) * pierson_moskowitz(w, hs, tp) * peak


WAVE_SPECTRA = {"jonswap": jonswap, "pm": pierson_moskowitz}


def wave_spectrum(kind: str, omega, hs: float, tp: float, gamma: float | None = None) -> np.ndarray:
    """S(ω) (m²·s/rad) of ``kind`` = ``"jonswap"`` or ``"pm"``; ``gamma`` only applies to JONSWAP."""
    key = str(kind).lower()
    if key not in WAVE_SPECTRA:
        raise ValueError(f"unknown wave spectrum '{kind}' (expected one of {', '.join(WAVE_SPECTRA)})")
    if key == "pm":
        return pierson_moskowitz(omega, hs, tp)
    return jonswap(omega, hs, tp, gamma)


# --- wind ---------------------------------------------------------------------------------------

def _check_wind(f, mean_speed, z):
    f = np.asarray(f, dtype=float)
    if np.any(f < 0.0):
        raise ValueError("wind spectrum frequencies must be >= 0 Hz")
    u0, z = float(mean_speed), float(z)
    if not (np.isfinite(u0) and u0 >= 0.0):
        raise ValueError(f"mean wind speed must be a finite number >= 0 m/s, got {mean_speed!r}")
    if not (np.isfinite(z) and z > 0.0):
        raise ValueError(f"height z must be > 0 m, got {z!r}")
    return f, u0, z


def mean_wind_at_height(mean_speed: float, z: float = 10.0) -> float:
    """ISO 19901-1 1-hour mean at height z (m): U(z) = U0 [1 + C ln(z/10)], C = 0.0573 √(1 + 0.148 U0)."""
    u0, z = float(mean_speed), float(z)
    c = 5.73e-2 * np.sqrt(1.0 + 0.148 * u0)
    return u0 * (1.0 + c * np.log(z / 10.0))


def npd_spectrum(f, mean_speed: float, z: float = 10.0) -> np.ndarray:
    """NPD/Frøya S(f) in (m/s)²/Hz; ``mean_speed`` = 1-hour mean at 10 m (m/s), z (m)."""
    f, u0, z = _check_wind(f, mean_speed, z)
    if u0 == 0.0:
        return np.zeros_like(f)
    ftil = 172.0 * f * (z / 10.0) ** (2.0 / 3.0) * (u0 / 10.0) ** -0.75
    return 320.0 * (u0 / 10.0) ** 2 * (z / 10.0) ** 0.45 / (1.0 + ftil ** NPD_N) ** (5.0 / (3.0 * NPD_N))


def api_spectrum(f, mean_speed: float, z: float = 10.0, a: float = 0.025) -> np.ndarray:
    """API RP 2A S(f) in (m/s)²/Hz (form and choice in the module docstring); a: 0.01–0.1."""
    f, u0, z = _check_wind(f, mean_speed, z)
    if not 0.01 <= a <= 0.1:
        raise ValueError(f"API spectrum parameter a must be within [0.01, 0.1], got {a!r}")
    uz = mean_wind_at_height(u0, z)
    if uz <= 0.0:
        return np.zeros_like(f)
    intensity = 0.15 * (z / 20.0) ** (-0.125 if z <= 20.0 else -0.275)
    fp = a * uz / z
    return (intensity * uz) ** 2 / (fp * (1.0 + 1.5 * f / fp) ** (5.0 / 3.0))


def harris_spectrum(f, mean_speed: float, z: float = 10.0, kappa: float = 0.0025,
                    length: float = 1800.0) -> np.ndarray:
    """Harris S(f) in (m/s)²/Hz for the 10 m mean U0 (m/s); z is ignored (height-independent form)."""
    f, u0, _ = _check_wind(f, mean_speed, z)
    if u0 == 0.0:
        return np.zeros_like(f)
    x = f * length / u0
    return 4.0 * kappa * length * u0 / (2.0 + x ** 2) ** (5.0 / 6.0)


def davenport_spectrum(f, mean_speed: float, z: float = 10.0, kappa: float = 0.0025,
                       length: float = 1200.0) -> np.ndarray:
    """Davenport S(f) in (m/s)²/Hz for the 10 m mean U0 (m/s); z is ignored (height-independent form)."""
    f, u0, _ = _check_wind(f, mean_speed, z)
    if u0 == 0.0:
        return np.zeros_like(f)
    x = f * length / u0
    return 4.0 * kappa * length * u0 * x / (1.0 + x ** 2) ** (4.0 / 3.0)


WIND_SPECTRA = {"npd": npd_spectrum, "api": api_spectrum, "harris": harris_spectrum,
                "davenport": davenport_spectrum}


def wind_spectrum(kind: str, f, mean_speed: float, z: float = 10.0, **params) -> np.ndarray:
    """Gust spectrum S(f) in (m/s)²/Hz of ``kind`` in ``"npd" | "api" | "harris" | "davenport"``.

    ``mean_speed``: 1-hour mean at 10 m (m/s); ``z``: height (m); ``params``: the form's own
    constants (``a`` for API; ``kappa``, ``length`` for Harris and Davenport).
    """
    key = str(kind).lower()
    if key not in WIND_SPECTRA:
        raise ValueError(f"unknown wind spectrum '{kind}' (expected one of {', '.join(WIND_SPECTRA)})")
    return WIND_SPECTRA[key](f, mean_speed, z, **params)


def wind_spectrum_omega(kind: str, omega, mean_speed: float, z: float = 10.0, **params) -> np.ndarray:
    """The same spectrum per rad/s: S(ω) = S(f = ω/2π)/(2π) in (m/s)²·s/rad, ω in rad/s."""
    omega = np.asarray(omega, dtype=float)
    return wind_spectrum(kind, omega / (2.0 * np.pi), mean_speed, z, **params) / (2.0 * np.pi)

"""Mean wave drift loads and sea-state relations.

``PaperWaveDrift`` follows Mahfouz (2007) eqs. (5)–(6) (after MPT/OPL 2000): the mean drift on a
reflecting waterline of width ℓ is ½ρ g ℓ ζ² in regular waves (ζ the amplitude) and ½ρ g ℓ Hs²/8 in an
irregular sea.  We apply it to the projected waterline: ℓ = B against the surge component (cos²θ) and
ℓ = Los (or L) against the sway component (sin²θ) — the oblique-incidence factor of a reflecting wall.
``DnvWaveDrift`` is the DNV-ST-0111 Level 1 empirical formula (3.7).
Loads are [X, Y, N] in the body frame; directions are where the waves come FROM (rad).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shipid.environment.frames import dnv_to_body, fold_direction
from shipid.environment.hull import HullData
from shipid.environment.constants import RHO_SEAWATER, RHO_WATER_DNV

__all__ = ["PaperWaveDrift", "DnvWaveDrift", "hs_from_wind", "tp_from_hs_pm", "HS_WIND_SEA"]

HS_WIND_SEA = 0.21  # Hs = 0.21 V²/g, fully developed Pierson–Moskowitz sea (MSS hs2vw.m)


def hs_from_wind(speed, g: float = 9.81, coefficient: float = HS_WIND_SEA) -> np.ndarray:
    """Significant wave height (m) of a fully developed wind sea for wind speed ``speed`` (m/s)."""
    return coefficient * np.asarray(speed, dtype=float) ** 2 / g


def tp_from_hs_pm(hs, g: float = 9.81) -> np.ndarray:
    """Peak period (s) of the Pierson–Moskowitz sea with that Hs: ω_p = 0.877 g/U, U from Hs = 0.21U²/g."""
    u = np.sqrt(np.maximum(np.asarray(hs, dtype=float), 0.0) * g / HS_WIND_SEA)
    return 2.0 * np.pi * u / (0.877 * g)


@dataclass(frozen=True)
class PaperWaveDrift:
    """Eq. (6) (irregular, default) or eq. (5) (regular) of the CPPP paper on the projected waterline."""

    breadth: float
    length: float
    x_centre: float = 0.0
    rho: float = RHO_SEAWATER
    g: float = 9.81
    regular: bool = False

    @classmethod
    def from_hull(cls, hull: HullData, regular: bool = False, g: float = 9.81) -> "PaperWaveDrift":
        length = float(hull.values.get("Los") or hull.get("L", "the wave drift formula"))
        return cls(float(hull.get("B", "the wave drift formula")), length,
                   float(hull.values.get("x_Los", 0.0)), float(hull.values.get("rho", RHO_SEAWATER)), g, regular)

    def unit(self, theta) -> np.ndarray:
        """Load per (wave height)² in N/m² (and N·m/m²): per Hs² (irregular) or per H² (regular)."""
        theta = np.asarray(theta, dtype=float)
        # irregular: mean ζ² = Hs²/8; regular: ζ = H/2, ζ² = H²/4
        per_h2 = 0.5 * self.rho * self.g * (0.25 if self.regular else 0.125)
        c, s = np.cos(theta), np.sin(theta)
        x = -per_h2 * self.breadth * c * np.abs(c)     # waves push where they travel: towards θ + π
        y = -per_h2 * self.length * s * np.abs(s)
        return np.stack([x, y, y * self.x_centre], axis=-1)

    def load(self, theta, hs, tp=None) -> np.ndarray:
        return np.asarray(hs, dtype=float)[..., None] ** 2 * self.unit(theta)


def _f_period(tprime):
    tprime = np.asarray(tprime, dtype=float)
    safe = np.maximum(tprime, 1.0)
    return np.where(tprime < 1.0, 1.0, safe ** -3 * np.exp(1.0 - safe ** -3))


@dataclass(frozen=True)
class DnvWaveDrift:
    """DNV-ST-0111 Level 1 mean wave drift (3.7): PM sea with cos² spreading, Tp = 1.4049 Tz."""

    breadth: float
    lpp: float
    los: float
    x_los: float
    bow_angle: float            # rad
    aft_waterplane_area: float  # m²
    rho: float = RHO_WATER_DNV
    g: float = 9.81

    @classmethod
    def from_hull(cls, hull: HullData, g: float = 9.81) -> "DnvWaveDrift":
        need = "the DNV-ST-0111 Level 1 wave drift formula"
        return cls(float(hull.get("B", need)), float(hull.get("L", need)), float(hull.get("Los", need)),
                   float(hull.get("x_Los", need)),
                   math.radians(float(hull.get("bow_angle_deg", need))),
                   float(hull.get("aft_waterplane_area", need)), RHO_WATER_DNV, g)

    def load(self, theta, hs, tp) -> np.ndarray:
        """Mean drift [X, Y, N] (N, N·m) for Hs (m) and Tp (s); arrays broadcast."""
        theta, hs, tp = np.broadcast_arrays(np.asarray(theta, float), np.asarray(hs, float), np.asarray(tp, float))
        d = fold_direction(theta)
        cwl = np.clip(self.aft_waterplane_area / (0.5 * self.lpp * self.breadth), 0.85, 1.15)
        h1a = 0.8 * self.bow_angle ** 0.45
        h1b = 0.7 * cwl ** 2
        h1 = h1a + d / np.pi * (h1b - h1a)
        h2 = 0.05 + 0.95 * np.arctan(1.45 * (d - 1.75))
        tz = tp / 1.4049
        with np.errstate(divide="ignore", invalid="ignore"):
            f_surge = _f_period(tz / (0.9 * self.lpp ** 0.33))
            f_sway = _f_period(tz / (0.75 * self.breadth ** 0.5))
        q = 0.5 * self.rho * self.g * hs ** 2
        fx = q * self.breadth * 0.09 * h1 * h2 * f_surge
        fy = q * self.los * 0.09 * np.sin(theta) * f_sway
        mz = fy * (self.x_los + (0.05 - 0.14 * d / np.pi) * self.los)
        return dnv_to_body(np.stack([fx, fy, mz], axis=-1))

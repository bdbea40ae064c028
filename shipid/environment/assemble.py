"""The environment of a study assembled from load models by name, as load paths and pointwise loads.

Shared by the pipelines: the capability limit solver walks its load paths, the DP simulator and the
mooring study evaluate its load models at the relative directions of the moment.

For a heading θ (wind, waves and current collinear by default; offsets allowed) and a current speed
Vc, the environmental load as a function of s = V² (V the wind speed, m/s) is

    L(s) = c + s·w + s²·d

with c the current load (and the drift of a fixed sea state), w the wind load per V², and d the drift
per V⁴ when the sea is tied to the wind by Hs = k·V²/g with a drift ∝ Hs² (the CPPP paper's formula).
Paths that are not polynomial in s (DNV's period-dependent drift with a wind sea, Table 2-1
interpolation) are evaluated pointwise through ``loads_at``.  Everything is in the body frame.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shipid.environment import (
    BuildingBlockWind, CoefficientCurrent, CoefficientWind, DnvCurrent, DnvWaveDrift, DnvWind,
    ModelCurrent, PaperWaveDrift, hs_from_wind, tp_from_hs_pm,
)
from shipid.environment.hull import HullData
from shipid.environment.waves import HS_WIND_SEA
from shipid.errors import InputError

__all__ = ["Environment", "build_environment"]


@dataclass
class Environment:
    """Load models and how the sea relates to the wind.

    waves: 'wind-sea' (Hs = hs_coefficient·V²/g), 'none', or a number (fixed Hs, m);
    tp: fixed peak period (s) for a fixed Hs (default: the PM relation); offsets in rad are added to θ
    for the wave and current directions (0 = collinear).
    """

    wind: object
    current: object
    drift: object | None
    waves: object = "wind-sea"
    tp: float | None = None
    hs_coefficient: float = HS_WIND_SEA
    g: float = 9.81
    wave_offset: float = 0.0
    current_offset: float = 0.0
    dynamic_factor: float = 1.0

    @property
    def polynomial(self) -> bool:
        """True when L(s) = c + s w + s² d exactly (then the limit is found in closed form)."""
        return self.waves == "none" or self.drift is None or not (
            self.waves == "wind-sea" and isinstance(self.drift, DnvWaveDrift))

    def sea(self, speed):
        """(Hs, Tp) for wind speed(s) ``speed`` (m/s)."""
        speed = np.asarray(speed, float)
        if self.waves == "none" or self.drift is None:
            return np.zeros_like(speed), np.zeros_like(speed)
        if self.waves == "wind-sea":
            hs = hs_from_wind(speed, self.g, self.hs_coefficient)
            return hs, tp_from_hs_pm(hs, self.g)
        hs = np.full_like(speed, float(self.waves))
        return hs, np.full_like(speed, self.tp if self.tp else float(tp_from_hs_pm(float(self.waves), self.g)))

    def current_load(self, theta, vc) -> np.ndarray:
        theta = np.asarray(theta, float) + self.current_offset
        return self.current.load(theta, np.broadcast_to(np.asarray(vc, float), theta.shape))

    def components(self, theta, vc, speed) -> dict:
        """Loads (M, 3) of wind, wave and current at wind speed ``speed`` (no dynamic factor)."""
        theta = np.asarray(theta, float)
        speed = np.broadcast_to(np.asarray(speed, float), theta.shape)
        wind = self.wind.load(theta, speed)
        hs, tp = self.sea(speed)
        wave = np.zeros_like(wind) if self.waves == "none" or self.drift is None else \
            self.drift.load(theta + self.wave_offset, hs, tp)
        return {"wind": wind, "wave": wave, "current": self.current_load(theta, vc)}

    def loads_at(self, theta, vc, speed) -> np.ndarray:
        comp = self.components(theta, vc, speed)
        return self.dynamic_factor * (comp["wind"] + comp["wave"] + comp["current"])

    def path(self, theta, vc):
        """(c, w, d), each (M, 3): the environmental load is c + s·w + s²·d with s = V² (polynomial only)."""
        theta = np.asarray(theta, float)
        k = self.dynamic_factor
        c = self.current_load(theta, vc)
        w = self.wind.unit(theta)
        d = np.zeros_like(w)
        if self.drift is not None and self.waves != "none":
            if self.waves == "wind-sea":
                a = self.hs_coefficient / self.g
                d = a * a * self.drift.unit(theta + self.wave_offset)
            else:
                hs, tp = self.sea(np.zeros_like(theta))
                c = c + self.drift.load(theta + self.wave_offset, hs, tp)
        return k * c, k * w, k * d


def build_environment(hull: HullData, *, vessel=None, wind="dnv", current="model", drift="paper",
                      waves="wind-sea", tp=None, dynamic_factor=1.0, wave_offset_deg=0.0,
                      current_offset_deg=0.0, g=9.81, vessel_file=None) -> Environment:
    """Assemble the load models by name.

    wind: 'dnv' | 'blocks' | 'coefficients'; current: 'model' (the vessel file's hydrodynamic model) |
    'dnv' | 'coefficients'; drift: 'paper' | 'paper-regular' | 'dnv'.
    """
    winds = {"dnv": DnvWind, "blocks": BuildingBlockWind, "coefficients": CoefficientWind}
    if wind not in winds:
        raise InputError(f"unknown wind model '{wind}'", column="wind", expected=" | ".join(winds))
    wind_model = winds[wind].from_hull(hull)
    if current == "model":
        if vessel is None:
            raise InputError("current_model = 'model' needs a vessel file", column="current_model",
                             expected="a vessel file, or current_model = 'dnv' (--current-model dnv)")
        current_model = ModelCurrent(vessel, source=vessel_file)
    elif current == "dnv":
        current_model = DnvCurrent.from_hull(hull)
    elif current == "coefficients":
        current_model = CoefficientCurrent.from_hull(hull)
    else:
        raise InputError(f"unknown current model '{current}'", column="current", expected="model | dnv | coefficients")
    if isinstance(waves, str) and waves not in ("wind-sea", "none"):
        try:
            waves = float(waves)
        except ValueError as exc:
            raise InputError(f"unknown waves '{waves}'", column="waves", expected="wind-sea | none | Hs in metres") from exc
    if not isinstance(waves, str) and (not np.isfinite(waves) or waves < 0):
        raise InputError("Hs must be a non-negative number", column="waves", expected="Hs ≥ 0 (m)")
    drift_model = None
    if waves != "none":
        if drift == "paper":
            drift_model = PaperWaveDrift.from_hull(hull, regular=False, g=g)
        elif drift == "paper-regular":
            drift_model = PaperWaveDrift.from_hull(hull, regular=True, g=g)
        elif drift == "dnv":
            drift_model = DnvWaveDrift.from_hull(hull, g=g)
        else:
            raise InputError(f"unknown wave drift formula '{drift}'", column="drift", expected="paper | paper-regular | dnv")
    return Environment(wind_model, current_model, drift_model, waves, tp, HS_WIND_SEA, g,
                       np.radians(wave_offset_deg), np.radians(current_offset_deg), dynamic_factor)

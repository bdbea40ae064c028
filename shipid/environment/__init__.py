"""Environmental loads on a vessel: wind, wave drift and current (shared by capability, DP and mooring).

Conventions (DESIGN.md §2): SI units; body frame x forward, y to starboard, z down; a load is the
array ``[X, Y, N]`` (N, N, N·m) of the environment on the hull, N positive bow to starboard.
Directions are where the environment comes FROM, relative to the bow, clockwise, in radians:
0 = head-on, π/2 = from starboard.  Formulas written in DNV-ST-0111's frame (y to port, z up) are
converted at the boundary by :mod:`shipid.environment.frames`.
"""
from shipid.environment.frames import dnv_to_body, fold_direction
from shipid.environment.hull import HullData, resolve_hull
from shipid.environment.wind import BuildingBlockWind, CoefficientWind, DnvWind, WIND_MODELS
from shipid.environment.waves import (
    DnvWaveDrift,
    PaperWaveDrift,
    hs_from_wind,
    tp_from_hs_pm,
)
from shipid.environment.current import DnvCurrent, ModelCurrent, CoefficientCurrent
from shipid.environment.spectra import (
    pierson_moskowitz,
    jonswap,
    dnv_default_gamma,
    wave_spectrum,
    wind_spectrum,
    wind_spectrum_omega,
    mean_wind_at_height,
)
from shipid.environment.seastate import WaveComponents, sea_components, newman_drift
from shipid.environment.rao import RAOTable, SimpleRAO, load_rao_table, wave_frequency_motion
from shipid.environment.gusts import GustRealisation

__all__ = [
    "dnv_to_body",
    "fold_direction",
    "HullData",
    "resolve_hull",
    "BuildingBlockWind",
    "CoefficientWind",
    "DnvWind",
    "WIND_MODELS",
    "DnvWaveDrift",
    "PaperWaveDrift",
    "hs_from_wind",
    "tp_from_hs_pm",
    "DnvCurrent",
    "ModelCurrent",
    "CoefficientCurrent",
    "pierson_moskowitz",
    "jonswap",
    "dnv_default_gamma",
    "wave_spectrum",
    "wind_spectrum",
    "wind_spectrum_omega",
    "mean_wind_at_height",
    "WaveComponents",
    "sea_components",
    "newman_drift",
    "RAOTable",
    "SimpleRAO",
    "load_rao_table",
    "wave_frequency_motion",
    "GustRealisation",
]

"""Wind loads: the building-block formula of the CPPP paper, OCIMF-style coefficient tables, DNV L1.

Every model gives the load per unit wind speed squared, ``unit(theta) -> (..., 3)`` [X, Y, N] in
N/(m/s)², N·m/(m/s)², so that the load is ``V² · unit(theta)``; ``load(theta, V)`` multiplies it out.
``theta`` is where the wind comes FROM (rad, clockwise from the bow).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shipid.environment.frames import dnv_to_body, fold_direction
from shipid.environment.hull import HullData
from shipid.errors import InputError
from shipid.environment.constants import RHO_AIR, RHO_AIR_DNV

__all__ = ["BuildingBlockWind", "CoefficientWind", "DnvWind", "WIND_MODELS", "height_coefficient", "periodic_table"]

# Height coefficients C_h of the building-block method (API RP 2P / ABS MODU), by the height of the
# block's centroid above the waterline.  [M]: tabulated from the classic rule tables (50 ft bands).
_HEIGHT_BANDS_M = np.array([15.3, 30.5, 46.0, 61.0, 76.0, 91.5, 106.5, 122.0, 137.0, 152.5, 167.5, 183.0, 198.0, 213.5, 228.5, 244.0])
_HEIGHT_COEFF = np.array([1.00, 1.10, 1.20, 1.30, 1.37, 1.43, 1.48, 1.52, 1.56, 1.60, 1.63, 1.67, 1.70, 1.72, 1.75, 1.77, 1.79])

# Shape coefficients C_s by block kind (same sources, [M]); a number may be given instead.
SHAPE_COEFFICIENTS = {
    "sphere": 0.4, "cylinder": 0.5, "hull": 1.0, "deckhouse": 1.0, "flat": 1.0, "clustered_deckhouses": 1.1,
    "isolated_shapes": 1.5, "derrick": 1.25, "under_deck": 1.3, "wires": 1.2, "containers": 1.0,
}

C_W = 0.615  # N s²/m⁴, the paper's wind coefficient (½ ρ_air with ρ_air ≈ 1.23 kg/m³), eq. (1)


def height_coefficient(height_m) -> np.ndarray:
    """C_h for a block whose centroid is ``height_m`` metres above the waterline."""
    return _HEIGHT_COEFF[np.searchsorted(_HEIGHT_BANDS_M, np.asarray(height_m, dtype=float), side="right")]


@dataclass(frozen=True)
class BuildingBlockWind:
    """Eqs. (1)–(4) of Mahfouz (2007) (after API RP 2P, 1987).

    ``blocks``: sequence of dicts with ``area`` (m²), ``height`` (m, centroid above the waterline),
    ``shape`` (name in :data:`SHAPE_COEFFICIENTS` or a number), ``side`` (``frontal`` or ``lateral``)
    and, for lateral blocks, ``x`` (m, centroid) for the yaw moment.
    F_WX = C_w Σ C_s C_h A over frontal blocks, F_WY over lateral blocks, and for a wind going towards
    γ = θ + π the resultant is F(γ) = F_WX·2cos²γ/(1+cos²γ) + F_WY·2sin²γ/(1+sin²γ), along γ (eqs. 2–4).
    The moment is the lateral force times the force-weighted centroid of the lateral blocks.
    """

    fx_unit: float       # F_WX / V², N/(m/s)²
    fy_unit: float       # F_WY / V²
    x_lateral: float     # m

    @classmethod
    def from_blocks(cls, blocks, c_w: float = C_W) -> "BuildingBlockWind":
        fx = fy = moment = 0.0
        for k, block in enumerate(blocks):
            try:
                area = float(block["area"])
                height = float(block.get("height", 0.0))
                shape = block.get("shape", 1.0)
                side = block.get("side", "lateral")
            except (KeyError, TypeError, ValueError) as exc:
                raise InputError(f"wind block {k} is malformed: {exc}", column="wind_blocks",
                                 expected="area, height, shape, side [, x]") from exc
            cs = SHAPE_COEFFICIENTS.get(shape) if isinstance(shape, str) else float(shape)
            if cs is None:
                raise InputError(f"wind block {k}: unknown shape '{shape}'", column="wind_blocks",
                                 expected="a number or one of " + ", ".join(SHAPE_COEFFICIENTS))
            f = c_w * cs * float(height_coefficient(height)) * area
            if side == "frontal":
                fx += f
            elif side == "lateral":
                fy += f
                moment += f * float(block.get("x", 0.0))
            else:
                raise InputError(f"wind block {k}: side must be 'frontal' or 'lateral'", column="wind_blocks")
        return cls(fx, fy, moment / fy if fy > 0 else 0.0)

    @classmethod
    def from_hull(cls, hull: HullData) -> "BuildingBlockWind":
        """Blocks from ``hull.wind_blocks``, or two blocks made of the projected areas and heights."""
        if hull.has("wind_blocks"):
            return cls.from_blocks(hull.get("wind_blocks"))
        blocks = [
            {"area": hull.get("frontal_wind_area", "the building-block wind"), "side": "frontal",
             "height": hull.values.get("z_frontal_wind", 0.0), "shape": "hull"},
            {"area": hull.get("lateral_wind_area", "the building-block wind"), "side": "lateral",
             "height": hull.values.get("z_lateral_wind", 0.0), "shape": "hull",
             "x": hull.values.get("x_lateral_wind", 0.0)},
        ]
        return cls.from_blocks(blocks)

    def unit(self, theta) -> np.ndarray:
        theta = np.asarray(theta, dtype=float)
        c2, s2 = np.cos(theta) ** 2, np.sin(theta) ** 2
        f = self.fx_unit * 2.0 * c2 / (1.0 + c2) + self.fy_unit * 2.0 * s2 / (1.0 + s2)
        # the force goes where the wind goes: towards θ + π in the body frame (y to starboard)
        x = -f * np.cos(theta)
        y = -f * np.sin(theta)
        return np.stack([x, y, y * self.x_lateral], axis=-1)

    def load(self, theta, speed) -> np.ndarray:
        return np.asarray(speed, dtype=float)[..., None] ** 2 * self.unit(theta)


def periodic_table(table, file=None):
    """Parse a coefficient table ``{"direction_deg": [...], "CX": [...], "CY": [...], "CN": [...]}``.

    Directions in degrees, coming from, clockwise; coefficients in the body frame.  A table that stops
    at 180° is mirrored for port-side directions (CX even, CY and CN odd in θ).
    """
    try:
        deg = np.asarray(table["direction_deg"], dtype=float)
        cols = [np.asarray(table[k], dtype=float) for k in ("CX", "CY", "CN")]
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"coefficient table is malformed: {exc}", file=file,
                         expected="direction_deg, CX, CY, CN arrays of equal length") from exc
    if any(c.shape != deg.shape for c in cols) or deg.ndim != 1 or deg.size < 2 or np.any(np.diff(deg) <= 0):
        raise InputError("coefficient table: arrays must have equal length and increasing directions", file=file)
    if deg.max() <= 180.0 + 1e-9:
        mirror = deg[(deg > 0) & (deg < 180)][::-1]
        idx = [int(np.flatnonzero(deg == m)[0]) for m in mirror]
        deg = np.concatenate([deg, 360.0 - mirror])
        cols = [np.concatenate([c, s * c[idx]]) for c, s in zip(cols, (1.0, -1.0, -1.0))]
    return np.radians(deg), np.stack(cols, axis=-1)


def _interp_periodic(theta, rad, coeffs):
    t = np.mod(np.asarray(theta, dtype=float), 2.0 * np.pi)
    xp = np.concatenate([rad, rad[:1] + 2.0 * np.pi]) if rad[-1] < 2 * np.pi - 1e-12 else rad
    fp = np.concatenate([coeffs, coeffs[:1]]) if rad[-1] < 2 * np.pi - 1e-12 else coeffs
    if xp[0] > 0:
        xp = np.concatenate([[xp[-1] - 2 * np.pi], xp])
        fp = np.concatenate([fp[-1:], fp])
    return np.stack([np.interp(t, xp, fp[:, k]) for k in range(3)], axis=-1)


@dataclass(frozen=True)
class CoefficientWind:
    """OCIMF-style coefficients: X = q A_F CX(θ), Y = q A_L CY(θ), N = q A_L L CN(θ), q = ½ρ_air V²."""

    rad: np.ndarray
    coeffs: np.ndarray   # (n, 3)
    frontal_area: float
    lateral_area: float
    length: float
    rho_air: float = RHO_AIR

    @classmethod
    def from_hull(cls, hull: HullData) -> "CoefficientWind":
        rad, coeffs = periodic_table(hull.get("wind_coefficients", "the coefficient wind model"))
        return cls(rad, coeffs, float(hull.get("frontal_wind_area", "the coefficient wind model")),
                   float(hull.get("lateral_wind_area", "the coefficient wind model")), float(hull.get("L")),
                   float(hull.values.get("rho_air", RHO_AIR)))

    def unit(self, theta) -> np.ndarray:
        c = _interp_periodic(theta, self.rad, self.coeffs)
        scale = 0.5 * self.rho_air * np.array([self.frontal_area, self.lateral_area, self.lateral_area * self.length])
        return c * scale

    def load(self, theta, speed) -> np.ndarray:
        return np.asarray(speed, dtype=float)[..., None] ** 2 * self.unit(theta)


@dataclass(frozen=True)
class DnvWind:
    """DNV-ST-0111 Level 1 wind (3.5), written in DNV's frame and converted to the body frame."""

    frontal_area: float
    lateral_area: float
    x_lateral: float
    lpp: float
    rho_air: float = RHO_AIR_DNV

    @classmethod
    def from_hull(cls, hull: HullData) -> "DnvWind":
        need = "the DNV-ST-0111 Level 1 wind formula"
        return cls(float(hull.get("frontal_wind_area", need)), float(hull.get("lateral_wind_area", need)),
                   float(hull.get("x_lateral_wind", need)), float(hull.get("L", need)), RHO_AIR_DNV)

    def unit(self, theta) -> np.ndarray:
        theta = np.asarray(theta, dtype=float)
        q = 0.5 * self.rho_air
        fx = q * self.frontal_area * (-0.7 * np.cos(theta))
        fy = q * self.lateral_area * (0.9 * np.sin(theta))
        lever = self.x_lateral + 0.3 * (1.0 - 2.0 * fold_direction(theta) / np.pi) * self.lpp
        return dnv_to_body(np.stack([fx, fy, fy * lever], axis=-1))

    def load(self, theta, speed) -> np.ndarray:
        return np.asarray(speed, dtype=float)[..., None] ** 2 * self.unit(theta)


WIND_MODELS = {"dnv": DnvWind, "blocks": BuildingBlockWind, "coefficients": CoefficientWind}

"""Current loads: from the identified hydrodynamic model, DNV L1's empirical formula, or coefficients.

A current of speed Vc coming FROM direction θ (clockwise from the bow) is water moving towards θ + π:
in the body frame its velocity is −Vc·(cos θ, sin θ).  A hull held in place therefore moves relative to
the water with ν_r = ν − ν_water = +Vc·(cos θ, sin θ, 0, 0): a current from ahead (θ = 0) is the same as
the hull going ahead at u = Vc through still water, which is what the manoeuvring model knows.
Loads are [X, Y, N] (N, N, N·m) in the body frame.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shipid.environment.frames import dnv_to_body, fold_direction
from shipid.environment.hull import HullData
from shipid.environment.wind import _interp_periodic, periodic_table
from shipid.errors import InputError
from shipid.environment.constants import RHO_SEAWATER, RHO_WATER_DNV

__all__ = ["ModelCurrent", "DnvCurrent", "CoefficientCurrent", "relative_velocity"]


def relative_velocity(theta, speed) -> np.ndarray:
    """ν_r = [u, v, p, r] (m/s, rad/s) of a stationary hull relative to a current from ``theta``."""
    theta, speed = np.broadcast_arrays(np.asarray(theta, float), np.asarray(speed, float))
    zero = np.zeros_like(theta)
    return np.stack([speed * np.cos(theta), speed * np.sin(theta), zero, zero], axis=-1)


class ModelCurrent:
    """Current load = the vessel file's hydrodynamic model at the relative velocity of the water (r = p = 0).

    Refuses models that are not valid at low speed (e.g. Abkowitz expansions about U0): their forces at
    U → 0 are extrapolation, not physics.  Use ``DnvCurrent`` (``current = "dnv"``) for those.
    """

    def __init__(self, vessel, source=None):
        if not getattr(vessel, "valid_at_low_speed", False):
            kind = getattr(vessel, "model_kind", "this")
            raise InputError(
                f"the {kind} model of this vessel file is not valid at low speed (an expansion about the service "
                "speed U0), so it cannot give current loads at station-keeping speeds",
                file=source,
                column="current_model",
                expected="the DNV-ST-0111 Level 1 empirical current formula (--current-model dnv, or "
                         "current_model = \"dnv\" in the pipeline), or a vessel file whose model is valid at U → 0 "
                         "(e.g. the lagrangian one)",
            )
        self.vessel = vessel
        dofs = tuple(getattr(vessel, "dofs", ("X", "Y", "N")))
        # forces() returns (..., 4) = [X, Y, K, N] whatever the DOFs; keep surge, sway, yaw
        self._index = [0, 1, 3]
        self.dofs = dofs

    def load(self, theta, speed) -> np.ndarray:
        nu = relative_velocity(theta, speed)
        forces = np.asarray(self.vessel.forces(nu, phi=0.0), dtype=float)
        return forces[..., self._index]


@dataclass(frozen=True)
class DnvCurrent:
    """DNV-ST-0111 Level 1 current (3.6), in DNV's frame, converted to the body frame."""

    breadth: float
    draught: float
    lateral_area: float
    x_lateral: float
    lpp: float
    rho: float = RHO_WATER_DNV

    @classmethod
    def from_hull(cls, hull: HullData) -> "DnvCurrent":
        need = "the DNV-ST-0111 Level 1 current formula"
        return cls(float(hull.get("B", need)), float(hull.get("T", need)), float(hull.get("lateral_underwater_area", need)),
                   float(hull.get("x_lateral_underwater", need)), float(hull.get("L", need)), RHO_WATER_DNV)

    def unit(self, theta) -> np.ndarray:
        theta = np.asarray(theta, dtype=float)
        q = 0.5 * self.rho
        fx = q * self.breadth * self.draught * (-0.07 * np.cos(theta))
        fy = q * self.lateral_area * (0.6 * np.sin(theta))
        lever = self.x_lateral + np.clip(0.4 * (1.0 - 2.0 * fold_direction(theta) / np.pi), -0.2, 0.25) * self.lpp
        return dnv_to_body(np.stack([fx, fy, fy * lever], axis=-1))

    def load(self, theta, speed) -> np.ndarray:
        return np.asarray(speed, dtype=float)[..., None] ** 2 * self.unit(theta)


@dataclass(frozen=True)
class CoefficientCurrent:
    """Mahfouz (2007) eqs. (7)–(9): F_cx = ½ρ S_x C_x(θ) Vc², F_cy = ½ρ S_y C_y(θ) Vc², M = ½ρ S_y L C_c(θ) Vc²."""

    rad: np.ndarray
    coeffs: np.ndarray
    frontal_area: float     # S_x = B·T
    lateral_area: float     # S_y
    length: float
    rho: float = RHO_SEAWATER

    @classmethod
    def from_hull(cls, hull: HullData) -> "CoefficientCurrent":
        need = "the coefficient current model"
        rad, coeffs = periodic_table(hull.get("current_coefficients", need))
        return cls(rad, coeffs, float(hull.get("B", need)) * float(hull.get("T", need)),
                   float(hull.get("lateral_underwater_area", need)), float(hull.get("L", need)),
                   float(hull.values.get("rho", RHO_SEAWATER)))

    def unit(self, theta) -> np.ndarray:
        c = _interp_periodic(theta, self.rad, self.coeffs)
        return c * 0.5 * self.rho * np.array([self.frontal_area, self.lateral_area, self.lateral_area * self.length])

    def load(self, theta, speed) -> np.ndarray:
        return np.asarray(speed, dtype=float)[..., None] ** 2 * self.unit(theta)

"""The one table of units and the prime (SNAME) system.

Every quantity shipid handles has a *kind*; the kind fixes its SI unit and its prime scale
(``value_prime = value_SI / scale``).  This is the only module that knows these factors.

==========================  =========  ==================
kind                        SI unit    prime scale
==========================  =========  ==================
dimensionless, angle        -, rad     1
length                      m          L
time                        s          L / U
velocity                    m/s        U
angular_velocity            rad/s      U / L
acceleration                m/s^2      U^2 / L
angular_acceleration        rad/s^2    U^2 / L^2
mass                        kg         rho L^3 / 2
inertia                     kg m^2     rho L^5 / 2
force                       N          rho U^2 L^2 / 2
moment                      N m        rho U^2 L^3 / 2
==========================  =========  ==================
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["UNITS", "PrimeSystem", "DOF_KIND"]

UNITS = {
    "dimensionless": "-",
    "angle": "rad",
    "length": "m",
    "time": "s",
    "velocity": "m/s",
    "angular_velocity": "rad/s",
    "acceleration": "m/s^2",
    "angular_acceleration": "rad/s^2",
    "mass": "kg",
    "inertia": "kg m^2",
    "force": "N",
    "moment": "N m",
}

#: the kind of the generalised force of each degree of freedom
DOF_KIND = {"X": "force", "Y": "force", "K": "moment", "N": "moment"}


@dataclass(frozen=True)
class PrimeSystem:
    """SNAME prime system for a length ``L`` (m) and density ``rho`` (kg/m^3).

    ``U`` (m/s) may be a scalar or an array (one speed per sample).
    """

    L: float
    rho: float

    def scale(self, kind: str, U=1.0):
        L, rho = self.L, self.rho
        U = np.asarray(U, dtype=float)
        table = {
            "dimensionless": 1.0,
            "angle": 1.0,
            "length": L,
            "time": L / U,
            "velocity": U,
            "angular_velocity": U / L,
            "acceleration": U**2 / L,
            "angular_acceleration": U**2 / L**2,
            "mass": 0.5 * rho * L**3,
            "inertia": 0.5 * rho * L**5,
            "force": 0.5 * rho * U**2 * L**2,
            "moment": 0.5 * rho * U**2 * L**3,
        }
        try:
            return table[kind]
        except KeyError:
            raise ValueError(f"unknown quantity kind {kind!r}; known: {sorted(table)}") from None

    def to_prime(self, value, kind: str, U=1.0):
        return np.asarray(value, dtype=float) / self.scale(kind, U)

    def from_prime(self, value, kind: str, U=1.0):
        return np.asarray(value, dtype=float) * self.scale(kind, U)

"""Loads as functions of the relative direction, tabulated for compiled time-domain steps.

In a simulation the heading moves, so the wind and wave-drift loads are evaluated at the direction
relative to the bow *of the moment*.  The load models of :mod:`shipid.environment` are numpy code; a
compiled (casadi) step cannot call them, so each is sampled once on a fine periodic grid and
interpolated linearly inside the step.  At the grid nodes the values are the models' own; between
nodes the error is that of linear interpolation on a ``step_deg`` grid (reported by ``max_error``).
"""
from __future__ import annotations

import numpy as np

__all__ = ["DirectionalTable"]


class DirectionalTable:
    """``values(θ)`` (…, 3) = [X, Y, N] of a load model per unit of its scale, on a periodic grid.

    Parameters
    ----------
    load : callable θ (rad, coming FROM, clockwise from the bow) -> (…, 3) array (N, N, N·m per unit).
    step_deg : grid spacing (deg).
    """

    def __init__(self, load, step_deg: float = 1.0, name: str = "load"):
        n = int(round(360.0 / step_deg))
        if n < 4 or abs(n * step_deg - 360.0) > 1e-9:
            raise ValueError(f"step_deg = {step_deg} must divide 360 into at least 4 steps")
        self.step = np.deg2rad(step_deg)
        self.grid = np.arange(n + 1) * self.step           # closed: the last node repeats the first
        table = np.asarray(load(self.grid[:-1]), dtype=float).reshape(n, 3)
        self.table = np.vstack([table, table[:1]])
        self.name = name
        self._load = load
        self._fn = None

    def __call__(self, theta) -> np.ndarray:
        """Linear interpolation (numpy), θ in rad of any shape -> (…, 3)."""
        t = np.mod(np.asarray(theta, float), 2.0 * np.pi)
        return np.stack([np.interp(t, self.grid, self.table[:, k]) for k in range(3)], axis=-1)

    def casadi(self, theta):
        """The same interpolation as a casadi expression of a scalar θ (SX or MX): a vector of 3."""
        import casadi as ca

        if self._fn is None:
            # one interpolant per component: casadi's multi-output layout would have to be re-derived
            self._fn = [ca.interpolant(f"{self.name}_{k}", "linear", [self.grid], self.table[:, k]) for k in range(3)]
        t = ca.fmod(ca.fmod(theta, 2.0 * np.pi) + 2.0 * np.pi, 2.0 * np.pi)
        return ca.vertcat(*[f(t) for f in self._fn])

    def max_error(self, samples: int = 7) -> float:
        """Largest interpolation error between nodes relative to the largest tabulated magnitude."""
        fine = (np.arange(len(self.grid) - 1)[:, None] + (np.arange(1, samples + 1) / (samples + 1))[None, :]).ravel() * self.step
        exact = np.asarray(self._load(fine), float).reshape(-1, 3)
        scale = np.abs(self.table).max(axis=0)
        scale[scale == 0] = 1.0
        return float((np.abs(self(fine) - exact) / scale).max())

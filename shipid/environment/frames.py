"""Frame and direction conventions at the boundary with DNV-ST-0111.

DNV-ST-0111 writes its Level 1 formulas with x forward, y to port, z up and yaw positive
counter-clockwise; shipid keeps x forward, y to starboard, z down (N positive bow to starboard).
The environment direction convention (coming FROM, clockwise from the bow) is the same in both.
"""
from __future__ import annotations

import numpy as np

__all__ = ["dnv_to_body", "fold_direction", "wrap_angle"]

# (Fx, Fy, Mz) in DNV's frame -> (X, Y, N) in the body frame: y and the yaw sense flip.
_DNV_TO_BODY = np.array([1.0, -1.0, -1.0])


def dnv_to_body(load_dnv: np.ndarray) -> np.ndarray:
    """Convert loads ``(..., 3)`` = [Fx, Fy (to port), Mz (counter-clockwise)] to [X, Y (stbd), N]."""
    return np.asarray(load_dnv, dtype=float) * _DNV_TO_BODY


def fold_direction(theta) -> np.ndarray:
    """DNV's ``dir``: the direction folded onto [0, π] (θ for θ ≤ π, 2π − θ otherwise), rad."""
    t = np.mod(np.asarray(theta, dtype=float), 2.0 * np.pi)
    return np.where(t <= np.pi, t, 2.0 * np.pi - t)


def wrap_angle(theta) -> np.ndarray:
    """Wrap angles to [0, 2π)."""
    return np.mod(np.asarray(theta, dtype=float), 2.0 * np.pi)

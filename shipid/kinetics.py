"""Kirchhoff's equations for a body with constant symmetric inertia, restricted to surge-sway-roll-yaw.

For a kinetic energy T = ½ νᵀ M ν (6 DOF, ν = [u, v, w, p, q, r]) the generalised inertial force is

    F = d/dt ∂T/∂ν₁ + ν₂ × ∂T/∂ν₁
    M = d/dt ∂T/∂ν₂ + ν₂ × ∂T/∂ν₂ + ν₁ × ∂T/∂ν₁        (= M ν̇ + C(ν) ν)

With M = M_RB this is the rigid-body side of the equations of motion (Fossen, Ross-Perez-Fossen eq. 1);
with M = M_A the hydrodynamic added-mass force is its negative, τ_A = −M_A ν̇ − C_A(ν) ν (eq. 5).
Heave and pitch are held at zero (w = q = 0), so the result is returned for [X, Y, K, N].

The functions work on numpy arrays (vectorised over samples) and on casadi symbols alike: they use
only +, −, × and indexing of the named components.
"""
from __future__ import annotations

import numpy as np

__all__ = ["inertial_force", "rigid_body_inertia_matrix", "added_mass_matrix", "ADDED_MASS_ENTRIES"]

# index of u, v, p, r in the 6-DOF vector
_IDX4 = (0, 1, 3, 5)

#: added-mass derivative name -> the (row, col) entries of the 6x6 M_A it sets (M_A = -derivative)
ADDED_MASS_ENTRIES = {
    "Xudot": [(0, 0)],
    "Yvdot": [(1, 1)],
    "Ypdot": [(1, 3), (3, 1)],
    "Yrdot": [(1, 5), (5, 1)],
    "Kpdot": [(3, 3)],
    "Krdot": [(3, 5), (5, 3)],
    "Nrdot": [(5, 5)],
}


def added_mass_matrix(coefficients: dict) -> np.ndarray:
    """6x6 M_A (positive definite for a real hull) from added-mass derivatives (Xudot = −M_A[0,0], ...)."""
    M = np.zeros((6, 6))
    for name, entries in ADDED_MASS_ENTRIES.items():
        for i, j in entries:
            M[i, j] = -float(coefficients.get(name, 0.0))
    return M


def rigid_body_inertia_matrix(mass: float, Ix: float, Iz: float, xG: float, zG: float) -> np.ndarray:
    """6x6 M_RB about the body origin for a CG at (xG, 0, zG); Ix, Iz are about the CG (kg m^2).

    Iy is not needed for surge-sway-roll-yaw and is set from Ix + Iz (it never enters with q = 0).
    """
    rg = np.array([xG, 0.0, zG])
    S = np.array([[0, -rg[2], rg[1]], [rg[2], 0, -rg[0]], [-rg[1], rg[0], 0]])
    Ic = np.diag([Ix, Ix + Iz, Iz])
    Io = Ic - mass * S @ S
    M = np.zeros((6, 6))
    M[:3, :3] = mass * np.eye(3)
    M[:3, 3:] = -mass * S
    M[3:, :3] = mass * S
    M[3:, 3:] = Io
    return M


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def inertial_force(M, u, v, p, r, udot, vdot, pdot, rdot):
    """Return (X, Y, K, N) of M ν̇ + C(ν) ν for the 6x6 matrix ``M`` with w = q = 0.

    ``M`` is a numpy array (entries may be numbers or casadi expressions via a nested list);
    the state arguments are arrays of one shape, or casadi scalars.
    """
    zero = 0.0 * u
    nu = (u, v, zero, p, zero, r)
    nudot = (udot, vdot, zero, pdot, zero, rdot)

    def times(vec):
        out = []
        for i in range(6):
            acc = zero
            for j in range(6):
                mij = M[i][j]
                if isinstance(mij, (int, float, np.floating)) and mij == 0:
                    continue
                acc = acc + mij * vec[j]
            out.append(acc)
        return out

    a = times(nu)
    adot = times(nudot)
    nu1, nu2 = nu[:3], nu[3:]
    a1, a2 = a[:3], a[3:]
    f_rot = _cross(nu2, a1)
    m_rot = _cross(nu2, a2)
    m_lin = _cross(nu1, a1)
    X = adot[0] + f_rot[0]
    Y = adot[1] + f_rot[1]
    K = adot[3] + m_rot[0] + m_lin[0]
    N = adot[5] + m_rot[2] + m_lin[2]
    return X, Y, K, N

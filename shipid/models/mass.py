"""The mass matrix of a model with given coefficients, and whether its added mass is physical.

A real hull has a positive-definite added-mass matrix M_A (the fluid's kinetic energy ½ νᵀ M_A ν is
positive), so the diagonal added masses are positive (derivatives Xudot, Yvdot, Kpdot, Nrdot ≤ 0) and the
total M_RB + M_A is positive definite: else a simulation accelerates the vessel against the force that
pushes it.  The vessel writer refuses anything else (:class:`NonPhysicalMassError`), and the fit replaces
offending entries by empirical estimates before it gets there.
"""
from __future__ import annotations

import numpy as np

from shipid.errors import VesselFileError
from shipid.kinetics import rigid_body_inertia_matrix
from shipid.models.base import Kinematics

__all__ = ["NonPhysicalMassError", "mass_matrices", "mass_matrix_problems", "refuse_unphysical", "DOF_INDEX",
           "added_mass_entries"]

DOF_INDEX = {"X": 0, "Y": 1, "K": 2, "N": 3}
_LABELS = ("u", "v", "p", "r")
_DIAGONAL = {0: "surge (Xudot)", 1: "sway (Yvdot)", 2: "roll (Kpdot)", 3: "yaw (Nrdot)"}


class NonPhysicalMassError(VesselFileError):
    """M_RB + M_A is not positive definite, or a diagonal added mass is negative: refused for writing."""


def mass_matrices(model, values, particulars) -> tuple:
    """(M_RB, M_A), 4 × 4 over [u, v, p, r] (kg, kg m, kg m²) of ``model`` with coefficient ``values``
    (array in ``model.names`` order or mapping), about the body origin.

    M_A = −∂τ_H/∂ν̇, exact since τ_H is linear in ν̇; read at rest for a model valid at low speed and at
    U0 for a prime (Taylor) model, which cannot be evaluated at rest (as the simulation plant does).
    """
    p = particulars
    U = 0.0 if model.valid_at_low_speed else float(p.U0)
    acc = np.vstack([np.zeros(4), np.eye(4)])
    k = Kinematics(u=np.full(5, U), v=np.zeros(5), p=np.zeros(5), r=np.zeros(5), udot=acc[:, 0], vdot=acc[:, 1],
                   pdot=acc[:, 2], rdot=acc[:, 3])
    f = model.forces(values, k, p)
    M_A = np.zeros((4, 4))
    for dof, i in DOF_INDEX.items():
        if dof in f:
            col = np.asarray(f[dof], dtype=float)
            M_A[i, :] = -(col[1:] - col[0])
    M_RB = rigid_body_inertia_matrix(p.mass, p.Ix, p.Iz, p.xG, p.zG)[np.ix_((0, 1, 3, 5), (0, 1, 3, 5))]
    return M_RB, M_A


def added_mass_entries(model, particulars) -> dict:
    """Added-mass coefficient -> the (row, col) entries of the 4 × 4 M_A it sets (its unit pattern)."""
    out = {}
    for name in (t.name for t in model.terms if t.group == "added mass"):
        _, M = mass_matrices(model, {name: 1.0}, particulars)
        out[name] = [tuple(int(i) for i in ij) for ij in np.argwhere(np.abs(M) > 0)]
    return out


def mass_matrix_problems(model, values, particulars) -> list:
    """What makes the added mass unphysical, in words (empty when physical): a negative diagonal added
    mass (a derivative Xudot, Yvdot, Kpdot, Nrdot > 0), or M_RB + M_A not positive definite (judged on
    the matrix scaled to a unit diagonal, so that kg and kg m² entries weigh alike)."""
    M_RB, M_A = mass_matrices(model, values, particulars)
    if not np.all(np.isfinite(M_A)):
        return ["the added-mass matrix is not finite"]
    idx = [DOF_INDEX[d] for d in model.dofs]
    problems = [f"negative added mass in {_DIAGONAL[i]}: M_A = {M_A[i, i]:.4g}" for i in idx if M_A[i, i] < 0]
    M = (M_RB + M_A)[np.ix_(idx, idx)]
    sym = 0.5 * (M + M.T)
    d = np.diag(sym)
    if np.any(d <= 0):
        return problems + ["a diagonal entry of M_RB + M_A is not positive"]
    scaled = sym / np.sqrt(np.outer(d, d))
    low = float(np.linalg.eigvalsh(scaled).min())
    if low <= 1e-9:
        off = np.abs(scaled - np.eye(len(d)))
        i, j = np.unravel_index(int(np.argmax(off)), off.shape)
        problems.append(f"M_RB + M_A is not positive definite (smallest eigenvalue {low:.3g} of the unit-diagonal matrix; "
                        f"largest coupling {_LABELS[idx[i]]}-{_LABELS[idx[j]]}: {off[i, j]:.3g} of the geometric mean of "
                        "its diagonals)")
    return problems


def refuse_unphysical(model, values, particulars, path=None) -> None:
    """Raise :class:`NonPhysicalMassError` (naming the file and the entries) when the added mass is unphysical."""
    problems = mass_matrix_problems(model, values, particulars)
    if problems:
        raise NonPhysicalMassError(
            "the added mass is not physical: " + "; ".join(problems) + ". A simulation would accelerate the vessel "
            "against the force pushing it, so the file is not written", file=path,
            column="coefficients (added mass: Xudot, Yvdot, Yrdot, Nrdot, Kpdot, ...)",
            expected="diagonal added-mass derivatives <= 0 and M_RB + M_A positive definite (fix them with --fix, or "
                     "leave them to the fit, which replaces what the campaign cannot identify by empirical estimates)")

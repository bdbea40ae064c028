"""One thrust allocation for a deliverable load: minimum of the largest utilisation (an LP, HiGHS).

Used for the tables at the limit (a handful of solves), never inside the limit search.  Each thruster's
force is a non-negative combination of its piece's vertices with weights summing to at most u·β_i;
minimising u gives the allocation that spreads the load most evenly (the "two-pass LP" of DNV-style
tools, first pass), then a second pass with u fixed minimises the total thrust.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

__all__ = ["allocate"]


def allocate(shapes, choice, tau, beta=None):
    """Forces (T, 2) in N for the thrusters ``shapes`` using pieces ``choice`` so that Σ B_i f_i = tau.

    Returns (forces, u) with u the largest utilisation of the polygonal sets (≈ 1 at a limit), or
    (None, inf) if the load is not deliverable by that combination.
    """
    tau = np.asarray(tau, float)
    beta = np.ones(len(shapes)) if beta is None else np.asarray(beta, float)
    verts = [sh.pieces[i] for sh, i in zip(shapes, choice)]
    gens = [v @ sh.generalised().T for sh, v in zip(shapes, verts)]
    nv = [len(v) for v in verts]
    n = sum(nv)
    scale = np.array([1.0, 1.0, max(1.0, max(abs(sh.x) for sh in shapes))])   # balance N·m against N
    a_eq = np.hstack([g.T for g in gens]) / scale[:, None]
    a_eq = np.hstack([a_eq, np.zeros((3, 1))])
    a_ub = np.zeros((len(verts), n + 1))
    off = 0
    for k, m in enumerate(nv):
        a_ub[k, off:off + m] = 1.0
        a_ub[k, -1] = -beta[k]
        off += m
    cost = np.zeros(n + 1)
    cost[-1] = 1.0
    fscale = max(float(np.abs(a_eq).max()), 1.0)
    res = linprog(cost, A_ub=a_ub, b_ub=np.zeros(len(verts)), A_eq=a_eq / fscale, b_eq=tau / scale / fscale,
                  bounds=[(0, None)] * (n + 1), method="highs")
    if res.status != 0:
        return None, np.inf
    u = float(res.x[-1])
    # second pass: same peak utilisation, least total thrust
    mags = np.concatenate([np.linalg.norm(v, axis=1) for v in verts])
    cost2 = np.concatenate([mags / max(mags.max(), 1.0), [0.0]])
    bounds = [(0, None)] * n + [(0, u * (1 + 1e-7) + 1e-12)]
    res2 = linprog(cost2, A_ub=a_ub, b_ub=np.zeros(len(verts)), A_eq=a_eq / fscale, b_eq=tau / scale / fscale,
                   bounds=bounds, method="highs")
    x = res2.x if res2.status == 0 else res.x
    forces, off = [], 0
    for v, m in zip(verts, nv):
        forces.append(x[off:off + m] @ v)
        off += m
    return np.array(forces), u

"""Bounded least squares on the scaled normal equations: min ½xᵀGx − bᵀx subject to lower ≤ x ≤ upper.

The engine of the sign-constrained estimators (:class:`~shipid.identify.estimators.ConstrainedLS`,
:class:`~shipid.identify.estimators.AutoLS`): cvxpy with a conic or QP solver (Clarabel by default) on
the square-root form ½‖R x − c‖², which is bounded below by construction and well scaled, and an exact
active-set finish on the KKT conditions, so that the answer is the optimum itself and not the solver's
approximation of it: every solver that finds the active set gives the same numbers to rounding.
"""
from __future__ import annotations

import functools
import warnings

import numpy as np

from shipid.errors import FitError

__all__ = ["solve_bounded_ls", "solve_psd", "conic_solvers", "checked_solver", "DEFAULT_SOLVER", "RANK_TOL"]

#: eigenvalues below this fraction of the largest are directions the data do not determine
RANK_TOL = 1e-12
#: the solver of the constrained fits unless one is chosen
DEFAULT_SOLVER = "CLARABEL"
# cvxpy solvers that take the bounded least-squares problem (a QP, or an SOCP after cvxpy's reduction),
# with tolerances tight enough that the active set they find is the exact one
_SOLVER_SETTINGS = {
    "CLARABEL": {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10, "max_iter": 500},
    "SCS": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 200_000},
    "ECOS": {"abstol": 1e-11, "reltol": 1e-11, "feastol": 1e-11, "max_iters": 500},
    # OSQP's own polishing prints to stdout; the active-set finish below does the same job
    "OSQP": {"eps_abs": 1e-11, "eps_rel": 1e-11, "max_iter": 200_000, "polishing": False},
    "MOSEK": {}, "GUROBI": {}, "CPLEX": {}, "PIQP": {}, "PROXQP": {}, "QOCO": {}, "CVXOPT": {}, "COPT": {},
    "XPRESS": {}, "DAQP": {},
}


@functools.lru_cache(maxsize=1)
def _installed_solvers() -> tuple:
    import cvxpy as cp

    return tuple(cp.installed_solvers())


def conic_solvers() -> list:
    """The installed cvxpy solvers the constrained fits can use (the default first): the choices
    of a ``--solver`` option."""
    usable = [s for s in _SOLVER_SETTINGS if s in _installed_solvers()]
    return sorted(usable, key=lambda s: (s != DEFAULT_SOLVER, s))


def checked_solver(solver: str | None) -> str:
    """The upper-case cvxpy name of ``solver`` (default Clarabel); FitError when it cannot be used."""
    solver = (solver or DEFAULT_SOLVER).upper()
    available = conic_solvers()
    if solver not in available:
        raise FitError(f"the solver {solver} is not available for the constrained fit; installed: {', '.join(available)}")
    return solver


def solve_psd(G, b, ridge=0.0):
    """Solve (G + ridge I) x = b for a scaled PSD G; eigen-decomposition with a rank tolerance.

    Returns the minimum-norm solution, the pseudo-inverse and the number of dropped directions.
    """
    evals, evecs = np.linalg.eigh(G + ridge * np.eye(len(G)))
    keep = evals > RANK_TOL * evals.max()
    inv = np.where(keep, 1.0 / np.where(keep, evals, 1.0), 0.0)
    x = evecs @ (inv * (evecs.T @ b))
    pinv = (evecs * inv) @ evecs.T
    return x, pinv, int(np.count_nonzero(~keep))


def _kkt_finish(G, b, lower, upper, x, max_rounds):
    """Exact optimum of min ½xᵀGx − bᵀx on the box from an approximate one: fix the bounds that are
    active at ``x``, solve the rest exactly, and repair the active set until the KKT conditions hold
    (free parameters inside their bounds; the gradient pushing every held one outwards).

    Returns (x, converged)."""
    q = len(b)
    near = 1e-7 * max(float(np.abs(x).max()), float(np.abs(b).max()), 1e-300)
    at_lower = np.isfinite(lower) & (x - lower <= near)
    at_upper = np.isfinite(upper) & (upper - x <= near) & ~at_lower
    g_norm = float(np.abs(G).sum(axis=1).max())
    for _ in range(max_rounds):
        held = at_lower | at_upper
        x = np.where(at_lower, lower, np.where(at_upper, upper, 0.0))
        free = np.flatnonzero(~held)
        if len(free):
            rhs = b[free] - G[np.ix_(free, np.flatnonzero(held))] @ x[held]
            x[free], _, _ = solve_psd(G[np.ix_(free, free)], rhs)
        gradient = G @ x - b  # of the objective: ≥ 0 at a lower bound, ≤ 0 at an upper one
        # what rounding leaves of an exact solve: relative to x, and to the terms the gradient sums
        x_size = max(float(np.abs(x).max()), 1e-300)
        slack, gradient_slack = 1e-9 * x_size, 1e-10 * max(float(np.abs(b).max()), g_norm * x_size)
        below = np.where(~held, lower - x, -np.inf)
        above = np.where(~held, x - upper, -np.inf)
        wrong = np.where(at_lower, -gradient, np.where(at_upper, gradient, -np.inf))
        worst = max(below.max(), above.max()) if q else -np.inf
        if worst <= slack and wrong.max() <= gradient_slack:
            return np.clip(x, lower, upper), True
        # one change at a time, the largest violation first (a primal-dual active-set step)
        if worst >= wrong.max():
            j = int(np.argmax(np.maximum(below, above)))
            (at_lower if below[j] >= above[j] else at_upper)[j] = True
        else:
            j = int(np.argmax(wrong))
            at_lower[j] = at_upper[j] = False
    return np.clip(x, lower, upper), False


def solve_bounded_ls(G, b, lower, upper, solver: str | None = None, start=None) -> tuple:
    """Minimise ½xᵀGx − bᵀx subject to lower ≤ x ≤ upper, for the scaled (unit-diagonal) normal
    matrix G of a least-squares problem; ±inf bounds are absent.

    With G = VΛVᵀ the objective is ½‖R x − c‖² up to a constant, R = Λ^½Vᵀ and c = Λ^−½Vᵀb (the
    directions G does not determine are kept at minimum norm by a small penalty): bounded below by
    construction, so the solver can never report the problem unbounded, and it sees the square root of
    G (half its condition number in decades) and a target of unit norm.  The solver's answer is then
    finished exactly by an active-set step on the KKT conditions, so any solver that finds the active
    set gives the same optimum to rounding.  When the unconstrained optimum is inside the bounds it is
    the answer and no solver is called; with ``start`` (the optimum of a neighbouring problem, e.g. with
    one bound fewer) the active-set step is tried from it first, and the solver only if it fails.

    Returns (x, status) with status "unconstrained", "optimal" or "optimal_inaccurate" (the solver's
    point, the KKT finish not converging); raises FitError naming the solver and its status otherwise.
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    q = len(b)
    evals, evecs = np.linalg.eigh(G)
    keep = evals > RANK_TOL * evals.max()
    x0 = evecs[:, keep] @ ((evecs[:, keep].T @ b) / evals[keep])
    if np.all(x0 >= lower) and np.all(x0 <= upper):
        return x0, "unconstrained"
    if start is not None:
        x, converged = _kkt_finish(G, b, lower, upper, np.clip(np.asarray(start, dtype=float), lower, upper),
                                   max_rounds=3 * q + 3)
        if converged:
            return x, "optimal"
    import cvxpy as cp

    solver = checked_solver(solver)
    root = np.sqrt(evals[keep])
    R = root[:, None] * evecs[:, keep].T
    c = (evecs[:, keep].T @ b) / root
    kappa = max(float(np.linalg.norm(c)), 1e-300)
    if (~keep).any():
        # a direction the data do not determine: the least-norm point of the optimal set
        R = np.vstack([R, 1e-6 * evecs[:, ~keep].T])
        c = np.concatenate([c, np.zeros(int((~keep).sum()))])
    xh = cp.Variable(q)
    constraints = []
    lo, hi = np.flatnonzero(np.isfinite(lower)), np.flatnonzero(np.isfinite(upper))
    if len(lo):
        constraints.append(xh[lo] >= lower[lo] / kappa)
    if len(hi):
        constraints.append(xh[hi] <= upper[hi] / kappa)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(R @ xh - c / kappa)), constraints)
    try:
        with warnings.catch_warnings():
            # cvxpy's "solution may be inaccurate": the KKT check below decides
            warnings.simplefilter("ignore", UserWarning)
            prob.solve(solver=solver, **_SOLVER_SETTINGS.get(solver, {}))
    except cp.error.SolverError as exc:
        raise FitError(f"the constrained least-squares solver {solver} failed: {exc}") from None
    # a point short of the solver's tolerance (inaccurate, iteration limit) is enough when it shows the active set
    if xh.value is None or prob.status not in ("optimal", "optimal_inaccurate", "user_limit"):
        raise FitError(f"the constrained least-squares problem ended {prob.status!r} with the solver {solver}")
    start = np.clip(kappa * np.asarray(xh.value, dtype=float), lower, upper)
    x, converged = _kkt_finish(G, b, lower, upper, start, max_rounds=3 * q + 3)
    if converged:
        return x, "optimal"
    if prob.status != "optimal":
        raise FitError(f"the constrained least-squares problem ended {prob.status!r} with the solver {solver} "
                       "and its point does not satisfy the optimality conditions")
    return start, "optimal_inaccurate"

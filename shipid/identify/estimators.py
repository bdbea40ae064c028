"""Estimators: swappable strategies that solve a :class:`~shipid.identify.problem.LinearProblem`.

Each is configured in its constructor and, after ``fit(problem)``, carries ``coef_`` (scaled free
parameters), ``cov_`` (their covariance) and what it chose (``alpha_``, ``active_``, ...), in the
scikit-learn manner.  ``settings()`` gives the constructor arguments for provenance.
"""
from __future__ import annotations

import numpy as np

from shipid.errors import FitError

__all__ = ["OLS", "Ridge", "ConstrainedLS", "make_estimator", "ESTIMATORS"]

_RANK_TOL = 1e-12


def _solve_psd(G, b, ridge=0.0):
    """Solve (G + ridge I) x = b for a scaled PSD G; eigen-decomposition with a rank tolerance.

    Returns the minimum-norm solution, the pseudo-inverse and the number of dropped directions.
    """
    evals, evecs = np.linalg.eigh(G + ridge * np.eye(len(G)))
    keep = evals > _RANK_TOL * evals.max()
    inv = np.where(keep, 1.0 / np.where(keep, evals, 1.0), 0.0)
    x = evecs @ (inv * (evecs.T @ b))
    pinv = (evecs * inv) @ evecs.T
    return x, pinv, int(np.count_nonzero(~keep))


def unidentified(G, tol: float = 1e-8) -> np.ndarray:
    """Which scaled parameters have weight in the (numerical) null space of G: the campaign cannot
    determine them, and their variance is unbounded (reported as infinite, not as σ²·pinv)."""
    evals, evecs = np.linalg.eigh(G)
    null = evals <= _RANK_TOL * evals.max()
    if not null.any():
        return np.zeros(len(G), dtype=bool)
    return np.sum(evecs[:, null] ** 2, axis=1) > tol


def _honest(cov, G):
    """Covariance with infinite variance for parameters the data cannot determine."""
    bad = unidentified(G)
    if bad.any():
        cov = cov.copy()
        cov[bad, :] = np.nan
        cov[:, bad] = np.nan
        cov[bad, bad] = np.inf
    return cov


def _sigma2(problem, theta, q_eff):
    dof = max(problem.n_obs - q_eff, 1)
    return problem.weighted_rss(theta) / dof


class _Estimator:
    name = "base"

    def settings(self) -> dict:
        return {"estimator": self.name, **{k: v for k, v in vars(self).items() if not k.endswith("_")}}

    def fit(self, problem):
        raise NotImplementedError


class OLS(_Estimator):
    """Ordinary (weighted) least squares.  ``refine`` steps of iterative refinement on the residuals of
    the full data make the normal-equation solve as accurate as a QR solve."""

    name = "ols"

    def __init__(self, refine: int = 2):
        self.refine = int(refine)

    def fit(self, problem):
        x, pinv, deficient = _solve_psd(problem.G, problem.b)
        for _ in range(self.refine):
            x = x + pinv @ problem.gradient(problem.theta(x))
        theta = problem.theta(x)
        self.rank_deficiency_ = deficient
        self.sigma2_ = _sigma2(problem, theta, problem.q - deficient)
        self.coef_ = x
        self.cov_ = _honest(self.sigma2_ * pinv, problem.G)
        return self


class Ridge(_Estimator):
    """Ridge regression on the column-scaled free parameters, the penalty chosen by k-fold
    cross-validation over whole runs (runs are never split between training and validation).

    alphas : candidate penalties (relative to the unit diagonal of the scaled normal matrix);
    folds : number of folds; alpha : a fixed penalty (no search).
    """

    name = "ridge"

    def __init__(self, alphas=None, folds: int = 5, alpha: float | None = None, seed: int = 0):
        self.alphas = list(np.logspace(-10, -1, 19)) if alphas is None else [float(a) for a in alphas]
        self.folds = int(folds)
        self.alpha = alpha
        self.seed = int(seed)

    def fit(self, problem):
        if self.alpha is None:
            self.alpha_, self.cv_scores_ = self._choose(problem)
        else:
            self.alpha_, self.cv_scores_ = float(self.alpha), {}
        a = self.alpha_
        x, pinv, _ = _solve_psd(problem.G, problem.b, ridge=a)
        theta = problem.theta(x)
        H = pinv @ problem.G
        q_eff = float(np.trace(H))
        self.effective_parameters_ = q_eff
        self.sigma2_ = _sigma2(problem, theta, q_eff)
        self.coef_ = x
        self.cov_ = self.sigma2_ * H @ pinv
        return self

    def _choose(self, problem):
        stats = problem.run_stats
        runs = list(stats)
        if len(runs) < 2:
            raise FitError("ridge cross-validation needs at least two runs")
        from shipid.identify.validate import split_folds

        strata = getattr(problem, "strata", None)
        folds = split_folds(runs, self.folds, self.seed, strata=strata if strata and set(runs) <= set(strata) else None)
        scores = {}
        for a in self.alphas:
            total = 0.0
            for held in folds:
                Gh = sum(stats[r][0] for r in held)
                bh = sum(stats[r][1] for r in held)
                yyh = sum(stats[r][2] for r in held)
                x, _, _ = _solve_psd(problem.G - Gh, problem.b - bh, ridge=a)
                total += yyh - 2 * bh @ x + x @ Gh @ x
            scores[a] = float(total)
        best = min(scores, key=scores.get)
        return best, scores


class ConstrainedLS(_Estimator):
    """Least squares with physical sign constraints and bounds, solved with cvxpy.

    signs : apply the model's physical signs (added masses positive, i.e. derivatives ≤ 0; damping
    dissipative) — the terms' ``sign`` attribute;
    bounds : extra name -> (low, high) bounds in SI / prime units of the coefficients;
    ridge : optional small penalty on the scaled parameters.
    Linked and fixed coefficients are handled by the parameter map, as for every estimator.
    The covariance is that of OLS restricted to the coefficients whose constraint is not active.
    """

    name = "constrained"

    def __init__(self, signs: bool = True, bounds: dict | None = None, ridge: float = 0.0, solver: str | None = None):
        self.signs = bool(signs)
        self.bounds = dict(bounds or {})
        self.ridge = float(ridge)
        self.solver = solver

    def fit(self, problem, terms=None):
        import cvxpy as cp

        q = problem.q
        s = problem.column_scale
        T = problem.pmap.T
        names = problem.pmap.names
        signs = {t.name: t.sign for t in (terms or [])} if self.signs else {}
        # every bound on a free or linked coefficient θ_i = (T_ij / s_j) x_j is a bound on the scaled x_j
        lower = np.full(q, -np.inf)
        upper = np.full(q, np.inf)
        for i, name in enumerate(names):
            lo, hi = self.bounds.get(name, (None, None))
            sign = signs.get(name, 0)
            if sign < 0:
                hi = 0.0 if hi is None else min(hi, 0.0)
            elif sign > 0:
                lo = 0.0 if lo is None else max(lo, 0.0)
            nz = np.flatnonzero(T[i])
            if len(nz) == 0:
                continue  # fixed
            j = nz[0]
            factor = T[i, j] / s[j]
            for bound, is_lower in ((lo, True), (hi, False)):
                if bound is None:
                    continue
                value = bound / factor
                if (factor > 0) == is_lower:
                    lower[j] = max(lower[j], value)
                else:
                    upper[j] = min(upper[j], value)
        if np.any(lower > upper):
            bad = problem.pmap.free[int(np.flatnonzero(lower > upper)[0])]
            raise FitError(f"contradictory bounds on {bad}")
        G = problem.G + self.ridge * np.eye(q)
        # solve for x = c x̂ with c the size of the unconstrained solution: a well-scaled QP for the solver
        unconstrained, _, _ = _solve_psd(G, problem.b)
        c = max(float(np.abs(unconstrained).max()), 1e-300)
        xh = cp.Variable(q)
        objective = cp.Minimize(0.5 * cp.quad_form(xh, cp.psd_wrap(G)) - (problem.b / c) @ xh)
        constraints = [xh[j] >= lower[j] / c for j in np.flatnonzero(np.isfinite(lower))]
        constraints += [xh[j] <= upper[j] / c for j in np.flatnonzero(np.isfinite(upper))]
        x = xh
        prob = cp.Problem(objective, constraints)
        try:
            prob.solve(solver=self.solver) if self.solver else prob.solve()
        except cp.error.SolverError as exc:
            raise FitError(f"the constrained least-squares solver failed: {exc}") from None
        if x.value is None or prob.status not in ("optimal", "optimal_inaccurate"):
            raise FitError(f"the constrained least-squares problem ended {prob.status}")
        xv = np.clip(c * np.asarray(x.value, dtype=float), lower, upper)
        tol = 1e-6 * max(1.0, float(np.abs(xv).max()))
        active = np.flatnonzero((np.abs(xv - lower) <= tol) | (np.abs(xv - upper) <= tol))
        self.active_ = [problem.pmap.free[j] for j in active]
        keep = np.setdiff1d(np.arange(q), active)
        cov = np.zeros((q, q))
        th = problem.theta(xv)
        self.sigma2_ = _sigma2(problem, th, len(keep))
        if len(keep):
            _, pinv, _ = _solve_psd(problem.G[np.ix_(keep, keep)], problem.b[keep])
            cov[np.ix_(keep, keep)] = self.sigma2_ * pinv
        self.coef_ = xv
        self.cov_ = cov
        self.status_ = prob.status
        return self


ESTIMATORS = {"ols": OLS, "ridge": Ridge, "constrained": ConstrainedLS}


def make_estimator(name: str, **options):
    try:
        return ESTIMATORS[name](**options)
    except KeyError:
        raise ValueError(f"unknown estimator {name!r}; known: {', '.join(ESTIMATORS)} (and 'nonlinear')") from None

"""Estimators: swappable strategies that solve a :class:`~shipid.identify.problem.LinearProblem`.

The protocol, shared by every estimator (:class:`OLS`, :class:`Ridge`, :class:`ConstrainedLS`,
:class:`AutoLS` and :class:`~shipid.identify.nonlinear.NonlinearLS`):

* configured in its constructor; ``settings()`` gives those arguments for provenance;
* ``fit(problem)`` solves the problem and returns the estimator, which then carries ``coef_`` (the
  scaled free parameters), ``cov_`` (their covariance) and what it chose (``alpha_``, ``active_``, ...),
  in the scikit-learn manner;
* ``solved_problem``: the problem ``coef_`` belongs to — the one given, except for an estimator of a
  nonlinear model parameter, which answers with the problem of the model at its estimate;
* ``report()``: what a fit result should say about it — ``{"warnings": [...], "notes": [...]}`` for its
  diagnostics and, optionally, ``"settings": {...}`` for its provenance beyond the constructor's.

Whatever an estimator needs beyond the normal equations it reads from the problem, publicly: the
model's physical signs (``problem.signs``), the run strata for cross-validation (``problem.strata``),
the model and campaign (``problem.variant``).  The default estimator is :class:`AutoLS`: least squares
with the physical signs imposed where they cost nothing in-sample.
"""
from __future__ import annotations

import numpy as np

from shipid.errors import FitError, InputError, ModelSpecError
from shipid.identify.bounded import (DEFAULT_SOLVER, RANK_TOL, checked_solver, conic_solvers,  # noqa: F401 (re-exported)
                                     solve_bounded_ls, solve_psd)
from shipid.identify.folds import split_folds

__all__ = ["Estimator", "OLS", "Ridge", "ConstrainedLS", "AutoLS", "make_estimator", "default_estimator",
           "ESTIMATORS", "ESTIMATOR_NAMES", "DEFAULT_ESTIMATOR", "DEFAULT_SOLVER", "conic_solvers",
           "solve_bounded_ls"]

DEFAULT_ESTIMATOR = "auto"


def unidentified(G, tol: float = 1e-8) -> np.ndarray:
    """Which scaled parameters have weight in the (numerical) null space of G: the campaign cannot
    determine them, and their variance is unbounded (reported as infinite, not as σ²·pinv)."""
    evals, evecs = np.linalg.eigh(G)
    null = evals <= RANK_TOL * evals.max()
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


_INACCURATE = ("the constrained solver's optimum could not be confirmed exactly (the active-set check did not "
               "converge): the constrained coefficients are the solver's, to its tolerance; another --solver may do better.")


def _bounds_on_scaled(problem, bounds: dict, signs: dict) -> tuple:
    """Bounds on the scaled free parameters x from bounds on coefficients θ (name -> (low, high), SI or
    prime units of the coefficient, None for none) and physical signs (name -> ±1): a free or linked
    θ_i = (T_ij / s_j) x_j bounds x_j; a fixed coefficient is not bounded."""
    names = problem.pmap.names
    unknown = [n for n in bounds if n not in names]
    if unknown:
        raise ModelSpecError(f"bound on {unknown[0]!r}, which is not a coefficient of the model; "
                             f"coefficients: {', '.join(names)}")
    q, T, s = problem.q, problem.pmap.T, problem.column_scale
    lower = np.full(q, -np.inf)
    upper = np.full(q, np.inf)
    for i, name in enumerate(names):
        lo, hi = bounds.get(name, (None, None))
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
    return lower, upper


def _active(x, lower, upper) -> np.ndarray:
    return (np.isfinite(lower) & (x == lower)) | (np.isfinite(upper) & (x == upper))


# --- the estimators -------------------------------------------------------------------------------
class Estimator:
    """Base of the estimators (see the module docstring for the protocol)."""

    name = "base"

    def settings(self) -> dict:
        return {"estimator": self.name,
                **{k: v for k, v in vars(self).items() if not k.endswith("_") and not k.startswith("_")}}

    def fit(self, problem):
        raise NotImplementedError

    @property
    def solved_problem(self):
        """The problem ``coef_`` belongs to (after :meth:`fit`)."""
        try:
            return self._problem
        except AttributeError:
            raise FitError(f"the {self.name} estimator has not been fitted") from None

    def report(self) -> dict:
        """Warnings and notes for the fit result's diagnostics (and optional ``settings`` entries)."""
        return {"warnings": [], "notes": []}


_Estimator = Estimator  # the former private name


class OLS(Estimator):
    """Ordinary (weighted) least squares.  ``refine`` steps of iterative refinement on the residuals of
    the full data make the normal-equation solve as accurate as a QR solve."""

    name = "ols"

    def __init__(self, refine: int = 2):
        self.refine = int(refine)

    def fit(self, problem):
        x, pinv, deficient = solve_psd(problem.G, problem.b)
        for _ in range(self.refine):
            x = x + pinv @ problem.gradient(problem.theta(x))
        theta = problem.theta(x)
        self.rank_deficiency_ = deficient
        self.sigma2_ = _sigma2(problem, theta, problem.q - deficient)
        self.coef_ = x
        self.cov_ = _honest(self.sigma2_ * pinv, problem.G)
        self._problem = problem
        return self


class Ridge(Estimator):
    """Ridge regression on the column-scaled free parameters, the penalty chosen by k-fold
    cross-validation over whole runs (runs are never split between training and validation; the folds
    are stratified by ``problem.strata`` when it labels every run).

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
        x, pinv, _ = solve_psd(problem.G, problem.b, ridge=a)
        theta = problem.theta(x)
        H = pinv @ problem.G
        q_eff = float(np.trace(H))
        self.effective_parameters_ = q_eff
        self.sigma2_ = _sigma2(problem, theta, q_eff)
        self.coef_ = x
        self.cov_ = self.sigma2_ * H @ pinv
        self._problem = problem
        return self

    def _choose(self, problem):
        stats = problem.run_stats
        runs = list(stats)
        if len(runs) < 2:
            raise FitError("ridge cross-validation needs at least two runs")
        strata = problem.strata
        folds = split_folds(runs, self.folds, self.seed, strata=strata if strata and set(runs) <= set(strata) else None)
        scores = {}
        for a in self.alphas:
            total = 0.0
            for held in folds:
                Gh = sum(stats[r][0] for r in held)
                bh = sum(stats[r][1] for r in held)
                yyh = sum(stats[r][2] for r in held)
                x, _, _ = solve_psd(problem.G - Gh, problem.b - bh, ridge=a)
                total += yyh - 2 * bh @ x + x @ Gh @ x
            scores[a] = float(total)
        best = min(scores, key=scores.get)
        return best, scores


class ConstrainedLS(Estimator):
    """Least squares with physical sign constraints and bounds (:func:`solve_bounded_ls`: cvxpy,
    Clarabel by default, on the well-scaled square-root form, finished exactly on the KKT conditions).

    signs : apply the model's physical signs (``problem.signs``: added masses positive, i.e.
    derivatives ≤ 0; damping dissipative);
    bounds : extra name -> (low, high) bounds in SI / prime units of the coefficients (None: no bound);
    ridge : optional small penalty on the scaled parameters;
    solver : a cvxpy solver name from :func:`conic_solvers` (default Clarabel).
    Linked and fixed coefficients are handled by the parameter map, as for every estimator.
    The covariance is that of OLS restricted to the coefficients whose constraint is not active.
    """

    name = "constrained"

    def __init__(self, signs: bool = True, bounds: dict | None = None, ridge: float = 0.0, solver: str | None = None):
        self.signs = bool(signs)
        self.bounds = dict(bounds or {})
        self.ridge = float(ridge)
        self.solver = solver

    def fit(self, problem):
        checked_solver(self.solver)  # a solver that cannot be used is an error even when no bound binds
        lower, upper = _bounds_on_scaled(problem, self.bounds, problem.signs if self.signs else {})
        G = problem.G + self.ridge * np.eye(problem.q)
        x, self.status_ = solve_bounded_ls(G, problem.b, lower, upper, self.solver)
        self._finish(problem, x, lower, upper)
        return self

    def _finish(self, problem, x, lower, upper):
        active = _active(x, lower, upper)
        self.active_ = [problem.pmap.free[j] for j in np.flatnonzero(active)]
        keep = np.flatnonzero(~active)
        cov = np.zeros((problem.q, problem.q))
        self.sigma2_ = _sigma2(problem, problem.theta(x), len(keep))
        if len(keep):
            _, pinv, _ = solve_psd(problem.G[np.ix_(keep, keep)], problem.b[keep])
            cov[np.ix_(keep, keep)] = _honest(self.sigma2_ * pinv, problem.G[np.ix_(keep, keep)])
        self.coef_ = x
        self.cov_ = cov
        self._problem = problem

    def report(self) -> dict:
        notes = []
        if getattr(self, "active_", None):
            notes.append("held at a bound or at its physical sign by the constrained estimator: " + ", ".join(self.active_))
        return {"warnings": [_INACCURATE] if getattr(self, "status_", None) == "optimal_inaccurate" else [], "notes": notes}


class AutoLS(Estimator):
    """The default: least squares with the model's physical signs wherever they cost nothing in-sample.

    OLS first.  When it gives a coefficient the wrong physical sign (``problem.signs``: added masses,
    damping), the sign-constrained problem is solved (:func:`solve_bounded_ls`) and kept if no DOF's
    residual sum of squares rises by more than ``tolerance`` (relative; default 0.5 %, which moves an
    in-sample R² of 0.99 by 5e-5).  Otherwise the constraint that costs most is released (each active
    one is tried; the release that lowers the worst DOF's cost most wins) and the rest solved again,
    until the cost is within the tolerance: the signs the data contradict keep their OLS value, with a
    warning naming them and what holding them would cost, and the others are imposed.

    Why a relative tolerance and not a test (F or likelihood ratio): the samples of a PMM run are
    strongly correlated, so the nominal number of observations overstates the information and any test
    on it rejects every restriction of a long campaign; a bound that costs under 0.5 % of the
    residual is invisible in the fit and is what physics says.

    After fitting: ``choice_`` ("ols" or "constrained"), ``active_`` (coefficients held at their
    sign), ``released_`` (name -> what holding it would add to the worst DOF's relative residual, the
    other signs held), ``cost_`` (DOF -> relative rise of its residual sum of squares over OLS, as
    kept), ``violations_`` (what OLS gave against physics, name -> value in the coefficient's units).
    """

    name = "auto"

    def __init__(self, tolerance: float = 0.005, solver: str | None = None):
        if not tolerance >= 0:
            raise InputError(f"tolerance {tolerance!r}", column="tolerance", expected="a relative tolerance >= 0")
        self.tolerance = float(tolerance)
        self.solver = solver

    def fit(self, problem):
        if self.solver is not None:
            checked_solver(self.solver)
        self.status_ = None  # the bounded solve's, when one is kept
        ols = OLS().fit(problem)
        signs = problem.signs
        lower, upper = _bounds_on_scaled(problem, {}, signs)
        x_ols = ols.coef_
        outside = (x_ols < lower) | (x_ols > upper)
        theta_ols = problem.theta(x_ols)
        names = problem.pmap.names
        self.violations_ = {problem.pmap.free[j]: float(theta_ols[names.index(problem.pmap.free[j])])
                            for j in np.flatnonzero(outside)}
        self.released_ = {}
        self.cost_ = {}
        if not outside.any():
            return self._adopt(ols, problem, "ols")
        base = problem.dof_rss(theta_ols)
        floor = {d: 1e-12 * max(problem.design.target[d] @ problem.design.target[d], 1e-300) for d in base}
        change = problem.dof_rss_change(theta_ols)

        def attempt(released, start=None):
            lo, hi = lower.copy(), upper.copy()
            lo[released], hi[released] = -np.inf, np.inf
            x, status = solve_bounded_ls(problem.G, problem.b, lo, hi, self.solver, start=start)
            rise = change(problem.theta(x))
            cost = {d: rise[d] / max(base[d], floor[d]) for d in base}
            return x, status, lo, hi, cost

        released = []
        x, status, lo, hi, cost = attempt(released)
        while max(cost.values()) > self.tolerance:
            candidates = [j for j in np.flatnonzero(_active(x, lo, hi))]
            if not candidates:
                break
            # each trial starts from the current optimum: one bound fewer is a few active-set steps, no solver call
            trials = [(j, attempt(released + [j], start=x)) for j in candidates]
            j, (x, status, lo, hi, cost_j) = min(trials, key=lambda t: max(t[1][4].values()))
            # what holding this sign costs, given the others held: the worst DOF's rise its release removes
            self.released_[problem.pmap.free[j]] = float(max(cost.values()) - max(cost_j.values()))
            released.append(j)
            cost = cost_j
        # a rise below 1e-12 of the RSS (negative ones included: the bounded fit cannot beat OLS) is the
        # round-off of the RSS difference, not a cost: recorded as 0 so a refit writes the same number
        self.cost_ = {d: round(max(float(c), 0.0), 12) for d, c in cost.items()}
        if not _active(x, lo, hi).any():
            return self._adopt(ols, problem, "ols")
        constrained = ConstrainedLS(signs=False, solver=self.solver)
        constrained._finish(problem, x, lo, hi)
        self.status_ = status
        return self._adopt(constrained, problem, "constrained")

    def _adopt(self, fitted, problem, choice):
        self.choice_ = choice
        self.active_ = list(getattr(fitted, "active_", []))
        self.sigma2_ = fitted.sigma2_
        self.coef_ = fitted.coef_
        self.cov_ = fitted.cov_
        self._problem = problem
        return self

    def report(self) -> dict:
        warned, notes = [], []
        if self.active_:
            worst = max(self.cost_.values()) if self.cost_ else 0.0
            notes.append("physical signs imposed where they cost nothing in-sample (residual up by "
                         f"{100 * worst:.2g} % at most): " + ", ".join(
                             f"{n} held at 0 (least squares gave {self.violations_[n]:+.3g})" if n in self.violations_
                             else f"{n} held at 0" for n in self.active_))
        if self.released_:
            # released_ is each release's share: what it took off the worst DOF's rise, the others held
            kept = ", ".join(f"{n} = {self.violations_[n]:+.3g} (its release took {100 * c:.3g} % off)" if n in self.violations_
                             else f"{n} (its release took {100 * c:.3g} % off)" for n, c in self.released_.items())
            warned.append("least squares gives these coefficients the wrong physical sign and the data hold to it "
                          "(holding every physical sign would raise a DOF's residual sum of squares by more than "
                          f"{100 * self.tolerance:.2g} %; the signs were released one at a time, the most costly "
                          f"first, until the rise was below that), so their fitted values are kept: {kept}. A "
                          "correlated term may be compensating; the constrained estimator imposes every sign anyway.")
        if getattr(self, "status_", None) == "optimal_inaccurate":
            warned.append(_INACCURATE)
        return {"warnings": warned, "notes": notes}


ESTIMATORS = {"auto": AutoLS, "ols": OLS, "ridge": Ridge, "constrained": ConstrainedLS}
#: every name :func:`make_estimator` knows (the choices of an ``--estimator`` option), the default first
ESTIMATOR_NAMES = ("auto", "ols", "ridge", "constrained", "nonlinear")


def _registry() -> dict:
    from shipid.identify.nonlinear import NonlinearLS

    return {**ESTIMATORS, "nonlinear": NonlinearLS}


def make_estimator(name: str, **options):
    """The estimator called ``name`` (one of :data:`ESTIMATOR_NAMES`) with its constructor options;
    options given as None are left at their defaults (a command line passes ``solver=None`` when no
    ``--solver`` was given).  An option the estimator does not take is an InputError naming it."""
    import inspect

    registry = _registry()
    if name not in registry:
        raise InputError(f"unknown estimator {name!r}", column="--estimator", expected="one of " + ", ".join(ESTIMATOR_NAMES))
    cls = registry[name]
    accepted = set(inspect.signature(cls.__init__).parameters) - {"self"}
    options = {k: v for k, v in options.items() if v is not None}
    unknown = sorted(set(options) - accepted)
    if unknown:
        takers = [n for n, c in registry.items() if unknown[0] in inspect.signature(c.__init__).parameters]
        raise InputError(f"the {name} estimator takes no option {unknown[0]!r}", column=f"--{unknown[0]}",
                         expected=f"an estimator that takes it ({', '.join(takers) or 'none'}) or no --{unknown[0]}")
    return cls(**options)


def default_estimator():
    """A fresh instance of the default estimator (:class:`AutoLS`)."""
    return make_estimator(DEFAULT_ESTIMATOR)

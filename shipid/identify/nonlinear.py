"""Nonlinear least squares for parameters that enter the model nonlinearly.

The Lagrangian model's low-speed drag decays as e^(−aU): the decay constant a is a nonlinear
parameter while every coefficient is linear given a.  Variable projection solves it exactly: for each
trial a the linear coefficients are the least-squares solution, and a minimises the remaining
profile likelihood (per-DOF error variances profiled out) — a bounded one-dimensional search (scipy).  The standard error of
a comes from the curvature of that profile.

It follows the estimator protocol of :mod:`shipid.identify.estimators`: ``fit(problem)`` on the
problem of the model as given, which carries the model and campaign; each trial value is
``problem.variant(decay=a)`` (the same campaign, fixed and linked coefficients and DOF weights), and
:attr:`~shipid.identify.estimators.Estimator.solved_problem` is the problem at the estimate, whose
model (with its ``decay`` option set) is the one the fit result holds.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

from shipid.errors import FitError, ModelSpecError
from shipid.identify.estimators import OLS, Estimator

__all__ = ["NonlinearLS"]


class NonlinearLS(Estimator):
    """Separable nonlinear least squares over the model option ``parameter`` (default the decay
    constant ``decay``, s/m) within ``bounds``; ``inner`` solves the linear part (default OLS; the
    search needs a smooth profile, which the switching active set of a constrained inner estimator
    would not give).  ``scan`` trial values on a log grid first, then Brent's method to ``xatol``
    (in log a).

    After fitting: ``value_``, ``stderr_``, ``profile_`` (trial value -> −2 log-likelihood up to a
    constant), and the inner estimator's ``coef_``, ``cov_``.
    """

    name = "nonlinear"

    def __init__(self, parameter: str = "decay", bounds=(0.01, 5.0), inner=None, xatol: float = 1e-5, scan: int = 13):
        self.scan = int(scan)
        self.parameter = parameter
        self.bounds = tuple(float(b) for b in bounds)
        self.inner = inner
        self.xatol = float(xatol)

    def settings(self) -> dict:
        inner = self.inner.settings() if self.inner is not None else {"estimator": "ols"}
        return {"estimator": self.name, "parameter": self.parameter, "bounds": list(self.bounds), "inner": inner}

    def _check(self, problem):
        model = problem.model
        if model is None or problem.campaign is None:
            raise FitError("the nonlinear estimator needs a problem that carries its model and campaign "
                           "(fit it through shipid.identify.fit_model)")
        if self.parameter not in model.options:
            raise ModelSpecError(f"the {model.kind} model has no nonlinear parameter {self.parameter!r}")
        if self.parameter == "decay" and model.options.get("low_speed") != "fit":
            raise ModelSpecError("the decay constant only matters when the low-speed drag is fitted: "
                                 "use the lagrangian model with low_speed='fit' (CLI: --low-speed fit)")

    def fit(self, problem):
        self._check(problem)
        inner = self.inner if self.inner is not None else OLS()
        profile = {}

        def solve(value):
            trial = problem.variant(**{self.parameter: float(value)})
            inner.fit(trial)
            return trial

        def score(log_value):
            value = float(np.exp(log_value))
            trial = solve(value)
            rss = trial.dof_rss(trial.theta(inner.coef_))
            n = trial.design.n_samples
            # −2 log-likelihood (per-DOF Gaussian errors, variances profiled out), up to a constant
            result = float(sum(n * np.log(max(r / n, 1e-300)) for r in rss.values()))
            profile[value] = result
            return result

        lo, hi = np.log(self.bounds[0]), np.log(self.bounds[1])
        # a coarse scan first (the profile can have several dips), then Brent inside the best bracket
        grid = np.linspace(lo, hi, self.scan)
        scores = [score(g) for g in grid]
        i = int(np.argmin(scores))
        bracket = (grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)])
        best = minimize_scalar(score, bounds=bracket, method="bounded", options={"xatol": self.xatol})
        value = float(np.exp(best.x if best.fun <= scores[i] else grid[i]))
        h = max(1e-3 * value, 1e-6)
        r0, rp, rm = score(np.log(value)), score(np.log(value + h)), score(np.log(max(value - h, 1e-9)))
        curvature = (rp - 2 * r0 + rm) / h**2
        final = solve(value)
        self.value_ = value
        # Fisher information of a = ½ d²(−2 log L)/da²
        self.stderr_ = float(np.sqrt(2.0 / curvature)) if curvature > 0 else float("inf")
        self.profile_ = dict(sorted(profile.items()))
        self.at_bound_ = bool(min(abs(np.log(value) - lo), abs(np.log(value) - hi)) < 1e-3)
        self.coef_ = inner.coef_
        self.cov_ = inner.cov_
        own = ("coef_", "cov_", "value_", "stderr_", "profile_", "at_bound_")
        for key, chosen in vars(inner).items():
            # what the inner estimator chose (its coefficients at bound, ...) is this estimator's choice too
            if key.endswith("_") and key not in own:
                setattr(self, key, chosen)
        self._inner = inner
        self._problem = final
        return self

    def report(self) -> dict:
        out = self._inner.report() if hasattr(self, "_inner") else {"warnings": [], "notes": []}
        warnings, notes = list(out["warnings"]), list(out["notes"])
        value, stderr = self.value_, self.stderr_
        if self.at_bound_ or not np.isfinite(stderr) or stderr > abs(value):
            warnings.insert(0, f"the {self.parameter} constant is not determined by this campaign "
                            f"({value:.4g} ± {stderr:.3g}{', at the bound of its search' if self.at_bound_ else ''}): "
                            "slow runs (U well below the service speed) or decay tests would determine it.")
        notes.append(f"{self.parameter} = {value:.5g} ± {stderr:.3g} by profile likelihood; the standard errors of the "
                     "other coefficients are conditional on it.")
        estimate = {self.parameter: {"value": value, "stderr": stderr, "bounds": list(self.bounds)}}
        return {"warnings": warnings, "notes": notes, "settings": {**out.get("settings", {}), "nonlinear": estimate}}

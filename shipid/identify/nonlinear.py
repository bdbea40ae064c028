"""Nonlinear least squares for parameters that enter the model nonlinearly.

The Lagrangian model's low-speed drag decays as e^(−aU): the decay constant a is a nonlinear
parameter while every coefficient is linear given a.  Variable projection solves it exactly: for each
trial a the linear coefficients are the least-squares solution, and a minimises the remaining
profile likelihood (per-DOF error variances profiled out) — a bounded one-dimensional search (scipy).  The standard error of
a comes from the curvature of that profile.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

from shipid.errors import ModelSpecError

__all__ = ["NonlinearLS"]


class NonlinearLS:
    """Separable nonlinear least squares over the model option ``parameter`` (default the decay
    constant ``decay``, s/m) within ``bounds``; ``inner`` solves the linear part (default OLS).

    After fitting: ``value_``, ``stderr_``, ``profile_`` (trial value -> weighted RSS).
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

    def fit_campaign(self, campaign, model, fixed=None, links=None, auto_links: bool = True):
        from shipid.identify.estimators import OLS
        from shipid.identify.fit import fit_model
        from shipid.models import make_model

        if self.parameter not in model.options:
            raise ModelSpecError(f"the {model.kind} model has no nonlinear parameter {self.parameter!r}")
        if self.parameter == "decay" and model.options.get("low_speed") != "fit":
            raise ModelSpecError("the decay constant only matters when the low-speed drag is fitted: "
                                 "use the lagrangian model with low_speed='fit' (CLI: --low-speed fit)")
        inner = self.inner if self.inner is not None else OLS()
        profile = {}

        def variant(value):
            options = dict(model.options)
            options[self.parameter] = float(value)
            return make_model(model.kind, model.dofs, **options)

        def rss(log_value):
            value = float(np.exp(log_value))
            result = fit_model(campaign, variant(value), inner, fixed=fixed, links=links, auto_links=auto_links)
            # −2 log-likelihood (per-DOF Gaussian errors, variances profiled out), up to a constant
            n = result.statistics["n_samples"]
            score = float(sum(n * np.log(max(result.statistics["sigma"][d] ** 2, 1e-300)) for d in model.dofs))
            profile[value] = score
            return score

        lo, hi = np.log(self.bounds[0]), np.log(self.bounds[1])
        # a coarse scan first (the profile can have several dips), then Brent inside the best bracket
        grid = np.linspace(lo, hi, self.scan)
        scores = [rss(g) for g in grid]
        i = int(np.argmin(scores))
        bracket = (grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)])
        best = minimize_scalar(rss, bounds=bracket, method="bounded", options={"xatol": self.xatol})
        value = float(np.exp(best.x if best.fun <= scores[i] else grid[i]))
        final = fit_model(campaign, variant(value), inner, fixed=fixed, links=links, auto_links=auto_links)
        h = max(1e-3 * value, 1e-6)
        r0, rp, rm = rss(np.log(value)), rss(np.log(value + h)), rss(np.log(max(value - h, 1e-9)))
        curvature = (rp - 2 * r0 + rm) / h**2
        self.value_ = value
        # Fisher information of a = ½ d²(−2 log L)/da²
        self.stderr_ = float(np.sqrt(2.0 / curvature)) if curvature > 0 else float("inf")
        self.profile_ = dict(sorted(profile.items()))
        final.settings["estimator"] = self.settings()
        final.settings["nonlinear"] = {self.parameter: {"value": value, "stderr": self.stderr_, "bounds": list(self.bounds)}}
        at_bound = min(abs(np.log(value) - lo), abs(np.log(value) - hi)) < 1e-3
        if at_bound or not np.isfinite(self.stderr_) or self.stderr_ > abs(value):
            final.diagnostics["warnings"].insert(0, f"the {self.parameter} constant is not determined by this campaign "
                                                 f"({value:.4g} ± {self.stderr_:.3g}{', at the bound of its search' if at_bound else ''}): "
                                                 "slow runs (U well below the service speed) or decay tests would determine it.")
        final.diagnostics.setdefault("notes", []).append(
            f"{self.parameter} = {value:.5g} ± {self.stderr_:.3g} by profile likelihood; the standard errors of the other "
            "coefficients are conditional on it.")
        return final

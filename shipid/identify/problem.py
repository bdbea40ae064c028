"""The linear least-squares problem of a fit, kept as normal equations.

The stacked design matrix of all DOFs (n·dofs × p) is never formed: each DOF's block is small and
its Gram matrix is scattered into the p × p normal matrix.  Fixed and linked coefficients are an
affine map θ = T φ + t₀ from the free parameters φ; columns are scaled to unit norm (the estimators
work on the scaled problem) so the solve and the diagnostics are well conditioned.  Per-run sums are
kept when cross-validation needs them: a fold's normal equations are the total minus the held-out runs'.

The problem is what every estimator's ``fit(problem)`` receives (see :mod:`shipid.identify.estimators`),
so it also carries, publicly, what some of them need beyond the normal equations: the ``model`` (its
terms' physical signs for the constrained estimators, its options for a nonlinear parameter), the
``campaign`` (to rebuild the design of a model variant) and the run ``strata`` (stratified
cross-validation folds).  :meth:`LinearProblem.with_parameters`, :meth:`~LinearProblem.with_weights`
and :meth:`~LinearProblem.variant` derive problems that reuse the per-DOF Gram matrices.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shipid.errors import FitError, ModelSpecError

__all__ = ["ParameterMap", "LinearProblem", "design_of"]


@dataclass
class ParameterMap:
    """θ = T φ + t₀: which coefficients are free, fixed (to a value) or linked (θ_i = factor·θ_j)."""

    names: list
    free: list
    T: np.ndarray
    t0: np.ndarray
    fixed: dict
    links: dict

    @classmethod
    def build(cls, names, fixed=None, links=None) -> "ParameterMap":
        fixed = dict(fixed or {})
        links = dict(links or {})
        position = {n: i for i, n in enumerate(names)}
        for name in list(fixed) + list(links):
            if name not in position:
                raise ModelSpecError(f"coefficient {name!r} is not a term of the model; terms: {', '.join(names)}")
        for name, (target, factor) in links.items():
            if target not in position:
                raise ModelSpecError(f"link {name} -> {target}: {target!r} is not a term of the model")
            if target in links or target in fixed or name in fixed:
                raise ModelSpecError(f"link {name} -> {target}: the target must be a free coefficient")
        free = [n for n in names if n not in fixed and n not in links]
        column = {n: j for j, n in enumerate(free)}
        T = np.zeros((len(names), len(free)))
        t0 = np.zeros(len(names))
        for i, n in enumerate(names):
            if n in fixed:
                t0[i] = float(fixed[n])
            elif n in links:
                target, factor = links[n]
                T[i, column[target]] = float(factor)
            else:
                T[i, column[n]] = 1.0
        return cls(list(names), free, T, t0, fixed, links)


def design_of(model, campaign):
    """The regressor blocks of ``model`` for every sample of ``campaign`` (targets: the measured forces),
    from its kinematics with the signals a run does not excite set to 0 (:mod:`shipid.identify.excitation`)."""
    from shipid.identify.excitation import assess_excitation

    k = assess_excitation(campaign).kinematics
    forces = {dof: campaign.column(dof) for dof in model.dofs}
    return model.design(k, campaign.particulars, forces, runs=campaign.samples["run"].to_numpy())


def _gram_blocks(design) -> dict:
    """Per DOF: (AᵀA, Aᵀy, yᵀy) of its block, unweighted, in the model's regression units."""
    out = {}
    for dof in design.dofs:
        A, _ = design.blocks[dof]
        y = design.target[dof]
        out[dof] = (A.T @ A, A.T @ y, float(y @ y))
    return out


class LinearProblem:
    """Weighted least squares min Σ_d w_d ‖A_d θ − y_d‖² in the free, column-scaled parameters.

    Attributes (after construction): ``G`` (q × q), ``b`` (q), ``yy`` — the scaled normal equations;
    ``column_scale`` (q) — φ = scaled / column_scale; ``n_obs`` — observations (samples × DOFs);
    ``model``, ``campaign``, ``strata`` — the context some estimators need (None when not given):
    the model whose design this is, the campaign it was built from, run id -> stratum label.
    """

    def __init__(self, design, pmap: ParameterMap, weights: dict, keep_runs: bool = False, _grams=None, *,
                 model=None, campaign=None, strata: dict | None = None, _variants: dict | None = None):
        self.design = design
        self.pmap = pmap
        self.weights = dict(weights)
        self.model = model
        self.campaign = campaign
        self._strata = None if strata is None else dict(strata)
        self.q = len(pmap.free)
        if self.q == 0:
            raise FitError("every coefficient is fixed or linked: nothing to fit")
        self._grams = _gram_blocks(design) if _grams is None else _grams
        # designs of model variants (a nonlinear parameter's trial values), shared by every derived problem
        self._variants = {} if _variants is None else _variants
        p = len(design.names)
        G = np.zeros((p, p))
        b = np.zeros(p)
        yy = 0.0
        for dof in design.dofs:
            index = design.blocks[dof][1]
            Gd, bd, yyd = self._grams[dof]
            w = self.weights[dof]
            G[np.ix_(index, index)] += w * Gd
            b[index] += w * bd
            yy += w * yyd
        self._reduce(G, b, yy)
        self.n_obs = design.n_samples * len(design.dofs)
        self._run_stats = self._per_run_stats() if keep_runs else None

    # --- derived problems (the per-DOF Gram matrices are reused) --------------------------------
    def _derive(self, design=None, pmap=None, weights=None, model=None, grams=None) -> "LinearProblem":
        return LinearProblem(self.design if design is None else design, self.pmap if pmap is None else pmap,
                             self.weights if weights is None else weights,
                             _grams=self._grams if grams is None else grams,
                             model=self.model if model is None else model, campaign=self.campaign,
                             strata=self._strata, _variants=self._variants)

    def with_weights(self, weights: dict) -> "LinearProblem":
        """The same problem with other DOF weights."""
        return self._derive(weights=weights)

    def with_parameters(self, fixed=None, links=None) -> "LinearProblem":
        """The same data with other fixed and linked coefficients (name -> value, name -> (target, factor))."""
        return self._derive(pmap=ParameterMap.build(self.design.names, fixed, links))

    def with_context(self, *, model=None, campaign=None, strata=None) -> "LinearProblem":
        """The same problem carrying the model, the campaign and the run strata (those given replace)."""
        out = self._derive(model=model)
        if campaign is not None:
            out.campaign = campaign
        if strata is not None:
            out._strata = dict(strata)
        return out

    def variant(self, **options) -> "LinearProblem":
        """The problem of the model with some options changed (e.g. ``decay=0.8``): the same campaign,
        parameter map and weights, the design rebuilt (and kept, so that a search over a nonlinear
        parameter builds each trial's design once)."""
        if self.model is None or self.campaign is None:
            raise FitError("this problem does not carry the model and campaign a model variant is built from")
        from shipid.models import make_model

        merged = {**self.model.options, **options}
        key = (self.model.kind, tuple(self.model.dofs), repr(sorted(merged.items())))
        if key not in self._variants:
            model = make_model(self.model.kind, self.model.dofs, **merged)
            if model.names != self.design.names:
                raise FitError(f"the model variant {options} has other terms than the model fitted")
            design = design_of(model, self.campaign)
            self._variants[key] = (model, design, _gram_blocks(design))
        model, design, grams = self._variants[key]
        return self._derive(design=design, model=model, grams=grams)

    # --- context -------------------------------------------------------------------------------
    @property
    def terms(self) -> list:
        """The model's terms (empty when the problem carries no model)."""
        return list(self.model.terms) if self.model is not None else []

    @property
    def signs(self) -> dict:
        """Coefficient name -> physical sign of its term (−1, +1; terms without a sign are left out)."""
        return {t.name: int(t.sign) for t in self.terms if t.sign}

    @property
    def strata(self) -> dict | None:
        """Run id -> stratum label for stratified folds: those given, else (test type, speed) of the
        campaign's runs, else None."""
        if self._strata is not None:
            return self._strata
        if self.campaign is not None:
            from shipid.identify.folds import run_strata

            return run_strata(self.campaign)
        return None

    @strata.setter
    def strata(self, value):
        self._strata = None if value is None else dict(value)

    def _reduce(self, G, b, yy):
        T, t0 = self.pmap.T, self.pmap.t0
        Gf = T.T @ G @ T
        bf = T.T @ (b - G @ t0)
        yyf = yy - 2 * b @ t0 + t0 @ G @ t0
        diag = np.diag(Gf).copy()
        if np.any(diag <= 0):
            zero = [self.pmap.free[j] for j in np.flatnonzero(diag <= 0)]
            raise FitError("these coefficients have an all-zero regressor in this campaign (nothing excites them): "
                           + ", ".join(zero))
        self.column_scale = np.sqrt(diag)
        s = self.column_scale
        self.G = Gf / np.outer(s, s)
        self.b = bf / s
        self.yy = float(yyf)

    def _per_run_stats(self):
        """Scaled normal equations of each run: run id -> (G_r, b_r, yy_r)."""
        runs = self.design.runs
        if runs is None:
            raise FitError("cross-validation needs run labels")
        boundaries = np.flatnonzero(runs[1:] != runs[:-1]) + 1
        starts = np.concatenate([[0], boundaries])
        stops = np.concatenate([boundaries, [len(runs)]])
        T, t0, s = self.pmap.T, self.pmap.t0, self.column_scale
        p = len(self.design.names)
        stats = {}
        for start, stop in zip(starts, stops):
            G = np.zeros((p, p))
            b = np.zeros(p)
            yy = 0.0
            for dof in self.design.dofs:
                A, index = self.design.blocks[dof]
                Ar = A[start:stop]
                yr = self.design.target[dof][start:stop]
                w = self.weights[dof]
                G[np.ix_(index, index)] += w * (Ar.T @ Ar)
                b[index] += w * (Ar.T @ yr)
                yy += w * float(yr @ yr)
            Gf = T.T @ G @ T / np.outer(s, s)
            bf = T.T @ (b - G @ t0) / s
            yyf = yy - 2 * b @ t0 + t0 @ G @ t0
            stats[runs[start]] = (Gf, bf, float(yyf), (stop - start) * len(self.design.dofs))
        return stats

    @property
    def run_stats(self):
        if self._run_stats is None:
            self._run_stats = self._per_run_stats()
        return self._run_stats

    # --- helpers shared by the estimators -------------------------------------------------------
    def theta(self, scaled: np.ndarray) -> np.ndarray:
        """All coefficients θ from the scaled free parameters."""
        return self.pmap.T @ (scaled / self.column_scale) + self.pmap.t0

    def residuals(self, theta: np.ndarray) -> dict:
        """Unweighted residuals y_d − A_d θ per DOF (regression units)."""
        out = {}
        for dof in self.design.dofs:
            A, index = self.design.blocks[dof]
            out[dof] = self.design.target[dof] - A @ theta[index]
        return out

    def gradient(self, theta: np.ndarray) -> np.ndarray:
        """Scaled Tᵀ Aᵀ W (y − A θ): the right-hand side of an iterative-refinement step."""
        p = len(self.design.names)
        g = np.zeros(p)
        for dof, r in self.residuals(theta).items():
            A, index = self.design.blocks[dof]
            g[index] += self.weights[dof] * (A.T @ r)
        return (self.pmap.T.T @ g) / self.column_scale

    def weighted_rss(self, theta: np.ndarray) -> float:
        return float(sum(self.weights[d] * r @ r for d, r in self.residuals(theta).items()))

    def dof_rss(self, theta: np.ndarray) -> dict:
        """Unweighted residual sum of squares per DOF (regression units squared), from the residuals
        themselves (not from the normal equations, whose cancellation would hide a near-exact fit)."""
        return {d: float(r @ r) for d, r in self.residuals(theta).items()}

    def dof_rss_change(self, theta0: np.ndarray):
        """A function θ -> {DOF: RSS_d(θ) − RSS_d(θ0)} (unweighted) that needs no pass over the samples:
        with δ = θ − θ0 it is δᵀ A_dᵀA_d δ − 2 δᵀ A_dᵀ r_d(θ0), the second factor taken once from the
        residuals at θ0 (so the difference keeps its precision however small it is)."""
        pulls = {}
        for dof, r in self.residuals(theta0).items():
            A, index = self.design.blocks[dof]
            pulls[dof] = (index, A.T @ r)

        def change(theta):
            delta = np.asarray(theta, dtype=float) - theta0
            out = {}
            for dof, (index, pull) in pulls.items():
                d = delta[index]
                out[dof] = float(d @ self._grams[dof][0] @ d - 2.0 * d @ pull)
            return out

        return change

    def covariance_theta(self, cov_scaled: np.ndarray) -> np.ndarray:
        """Covariance of θ from that of the scaled free parameters; coefficients that depend on an
        undetermined parameter (infinite variance) keep an infinite variance and unknown covariances."""
        Ts = self.pmap.T / self.column_scale
        bad = ~np.isfinite(np.diag(cov_scaled))
        finite = np.where(np.isfinite(cov_scaled), cov_scaled, 0.0)
        finite[bad, :] = 0.0
        finite[:, bad] = 0.0
        out = Ts @ finite @ Ts.T
        if bad.any():
            affected = np.any(Ts[:, bad] != 0, axis=1)
            out[affected, :] = np.nan
            out[:, affected] = np.nan
            out[affected, affected] = np.inf
        return out

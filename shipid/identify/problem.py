"""The linear least-squares problem of a fit, kept as normal equations.

The stacked design matrix of all DOFs (n·dofs × p) is never formed: each DOF's block is small and
its Gram matrix is scattered into the p × p normal matrix.  Fixed and linked coefficients are an
affine map θ = T φ + t₀ from the free parameters φ; columns are scaled to unit norm (the estimators
work on the scaled problem) so the solve and the diagnostics are well conditioned.  Per-run sums are
kept when cross-validation needs them: a fold's normal equations are the total minus the held-out runs'.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shipid.errors import FitError, ModelSpecError

__all__ = ["ParameterMap", "LinearProblem"]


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


class LinearProblem:
    """Weighted least squares min Σ_d w_d ‖A_d θ − y_d‖² in the free, column-scaled parameters.

    Attributes (after construction): ``G`` (q × q), ``b`` (q), ``yy`` — the scaled normal equations;
    ``column_scale`` (q) — φ = scaled / column_scale; ``n_obs`` — observations (samples × DOFs).
    """

    def __init__(self, design, pmap: ParameterMap, weights: dict, keep_runs: bool = False, _grams=None):
        self.design = design
        self.pmap = pmap
        self.weights = dict(weights)
        self.q = len(pmap.free)
        if self.q == 0:
            raise FitError("every coefficient is fixed or linked: nothing to fit")
        if _grams is None:
            _grams = {}
            for dof in design.dofs:
                A, index = design.blocks[dof]
                y = design.target[dof]
                _grams[dof] = (A.T @ A, A.T @ y, float(y @ y))
        self._grams = _grams
        p = len(design.names)
        G = np.zeros((p, p))
        b = np.zeros(p)
        yy = 0.0
        for dof in design.dofs:
            index = design.blocks[dof][1]
            Gd, bd, yyd = _grams[dof]
            w = self.weights[dof]
            G[np.ix_(index, index)] += w * Gd
            b[index] += w * bd
            yy += w * yyd
        self._reduce(G, b, yy)
        self.n_obs = design.n_samples * len(design.dofs)
        self._run_stats = self._per_run_stats() if keep_runs else None

    def with_weights(self, weights: dict) -> "LinearProblem":
        """The same problem with other DOF weights (the Gram matrices are reused)."""
        return LinearProblem(self.design, self.pmap, weights, _grams=self._grams)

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

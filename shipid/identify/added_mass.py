"""Added mass the campaign cannot identify: found, replaced by empirical estimates, kept physical.

* :func:`undetermined_added_masses` — which added-mass coefficients the campaign does not determine.
  Judged against the data's noise and each coefficient's own scale: with the per-DOF weights of the fit
  (1/σ² of each DOF's residuals) the standard error a free coefficient would get is σ_θ = √(s² [G⁺]_jj)/c_j
  (G the unit-diagonal Gram matrix, c_j the column scale, s² the weighted residual variance; infinite in
  the null space: collinear with other terms, e.g. Y_v̇ through the Munk moment (X_u̇ − Y_v̇) u v in N,
  which is |u| v at forward speed, the lift term N_|u|v).  A coefficient is undetermined when σ_θ exceeds
  ``RATIO`` times its scale — the size of its empirical estimate for a diagonal added mass, for a
  coupling the larger of its estimate and ``COUPLING_SCALE`` × √(A_ii A_jj) of the two diagonal estimates
  — i.e. the campaign cannot tell it to better than ±50 % of what it is expected to be — unless the
  campaign's own estimate stands out of its error bar by ``STRONG_T`` standard errors (a hull whose added
  mass is far from the regressions, clearly measured).  The worst is replaced by its estimate and the rest
  judged again (fixing one can determine another), until none is left.
* :func:`physical_replacements` — after the fit, the fitted added masses that make the added mass
  unphysical (a negative diagonal added mass, M_RB + M_A not positive definite), to be replaced.
* :func:`check_fixed_values` — a user's ``--fix`` value far (> ``FIX_RATIO``×) from the campaign's own
  estimate or the empirical one, or of the wrong sign: a warning naming the likely unit mistake.
"""
from __future__ import annotations

import warnings

import numpy as np

from shipid.models.mass import mass_matrices, mass_matrix_problems, DOF_INDEX

__all__ = ["undetermined_added_masses", "physical_replacements", "check_fixed_values", "ImplausibleFixWarning",
           "RATIO", "COUPLING_SCALE", "FIX_RATIO"]

RATIO = 0.5
COUPLING_SCALE = 0.1
STRONG_T = 5.0
FIX_RATIO = 30.0
_DIAG = {"X": "Xudot", "Y": "Yvdot", "K": "Kpdot", "N": "Nrdot"}
_ACCEL_DOF = {"u": "X", "v": "Y", "p": "K", "r": "N"}


class ImplausibleFixWarning(UserWarning):
    """A fixed coefficient's value is orders of magnitude off, or of the wrong sign."""


def _scale(name: str, estimates: dict) -> float:
    """The size at which an added-mass coefficient matters (model units)."""
    est = abs(estimates[name][0])
    row, col = name[0], _ACCEL_DOF.get(name[1])
    if row == col:
        return est
    pair = [abs(estimates[_DIAG[d]][0]) for d in (row, col) if _DIAG[d] in estimates]
    return max(est, COUPLING_SCALE * float(np.sqrt(np.prod(pair)))) if len(pair) == 2 else est


def least_squares_estimates(problem, sigma2: float) -> tuple:
    """(value, standard error) of each free coefficient by least squares: name -> value, name -> stderr
    (inf when not determined at all; the value is then the minimum-norm one)."""
    G = problem.G
    evals, evecs = np.linalg.eigh(G)
    keep = evals > 1e-12 * max(evals.max(), 1e-300)
    pinv = (evecs[:, keep] / evals[keep]) @ evecs[:, keep].T
    theta = problem.theta(pinv @ problem.b)
    var = np.diag(pinv) * sigma2
    in_null = np.sum(evecs[:, ~keep] ** 2, axis=1) > 1e-8 if (~keep).any() else np.zeros(len(G), dtype=bool)
    se = np.sqrt(np.clip(var, 0.0, None)) / problem.column_scale
    se[in_null] = np.inf
    names = problem.pmap.names
    return {n: float(theta[names.index(n)]) for n in problem.pmap.free}, dict(zip(problem.pmap.free, se))


def undetermined_added_masses(base, model, fixed: dict, links, estimates: dict, protected=(), sigma2: float = 1.0) -> list:
    """The added-mass coefficients to estimate, in the order chosen: [(name, stderr, scale)].

    base : the fit's :class:`~shipid.identify.problem.LinearProblem` (its per-DOF weights; derived
    problems reuse its Gram matrices); fixed / links : what the fit holds (names already fixed are left
    alone); estimates : name -> (value, source) in the model's units; protected : names the user fixed
    or linked; sigma2 : the weighted residual variance of the first fit pass.
    """
    fixed = dict(fixed)
    chosen = []
    candidates = [n for n in estimates if n not in protected]
    for _ in range(len(candidates)):
        free = [n for n in model.names if n not in fixed and n not in (links or {})]
        pool = [n for n in candidates if n in free]
        if not pool or len(free) <= 1:
            break
        value, se = least_squares_estimates(base.with_parameters(fixed, links), sigma2)
        ratio = {n: se[n] / max(_scale(n, estimates), 1e-300) for n in pool
                 if not abs(value[n]) > STRONG_T * se[n]}
        if not ratio:
            break
        worst = max(ratio, key=lambda n: (ratio[n], -pool.index(n)))
        if not ratio[worst] > RATIO:
            break
        chosen.append((worst, float(se[worst]), _scale(worst, estimates)))
        fixed[worst] = estimates[worst][0]
    return chosen


def physical_replacements(model, theta, particulars, estimates: dict, replaceable) -> list:
    """Fitted added masses to replace by their estimates so that the added mass becomes physical:
    every diagonal one that is not positive (a derivative ≥ 0: negative added mass, or none at all where a
    sign constraint held it at its bound of 0 — the data wanted the wrong sign), else (M_RB + M_A not
    positive definite) the coupling of largest normalised size.  Empty when physical or nothing
    replaceable is to blame."""
    values = dict(zip(model.names, theta))
    pool = [n for n in replaceable if n in estimates]
    diagonal = [n for n in pool if n in _DIAG.values() and n[0] in model.dofs and values[n] >= 0]
    if diagonal:
        return diagonal
    if not mass_matrix_problems(model, values, particulars):
        return []
    M_RB, M_A = mass_matrices(model, values, particulars)
    M = M_RB + M_A
    d = np.sqrt(np.abs(np.diag(M))) + 1e-300
    size = {}
    for n in pool:
        row, col = DOF_INDEX[n[0]], DOF_INDEX[_ACCEL_DOF[n[1]]]
        if row != col:
            size[n] = abs(M_A[row, col]) / (d[row] * d[col])
    if size:
        return [max(size, key=size.get)]
    return [n for n in pool if n in _DIAG.values()][:1]


def check_fixed_values(model, particulars, fixed: dict, campaign_values: dict | None = None, warn: bool = True) -> list:
    """Plausibility of user-fixed values: warnings (also issued as :class:`ImplausibleFixWarning` when
    ``warn``) for a value more than ``FIX_RATIO`` times off the campaign's own estimate (``campaign_values``:
    name -> value the campaign determines, when it does) or the empirical estimate, or of the wrong sign
    for a sign-constrained term; each names the coefficient, the two values and the likely cause (a prime
    value given to an SI model, or the reverse, with the conversion factor)."""
    from shipid.models.base import ManoeuvringModel

    estimates = model.added_mass_estimates(particulars)
    units = model.units()
    prime_model = all(u.endswith("(prime)") for u in units.values())
    out = []
    for name, value in (fixed or {}).items():
        if name not in model.names:
            continue
        term = model.term(name)
        unit = units[name]
        value = float(value)
        # SI value x f = prime value at U0 (the factor of the equivalent dimensional coefficient)
        f = ManoeuvringModel.prime_factor(model, term, particulars)
        if term.sign and value * term.sign < 0:
            out.append(f"--fix {name} = {value:.4g} [{unit}] has the wrong sign: physics wants {name} "
                       f"{'<= 0' if term.sign < 0 else '>= 0'}" + (f" (the empirical estimate is {estimates[name][0]:.4g}, "
                                                                  f"{estimates[name][1]})" if name in estimates else "") + ".")
        refs = []
        if campaign_values and name in campaign_values:
            refs.append(("the campaign's own estimate", float(campaign_values[name])))
        if name in estimates:
            refs.append((f"the empirical estimate ({estimates[name][1]})", float(estimates[name][0])))
        for label, ref in refs:
            if ref == 0.0 or value == 0.0:
                continue
            ratio = abs(value / ref)
            if 1.0 / FIX_RATIO <= ratio <= FIX_RATIO:
                continue
            if prime_model:
                cause = (f"it looks like an SI value given to this prime model: in prime units it would be "
                         f"{value * f:.4g} (SI × {f:.4g})" if 0.1 <= abs(value * f / ref) <= 10 else "")
            else:
                cause = (f"it looks like a prime value given to this SI model: in SI it would be {value / f:.4g} "
                         f"{unit} (prime / {f:.4g}, i.e. × {1 / f:.4g})" if 0.1 <= abs(value / (f * ref)) <= 10 else "")
            out.append(f"--fix {name} = {value:.4g} [{unit}] is {ratio:.3g}× {label}, {ref:.4g} [{unit}]"
                       + (f": {cause}." if cause else ": check its units (the model's are "
                          + ("prime" if prime_model else "SI") + ")."))
            break
    if warn:
        for text in out:
            warnings.warn(text, ImplausibleFixWarning, stacklevel=2)
    return out

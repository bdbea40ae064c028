"""Identifiability diagnostics: condition number, variance-inflation factors, correlated estimates,
and plain advice on which tests would separate coefficients the campaign cannot tell apart."""
from __future__ import annotations

import numpy as np

__all__ = ["diagnose", "VIF_WARN"]

VIF_WARN = 1000.0
CORRELATION_WARN = 0.98

_ADVICE = {
    "u": "runs at three or more carriage speeds (resistance runs and the other tests repeated at each speed)",
    "v": "static drift and pure sway runs over a range of drift angles / sway amplitudes",
    "r": "pure yaw and yaw-with-drift runs over a range of r' amplitudes",
    "p": "forced roll runs (pure_roll) at several amplitudes and frequencies",
    "phi": "static heel runs, and heel combined with drift",
    "delta": "static rudder runs, and rudder combined with drift",
    "thrust": "runs at different propeller rates at the same speed",
    "udot": "surge acceleration tests",
    "vdot": "pure sway runs at two or more frequencies",
    "rdot": "pure yaw runs at two or more frequencies",
    "pdot": "forced roll runs at two or more frequencies",
}


def undetermined(coefficients) -> list:
    """Fitted coefficients whose standard error exceeds their value (|t| < 1): the data are consistent
    with zero, or with twice the value."""
    return [n for n, c in coefficients.items()
            if c.status == "fitted" and c.stderr is not None and np.isfinite(c.stderr) and abs(c.value) < c.stderr]


def diagnose(problem, terms) -> dict:
    """Condition number and VIF of the scaled free parameters, warnings with advice."""
    G = problem.G  # unit diagonal: the (uncentred) correlation matrix of the weighted regressors
    evals, evecs = np.linalg.eigh(G)
    lo = max(evals.min(), 0.0)
    condition = float(np.sqrt(evals.max() / lo)) if lo > 0 else float("inf")
    # VIF_j = [G⁻¹]_jj from the eigen-decomposition; a parameter with weight in the null space
    # (collinear with others exactly, to round-off) has an infinite VIF
    null = evals <= 1e-12 * evals.max()
    inv = (evecs[:, ~null] / evals[~null]) @ evecs[:, ~null].T
    vif = np.diag(inv).copy()
    in_null = np.sum(evecs[:, null] ** 2, axis=1) > 1e-8 if null.any() else np.zeros(len(G), dtype=bool)
    vif[in_null] = np.inf
    free = problem.pmap.free
    vifs = {name: float(v) for name, v in zip(free, vif)}
    d = np.sqrt(np.abs(np.diag(inv)))
    d[d == 0] = 1.0
    corr = np.clip(inv / np.outer(d, d), -1.0, 1.0)
    corr[in_null, :] = 0.0
    corr[:, in_null] = 0.0
    pairs = []
    iu = np.triu_indices(len(free), 1)
    strong = np.abs(corr[iu]) > CORRELATION_WARN
    for i, j in zip(iu[0][strong], iu[1][strong]):
        pairs.append((free[i], free[j], float(corr[i, j])))
    pairs.sort(key=lambda x: -abs(x[2]))
    by_name = {t.name: t for t in terms}
    warnings = []
    unidentifiable = [n for n, v in vifs.items() if not np.isfinite(v)]
    if unidentifiable:
        variables = sorted({v for n in unidentifiable for v in by_name[n].variables} & set(_ADVICE))
        warnings.append(
            f"{len(unidentifiable)} coefficient(s) cannot be determined from this campaign at all (exactly collinear "
            "with others; their standard errors are infinite and their values arbitrary): " + ", ".join(unidentifiable)
            + (f". Tests that would separate them: {'; '.join(_ADVICE[v] for v in variables)}." if variables else ".")
            + " Fix or link them, or use ridge.")
    weak = [n for n, v in vifs.items() if np.isfinite(v) and v > VIF_WARN]
    if weak:
        variables = sorted({v for n in weak for v in by_name[n].variables} & set(_ADVICE))
        advice = "; ".join(_ADVICE[v] for v in variables)
        warnings.append(
            f"{len(weak)} coefficient(s) are poorly identifiable from this campaign (VIF > {VIF_WARN:g}): "
            + ", ".join(weak) + (f". Tests that would separate them: {advice}." if advice else ".")
        )
    if pairs:
        shown = ", ".join(f"{a}/{b} ({c:+.3f})" for a, b, c in pairs[:8])
        warnings.append(f"{len(pairs)} pair(s) of estimates are correlated beyond ±{CORRELATION_WARN}: {shown}"
                        + (" ..." if len(pairs) > 8 else "") + ". Consider fixing or linking one of each pair, or ridge.")
    if not np.isfinite(condition) or condition > 1e6:
        warnings.append(f"the scaled design matrix is ill-conditioned (condition number {condition:.3g}): "
                        "the campaign does not separate all terms; see the VIF column.")
    return {"condition_number": condition, "vif": vifs, "correlated_pairs": pairs[:50], "warnings": warnings}

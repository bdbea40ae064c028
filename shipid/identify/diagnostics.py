"""Identifiability diagnostics: condition number, variance-inflation factors, correlated estimates,
the sets of coefficients the campaign cannot tell apart, and plain advice on which test would
identify each coefficient it does not."""
from __future__ import annotations

import numpy as np

__all__ = ["diagnose", "undetermined", "advice_for", "advice_for_all", "advice_phrases", "set_advice", "collinear_sets", "identifiability", "yaw_identification",
           "VIF_WARN", "IDENTIFIED", "NOT_IDENTIFIED"]

VIF_WARN = 1000.0
CORRELATION_WARN = 0.98
NULL_TOL = 1e-12          # eigenvalue of the unit-diagonal Gram matrix, relative to its largest: not determined
MEMBER_WEIGHT = 0.05      # |component| of a null direction that makes a coefficient a member of its set

IDENTIFIED = ("fitted", "at bound")
NOT_IDENTIFIED = ("unidentified", "estimated")

_ADDED_MASS_ADVICE = {
    "udot": "surge acceleration runs (the carriage accelerating and decelerating, or speed changes of a free-running model)",
    "vdot": "pure sway PMM runs (sway acceleration v̇), at two or more frequencies",
    "rdot": "pure yaw PMM runs (yaw acceleration ṙ), at two or more frequencies",
    "pdot": "forced roll runs (pure_roll) at two or more frequencies, or roll decay tests",
}
_ROLL_ADVICE = ("roll decay tests, or forced roll at two or more speeds (with the heel term |u|p in the model one speed "
                "cannot separate the roll damping from it)")


def advice_phrases(term) -> list:
    """The tests that would identify ``term``'s coefficient, as phrases (see :func:`advice_for`)."""
    variables = term.variables
    if term.group == "added mass":
        accel = next(iter(term.powers))
        own = {"X": "udot", "Y": "vdot", "K": "pdot", "N": "rdot"}[term.name[0]]
        if accel == own or len(term.dofs) == 1:
            return [_ADDED_MASS_ADVICE[accel]]
        # a coupling of the symmetric matrix is seen through both accelerations (Yrdot: ṙ in Y and v̇ in N)
        return [_ADDED_MASS_ADVICE[accel], _ADDED_MASS_ADVICE[own]]
    if term.group == "low-speed drag":
        return ["slow runs (U well below the service speed) or decay tests at low speed"]
    if "p" in variables:
        return [_ROLL_ADVICE + (", at two or more amplitudes" if term.powers.get("p", 0) >= 3 else "")]
    if term.group == "rudder" or "delta" in variables:
        if "r" in variables:
            return ["rudder runs while yawing (pure yaw or rotating arm with rudder angles) at several speeds"]
        if "v" in variables:
            return ["rudder runs combined with drift (drift_rudder) at several drift angles and speeds"]
        return ["rudder runs (static rudder, rudder with drift) at several speeds and propeller rates"]
    if "r" in variables:
        return ["pure yaw PMM or rotating-arm runs over a range of r′" + (", combined with drift (yaw with drift)"
                                                                          if "v" in variables else "")]
    if "phi" in variables:
        return ["static heel runs" + (", and heel combined with drift" if "v" in variables else "")]
    if "thrust" in variables:
        return ["runs at different propeller rates at the same speed"]
    if "v" in variables:
        return ["static drift and pure sway runs over a range of drift angles"]
    return ["resistance runs at three or more speeds"]


def advice_for(term) -> str:
    """The test that would identify ``term``'s coefficient, in plain words."""
    return "; and ".join(advice_phrases(term))


def advice_for_all(terms) -> str:
    """The tests that would identify a group of coefficients, each named once."""
    phrases = []
    for term in terms:
        phrases += [p for p in advice_phrases(term) if p not in phrases]
    return "; ".join(phrases)


def set_advice(terms) -> str:
    """The tests that would separate a collinear set: when its members differ only in their power of u
    (|u|v and u²v, p and |u|p), speeds; else what identifies each member."""
    patterns = {tuple(sorted((k, v) for k, v in t.powers.items() if k not in ("u", "U", "1"))) for t in terms}
    if len(terms) > 1 and len(patterns) == 1 and all(t.group != "added mass" for t in terms):
        if any("p" in t.variables for t in terms):
            return _ROLL_ADVICE
        return "runs at three or more carriage speeds (resistance runs and the other tests repeated at each speed)"
    return advice_for_all(terms)


def undetermined(coefficients) -> list:
    """Fitted coefficients whose standard error exceeds their value (|t| < 1): the data are consistent
    with zero, or with twice the value."""
    return [n for n, c in coefficients.items()
            if c.status == "fitted" and c.stderr is not None and np.isfinite(c.stderr) and abs(c.value) < c.stderr]


def collinear_sets(G, names, tol: float = NULL_TOL) -> list:
    """Sets of free coefficients the campaign determines only in combination: the connected groups of the
    projector onto the (numerical) null space of the unit-diagonal Gram matrix ``G`` (the null space of
    independent pairs has arbitrary basis vectors mixing them; its projector does not)."""
    evals, evecs = np.linalg.eigh(G)
    null = evals <= tol * max(evals.max(), 1e-300)
    if not null.any():
        return []
    V = evecs[:, null]
    P = np.abs(V @ V.T)
    member = np.diag(P) > MEMBER_WEIGHT**2
    linked = (P > MEMBER_WEIGHT**2) & np.outer(member, member)
    sets, seen = [], set()
    for start in np.flatnonzero(member):
        if start in seen:
            continue
        group, frontier = {start}, [start]
        while frontier:
            i = frontier.pop()
            for j in np.flatnonzero(linked[i]):
                if j not in group:
                    group.add(j)
                    frontier.append(j)
        seen |= group
        sets.append([names[i] for i in sorted(group)])
    return sets


def _groups(names, pairs) -> list:
    """Connected groups of ``names`` under the correlated ``pairs`` (names outside them stay single)."""
    parent = {n: n for n in names}

    def root(n):
        while parent[n] != n:
            n = parent[n]
        return n

    for a, b in pairs:
        if a in parent and b in parent:
            parent[root(a)] = root(b)
    out = {}
    for n in names:
        out.setdefault(root(n), []).append(n)
    return list(out.values())


def diagnose(problem, terms) -> dict:
    """Condition number, VIF, correlated pairs and collinear sets of the scaled free parameters, warnings
    with the tests that would separate them."""
    G = problem.G  # unit diagonal: the (uncentred) correlation matrix of the weighted regressors
    evals, evecs = np.linalg.eigh(G)
    lo = max(evals.min(), 0.0)
    condition = float(np.sqrt(evals.max() / lo)) if lo > 0 else float("inf")
    # VIF_j = [G⁻¹]_jj from the eigen-decomposition; a parameter with weight in the null space
    # (collinear with others exactly, to round-off) has an infinite VIF
    null = evals <= NULL_TOL * evals.max()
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
    sets = collinear_sets(G, list(free)) if null.any() else []
    warnings = []
    for members in sets:
        warnings.append(
            "these coefficients cannot be determined separately from this campaign, only a combination of them: "
            + ", ".join(members) + " (exactly collinear: each alone has an infinite standard error and its value is "
            "the minimum-norm split, status 'unidentified'). Tests that would separate them: "
            + set_advice([by_name[n] for n in members]) + ". Or fix or link all but one of them.")
    weak = [n for n, v in vifs.items() if np.isfinite(v) and v > VIF_WARN]
    if weak:
        groups = _groups(weak, [(a, b) for a, b, _ in pairs])
        told = [f"{', '.join(g)}: {set_advice([by_name[n] for n in g])}" for g in groups if len(g) > 1]
        single = [n for g in groups if len(g) == 1 for n in g]
        warnings.append(
            f"{len(weak)} coefficient(s) are poorly identifiable from this campaign (VIF > {VIF_WARN:g}): "
            + ", ".join(weak) + "."
            + (" Nearly collinear, they cannot be determined separately; tests that would separate them: "
               + "; ".join(told) + "." if told else "")
            + (f" Tests that would determine {', '.join(single)}: {advice_for_all([by_name[n] for n in single])}."
               if single else ""))
    if pairs:
        shown = ", ".join(f"{a}/{b} ({c:+.3f})" for a, b, c in pairs[:8])
        warnings.append(f"{len(pairs)} pair(s) of estimates are correlated beyond ±{CORRELATION_WARN}: {shown}"
                        + (" ..." if len(pairs) > 8 else "") + ". Consider fixing or linking one of each pair, or ridge.")
    if not np.isfinite(condition) or condition > 1e6:
        warnings.append(f"the scaled design matrix is ill-conditioned (condition number {condition:.3g}): "
                        "the campaign does not separate all terms; see the VIF column.")
    return {"condition_number": condition, "vif": vifs, "correlated_pairs": pairs[:50], "collinear_sets": sets,
            "warnings": warnings}


def identifiability(coefficients) -> dict:
    """Status -> coefficient names (identified = fitted or at bound; estimated; fixed; linked; unidentified)."""
    groups = {"identified": [], "estimated": [], "fixed": [], "linked": [], "unidentified": []}
    for name, c in coefficients.items():
        key = "identified" if c.status in IDENTIFIED else c.status
        groups.setdefault(key, []).append(name)
    return groups


def yaw_identification(coefficients, model, excitation: dict | None) -> tuple:
    """(identified in yaw, reason): the campaign has yaw runs (its yaw rate r is excited), the yaw
    added mass Nrdot is identified or estimated (or fixed by the user), and no yaw-rate term of the
    hull's side force and yaw moment is unidentified.  A manoeuvre simulated with a model that fails this
    extrapolates into motions the campaign never tested."""
    runs = (excitation or {}).get("excited_runs", {})
    if excitation is not None and runs.get("r", 0) == 0:
        return False, "the campaign has no yaw runs (its yaw rate r is nowhere excited)"
    nrdot = coefficients.get("Nrdot")
    if nrdot is not None and nrdot.status == "unidentified":
        return False, "the yaw added mass Nrdot is neither identified nor estimated"
    # the hull's yaw-rate terms (rudder-while-yawing corrections are extensions a PMM rarely separates)
    yaw_terms = [t.name for t in model.terms if "r" in t.variables and t.group not in ("added mass", "rudder")
                 and any(d in ("Y", "N") for d in t.dofs)]
    missing = [n for n in yaw_terms if coefficients[n].status == "unidentified"]
    if missing:
        return False, "yaw-rate terms are not identified: " + ", ".join(missing)
    return True, "yaw-rate terms and Nrdot identified or estimated; the campaign has yaw runs"

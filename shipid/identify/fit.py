"""Fitting a model to a campaign: design, weighting, estimator, result."""
from __future__ import annotations

import datetime as _dt

import numpy as np
from scipy import stats

from shipid.identify.autolinks import slipstream_autolinks
from shipid.identify.diagnostics import diagnose, undetermined
from shipid.identify.estimators import OLS, ConstrainedLS
from shipid.identify.metrics import dof_metrics
from shipid.errors import FitError
from shipid.identify.problem import LinearProblem, ParameterMap
from shipid.identify.result import Coefficient, FitResult
from shipid.models.base import Kinematics

__all__ = ["fit_model", "envelope_of", "build_design"]


def build_design(model, campaign):
    k = Kinematics.from_campaign(campaign)
    forces = {dof: campaign.column(dof) for dof in model.dofs}
    return model.design(k, campaign.particulars, forces, runs=campaign.samples["run"].to_numpy())


def fit_model(campaign, model, estimator=None, *, fixed=None, links=None, reweight: bool = True, design=None,
              auto_links: bool = True) -> FitResult:
    """Fit ``model`` to ``campaign`` with ``estimator`` (default :class:`OLS`).

    The DOFs are fitted together (the added-mass coefficients are shared).  Each DOF is weighted by
    the inverse of its residual variance (feasible generalised least squares: a first OLS pass with
    each DOF normalised by its mean square, then the estimator with weights 1/σ²_dof), so forces and
    moments of very different magnitudes count in proportion to how well they can be fitted.

    fixed : name -> value, held at that value (added masses from elsewhere, the low-speed drag ...);
    links : name -> (target, factor): θ_name = factor · θ_target.
    auto_links : link the rudder's thrust terms to its u² terms by momentum theory when the campaign does
        not separate them (its rudder samples all at one propeller loading; see :mod:`shipid.identify.autolinks`),
        with a warning; pairs the user fixed or linked are left alone.  False fits them freely.
    """
    from shipid.identify.nonlinear import NonlinearLS

    if isinstance(estimator, NonlinearLS):
        return _with_propeller(estimator.fit_campaign(campaign, model, fixed=fixed, links=links, auto_links=auto_links),
                               campaign)
    estimator = OLS() if estimator is None else estimator
    part = campaign.particulars
    design = build_design(model, campaign) if design is None else design
    kin = Kinematics.from_campaign(campaign)
    set_by_default = model.default_fixed(part, kin)
    all_fixed = dict(set_by_default)
    unexcited = [n for n in _unexcited(design) if n not in all_fixed and n not in (fixed or {})]
    if len(unexcited) == len([n for n in model.names if n not in all_fixed and n not in (fixed or {})]):
        raise FitError("nothing in this campaign excites any term of the model (no motion?)")
    all_fixed.update({n: 0.0 for n in unexcited})
    all_fixed.update(fixed or {})
    user_named = set(fixed or {}) | set(links or {}) | {target for target, _ in (links or {}).values()}
    slipstream = slipstream_autolinks(model, part, design, held=all_fixed, user=user_named, enabled=auto_links)
    links = {**slipstream.links, **(links or {})} or None
    pmap = ParameterMap.build(model.names, all_fixed, links)
    weights = {dof: 1.0 / max(float(np.mean(design.target[dof] ** 2)), 1e-300) for dof in model.dofs}
    problem = LinearProblem(design, pmap, weights)
    strata = {run_id: (row["test_type"], round(float(row["U"]), 3)) for run_id, row in campaign.runs.iterrows()}
    if reweight:
        first = OLS(refine=1).fit(problem)
        residuals = problem.residuals(problem.theta(first.coef_))
        # floor: an exact fit (noise-free data) must not give infinite weights
        weights = {dof: 1.0 / max(float(np.mean(r**2)), 1e-20 / weights[dof]) for dof, r in residuals.items()}
    grams = problem._grams  # per-DOF Gram matrices: every re-solve below reuses them

    def solve(fixed_now):
        pm = ParameterMap.build(model.names, fixed_now, links)
        pr = LinearProblem(design, pm, weights, _grams=grams)
        pr.strata = strata
        estimator.fit(pr, terms=model.terms) if isinstance(estimator, ConstrainedLS) else estimator.fit(pr)
        return pm, pr, pr.theta(estimator.coef_)

    pmap, problem, theta = solve(all_fixed)
    held_at_zero = []
    for _ in range(len(model.dissipative_terms)):
        # active set: a dissipative term with the wrong sign is held at 0 and the rest refitted
        wrong = [n for n in model.dissipative_terms
                 if n in pmap.free and theta[model.names.index(n)] > 0 and n not in (fixed or {})]
        if not wrong:
            break
        held_at_zero += [(n, float(theta[model.names.index(n)])) for n in wrong]
        all_fixed.update({n: 0.0 for n in wrong})
        pmap, problem, theta = solve(all_fixed)
    matched = model.matched_fixed(dict(zip(model.names, theta)), part) if hasattr(model, "matched_fixed") else {}
    matched = {n: v for n, v in matched.items() if n not in (fixed or {})}
    if matched:
        # coefficients set from the fitted ones (the low-speed drag): fix them and solve once more
        all_fixed.update(matched)
        pmap, problem, theta = solve(all_fixed)
    cov = problem.covariance_theta(estimator.cov_)
    result = _result(campaign, model, design, problem, estimator, theta, cov, weights)
    if hasattr(estimator, "alpha_") and estimator.cv_scores_ and estimator.alpha_ in (min(estimator.alphas), max(estimator.alphas)):
        result.diagnostics["warnings"].append(f"the ridge penalty chosen ({estimator.alpha_:.3g}) is at the edge of the "
                                              "searched range: widen `alphas`.")
    if hasattr(estimator, "alpha_"):
        result.diagnostics.setdefault("notes", []).append(
            f"ridge penalty {estimator.alpha_:.3g} (relative, by cross-validation over runs): the intervals are those of the "
            "shrunken estimate and leave out its bias.")
    if held_at_zero:
        result.diagnostics["warnings"].insert(0, "anti-damping held at 0 so that the model dissipates energy at low "
                                              "speed: " + ", ".join(f"{n} came out {v:+.3g}" for n, v in held_at_zero)
                                              + " (the campaign does not determine it; forced roll at low speed or a roll decay test would).")
    if unexcited:
        result.diagnostics["warnings"].insert(0, "nothing in this campaign excites " + ", ".join(unexcited)
                                              + ": they are set to 0 (add tests that vary their variables, or fix them from elsewhere).")
    if slipstream.links:
        result.diagnostics["warnings"].insert(0, slipstream.warning())
        result.settings["auto_links"] = slipstream.settings()
    notes = result.diagnostics.setdefault("notes", [])
    notes += slipstream.notes()
    set_by_model = [n for n in set_by_default if n not in (fixed or {})]
    if set_by_model:
        notes.append("set, not fitted: " + ", ".join(
            f"{n} = {result.coefficients[n].value:.4g} {result.coefficients[n].unit}" for n in set_by_model)
            + (" (Xudot: Söding's estimate, the campaign has no surge acceleration)" if "Xudot" in set_by_model else "")
            + (_low_speed_note(model) if "Xlin" in set_by_model else ""))
    return _with_propeller(result, campaign)


def _with_propeller(result, campaign):
    """Attach the propeller's thrust model when the campaign measured n and T and the diameter is known."""
    from shipid.identify.propeller import propeller_for_campaign

    result.propeller = propeller_for_campaign(campaign, result.diagnostics.setdefault("notes", []))
    return result


def _low_speed_note(model) -> str:
    how = model.options.get("low_speed")
    if how == "match":
        return (f" (low-speed drag: matched to the fitted drag at {model.options['transition']:g}·U0 and continued "
                "linearly to U = 0, fading as e^(−aU) above)")
    return " (low-speed drag: −m/T from the particulars' time constants)"


def _unexcited(design) -> list:
    """Coefficients whose regressor is zero in every DOF for this campaign."""
    energy = np.zeros(len(design.names))
    for dof in design.dofs:
        A, index = design.blocks[dof]
        energy[index] += np.einsum("ij,ij->j", A, A)
    return [n for n, e in zip(design.names, energy) if e == 0.0]


def _result(campaign, model, design, problem, estimator, theta, cov, weights) -> FitResult:
    from shipid import __version__

    part = campaign.particulars
    pmap = problem.pmap
    units = model.units()
    diag = diagnose(problem, model.terms)
    n_obs = problem.n_obs
    q = problem.q
    at_bound = set(getattr(estimator, "active_", []))
    # ridge shrinks: its effective number of parameters (trace of the hat matrix) enters AIC/BIC
    q_eff = float(getattr(estimator, "effective_parameters_", q - len(at_bound)))
    tcrit = float(stats.t.ppf(0.975, max(n_obs - q, 1)))
    with np.errstate(invalid="ignore"):
        se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    coefficients = {}
    for i, (name, term) in enumerate(zip(model.names, model.terms)):
        if name in pmap.fixed:
            coefficients[name] = Coefficient(name, float(theta[i]), units[name], "fixed", group=term.group)
        elif name in at_bound:
            coefficients[name] = Coefficient(name, float(theta[i]), units[name], "at bound", group=term.group)
        elif name in pmap.links:
            coefficients[name] = Coefficient(name, float(theta[i]), units[name], "linked", stderr=float(se[i]),
                                             group=term.group, link=tuple(pmap.links[name]))
        else:
            finite = np.isfinite(se[i])
            coefficients[name] = Coefficient(name, float(theta[i]), units[name], "fitted" if finite else "unidentified",
                                             stderr=float(se[i]),
                                             ci95=(float(theta[i] - tcrit * se[i]), float(theta[i] + tcrit * se[i])) if finite else None,
                                             group=term.group, vif=diag["vif"].get(name))
    residuals = problem.residuals(theta)
    metrics = {}
    sigma = {}
    loglik = 0.0
    for dof in model.dofs:
        scale = design.scale[dof]
        measured = (design.target[dof] + design.offset[dof]) * scale
        predicted = measured - residuals[dof] * scale
        metrics[dof] = dof_metrics(measured, predicted)
        s2 = float(np.mean(residuals[dof] ** 2))
        sigma[dof] = float(np.sqrt(s2))
        # likelihood of the SI residuals (Gaussian, one variance per DOF), so that AIC and BIC of
        # models regressed in different units (SI, prime) compare on the same data
        s2_si = float(np.mean((measured - predicted) ** 2))
        loglik += -0.5 * len(measured) * (np.log(2 * np.pi * max(s2_si, 1e-300)) + 1.0)
    weak = undetermined(coefficients)
    if weak:
        diag["warnings"].append(f"{len(weak)} fitted coefficient(s) have a standard error larger than their value (|t| < 1): "
                                + ", ".join(weak) + ". Their terms could be left out, fixed, or determined by more tests.")
    statistics = {
        "n_obs": n_obs, "n_samples": design.n_samples, "n_free": q, "n_fixed": len(pmap.fixed), "n_linked": len(pmap.links),
        "aic": float(2 * q_eff - 2 * loglik), "bic": float(q_eff * np.log(n_obs) - 2 * loglik), "effective_parameters": q_eff,
        "sigma": sigma, "weights": {d: float(w) for d, w in weights.items()},
    }
    settings = {
        "estimator": _jsonable(estimator.settings()),
        "chosen": _jsonable({k: v for k, v in vars(estimator).items() if k.endswith("_") and k not in ("coef_", "cov_")}),
        "weighting": "per-DOF 1/sigma^2 (feasible GLS)",
        "shipid_version": __version__,
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }
    return FitResult(
        model=model, particulars=part, coefficients=coefficients, covariance=cov, metrics=metrics,
        statistics=statistics, diagnostics=diag, envelope=envelope_of(campaign, model), settings=settings,
        campaign={"source": campaign.source, "content_hash": campaign.content_hash, "name": part.name,
                  "runs": len(campaign.runs), "acceleration_source": _count(campaign.acceleration_source)},
    )


def _count(mapping: dict) -> dict:
    out = {}
    for value in mapping.values():
        out[value] = out.get(value, 0) + 1
    return out


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return str(obj)


def envelope_of(campaign, model) -> dict:
    """Ranges of the fitting data (U in m/s, v' and r' prime, p rad/s, phi and delta rad)."""
    U = np.sqrt(campaign.column("u") ** 2 + campaign.column("v") ** 2)
    Us = np.where(U > 0, U, np.nan)
    L = campaign.particulars.L
    ranges = {
        "U": U, "v_prime": campaign.column("v") / Us, "r_prime": campaign.column("r") * L / Us,
        "p": campaign.column("p"), "phi": campaign.column("phi"), "delta": campaign.column("delta"),
    }
    out = {name: [float(np.nanmin(x)), float(np.nanmax(x))] for name, x in ranges.items()}
    out["valid_at_low_speed"] = bool(model.valid_at_low_speed)
    out["test_types"] = sorted(campaign.runs["test_type"].unique().tolist())
    return out

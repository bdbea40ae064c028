"""Fitting a model to a campaign: design, weighting, estimator, result."""
from __future__ import annotations

import datetime as _dt

import numpy as np
from scipy import stats

from shipid.identify.added_mass import check_fixed_values, physical_replacements, undetermined_added_masses
from shipid.identify.autolinks import slipstream_autolinks
from shipid.identify.diagnostics import advice_for, advice_for_all, diagnose, undetermined
from shipid.identify.excitation import assess_excitation
from shipid.identify.estimators import OLS, default_estimator
from shipid.identify.metrics import dof_metrics
from shipid.errors import FitError
from shipid.identify.problem import LinearProblem, ParameterMap
from shipid.identify.result import Coefficient, FitResult

__all__ = ["fit_model", "envelope_of", "build_design"]


def build_design(model, campaign, excitation=None):
    """The regressor blocks of ``model`` for ``campaign``, built from its kinematics with every signal a run
    does not excite set to exactly 0 there (:mod:`shipid.identify.excitation`): round-off and noise of a
    constant signal never become a regressor."""
    excitation = assess_excitation(campaign) if excitation is None else excitation
    forces = {dof: campaign.column(dof) for dof in model.dofs}
    return model.design(excitation.kinematics, campaign.particulars, forces, runs=campaign.samples["run"].to_numpy())


def fit_model(campaign, model, estimator=None, *, fixed=None, links=None, reweight: bool = True, design=None,
              auto_links: bool = True) -> FitResult:
    """Fit ``model`` to ``campaign`` with ``estimator`` (default :class:`~shipid.identify.estimators.AutoLS`:
    least squares with the physical signs imposed where they cost nothing in-sample).

    The DOFs are fitted together (the added-mass coefficients are shared).  Each DOF is weighted by
    the inverse of its residual variance (feasible generalised least squares: a first OLS pass with
    each DOF normalised by its mean square, then the estimator with weights 1/σ²_dof), so forces and
    moments of very different magnitudes count in proportion to how well they can be fitted.

    fixed : name -> value, held at that value (added masses from elsewhere, the low-speed drag ...);
    links : name -> (target, factor): θ_name = factor · θ_target.
    auto_links : link the rudder's thrust terms to its u² terms by momentum theory when the campaign does
        not separate them (its rudder samples all at one propeller loading; see :mod:`shipid.identify.autolinks`),
        with a warning; pairs the user fixed or linked are left alone.  False fits them freely.

    Identifiability is handled, never hidden: signals a run does not excite are zeroed before the design
    is built (:mod:`shipid.identify.excitation`); a term nothing excites is held at 0 with status
    "unidentified"; an added mass the campaign does not determine (not excited, collinear with other terms,
    or not resolved to ±50 % of its expected size; :mod:`shipid.identify.added_mass`) comes from its
    empirical estimate (:mod:`shipid.models.empirical`), status "estimated"; a fitted added mass that
    would make M_RB + M_A unphysical is replaced by its estimate with a warning.  A user's ``fixed``
    value always wins, and one far from the campaign's or the empirical estimate is warned about.
    """
    estimator = default_estimator() if estimator is None else estimator
    part = campaign.particulars
    user_fixed = dict(fixed or {})
    excitation = assess_excitation(campaign)
    design = build_design(model, campaign, excitation) if design is None else design
    set_by_default = model.default_fixed(part, excitation.kinematics)
    estimates = model.added_mass_estimates(part)
    all_fixed = dict(set_by_default)
    zero_columns = _unexcited(design)
    unexcited = [n for n in zero_columns if n not in all_fixed and n not in user_fixed]
    if len(unexcited) == len([n for n in model.names if n not in all_fixed and n not in user_fixed]):
        raise FitError("nothing in this campaign excites any term of the model (no motion?)")
    # an added mass is never 0 for a real hull: what the campaign cannot see comes from its estimate
    estimated = {n: estimates[n] for n in [*set_by_default, *unexcited] if n in estimates and n not in user_fixed}
    why = {n: "not excited by the campaign" if n in unexcited else "no surge acceleration in the campaign" for n in estimated}
    unexcited = [n for n in unexcited if n not in estimated]
    all_fixed.update({n: 0.0 for n in unexcited})
    all_fixed.update({n: value for n, (value, _) in estimated.items()})
    all_fixed.update(user_fixed)
    user_named = set(fixed or {}) | set(links or {}) | {target for target, _ in (links or {}).values()}
    slipstream = slipstream_autolinks(model, part, design, held=all_fixed, user=user_named, enabled=auto_links)
    links = {**slipstream.links, **(links or {})} or None
    pmap = ParameterMap.build(model.names, all_fixed, links)
    weights = {dof: 1.0 / max(float(np.mean(design.target[dof] ** 2)), 1e-300) for dof in model.dofs}
    problem = LinearProblem(design, pmap, weights)
    strata = {run_id: (row["test_type"], round(float(row["U"]), 3)) for run_id, row in campaign.runs.iterrows()}
    first = OLS(refine=1).fit(problem)
    residuals = problem.residuals(problem.theta(first.coef_))
    if reweight:
        # floor: an exact fit (noise-free data) must not give infinite weights
        weights = {dof: 1.0 / max(float(np.mean(r**2)), 1e-20 / weights[dof]) for dof, r in residuals.items()}
    # the weighted residual variance the standard errors of the judgement below are scaled by
    sigma2 = sum(weights[d] * float(r @ r) for d, r in residuals.items()) / max(problem.n_obs - problem.q, 1)
    # every re-solve below starts from this problem (its per-DOF Gram matrices reused), which carries what
    # an estimator may need besides the normal equations: the model (signs, options), campaign, run strata
    base = problem.with_weights(weights).with_context(model=model, campaign=campaign, strata=strata)

    # added masses the campaign does not determine (collinear, or below the noise): their estimates
    for name, se, size in undetermined_added_masses(base, model, all_fixed, links, estimates, user_named, sigma2):
        all_fixed[name] = estimates[name][0]
        estimated[name] = estimates[name]
        why[name] = ("collinear with other terms (not determined at all)" if not np.isfinite(se)
                     else f"determined only to ±{se:.3g} against an expected size {size:.3g}")
    campaign_values = _campaign_values(base, all_fixed, links, user_fixed, zero_columns) if user_fixed else {}
    fix_warnings = check_fixed_values(model, part, user_fixed, campaign_values, warn=True)

    def solve(fixed_now):
        # the problem solved: this one, or for a nonlinear model parameter that of the model at its estimate
        pr = estimator.fit(base.with_parameters(fixed_now, links)).solved_problem
        return pr.pmap, pr, pr.theta(estimator.coef_)

    pmap, problem, theta = solve(all_fixed)
    held_at_zero, replaced = [], []

    def settle(pmap, problem, theta, dissipative=True):
        for _ in range(len(model.dissipative_terms) + len(estimates) + 1):
            # active set: a dissipative term with the wrong sign is held at 0 and the rest refitted
            wrong = [n for n in model.dissipative_terms if dissipative and n in pmap.free
                     and theta[model.names.index(n)] > 0 and n not in user_fixed]
            # a fitted added mass that makes the mass matrix unphysical is replaced by its estimate
            bad = [] if wrong else physical_replacements(problem.model, theta, part, estimates,
                                                         [n for n in estimates if n in pmap.free])
            if not wrong and not bad:
                break
            held_at_zero.extend((n, float(theta[model.names.index(n)])) for n in wrong)
            replaced.extend((n, float(theta[model.names.index(n)])) for n in bad)
            all_fixed.update({n: 0.0 for n in wrong})
            for n in bad:
                all_fixed[n] = estimates[n][0]
                estimated[n] = estimates[n]
                why[n] = "the fitted value made the added mass unphysical"
            pmap, problem, theta = solve(all_fixed)
        return pmap, problem, theta

    pmap, problem, theta = settle(pmap, problem, theta)
    matched = model.matched_fixed(dict(zip(model.names, theta)), part) if hasattr(model, "matched_fixed") else {}
    matched = {n: v for n, v in matched.items() if n not in user_fixed}
    if matched:
        # coefficients set from the fitted ones (the low-speed drag): fix them and solve once more
        all_fixed.update(matched)
        pmap, problem, theta = solve(all_fixed)
        pmap, problem, theta = settle(pmap, problem, theta, dissipative=False)
    cov = problem.covariance_theta(estimator.cov_)
    result = _result(campaign, problem.model, problem.design, problem, estimator, theta, cov, weights,
                     estimated=estimated, unexcited=unexcited)
    said = estimator.report()  # the estimator's warnings and notes, and provenance beyond its settings
    for kind in ("warnings", "notes"):
        result.diagnostics.setdefault(kind, []).extend(said.get(kind, []))
    result.settings.update(said.get("settings", {}))
    if hasattr(estimator, "alpha_") and estimator.cv_scores_ and estimator.alpha_ in (min(estimator.alphas), max(estimator.alphas)):
        result.diagnostics["warnings"].append(f"the ridge penalty chosen ({estimator.alpha_:.3g}) is at the edge of the "
                                              "searched range: widen `alphas`.")
    if hasattr(estimator, "alpha_"):
        result.diagnostics.setdefault("notes", []).append(
            f"ridge penalty {estimator.alpha_:.3g} (relative, by cross-validation over runs): the intervals are those of the "
            "shrunken estimate and leave out its bias.")
    first_warnings = list(fix_warnings)
    if replaced:
        first_warnings.append("the fitted added mass was not physical (M_RB + M_A must be positive definite, the diagonal "
                              "added masses positive): replaced by empirical estimates: " + ", ".join(
                                  f"{n} came out {v:+.4g} -> {estimates[n][0]:.4g} {result.coefficients[n].unit}"
                                  for n, v in replaced) + ".")
    shown = [n for n in estimated if n not in dict(replaced)]
    if shown:
        first_warnings.append(
            "added mass the campaign cannot identify comes from empirical estimates (status 'estimated'): " + "; ".join(
                f"{n} = {estimated[n][0]:.4g} {result.coefficients[n].unit} ({why[n]}; {estimated[n][1]})" for n in shown)
            + ". Tests that would identify them: " + advice_for_all([model.term(n) for n in shown])
            + ". --fix overrides an estimate.")
    if unexcited:
        first_warnings.append("nothing in this campaign excites " + ", ".join(unexcited) + ": they are held at 0, status "
                              "'unidentified'. Tests that would identify them: "
                              + advice_for_all([model.term(n) for n in unexcited]) + ".")
    if held_at_zero:
        first_warnings.append("anti-damping held at 0 so that the model dissipates energy at low speed: "
                              + ", ".join(f"{n} came out {v:+.3g}" for n, v in held_at_zero) + " (the campaign does not "
                              "determine it; " + advice_for_all([model.term(n) for n, _ in held_at_zero])
                              + " would).")
    thrust_factor = _thrust_factor_warning(result, campaign.particulars)
    if thrust_factor:
        first_warnings.append(thrust_factor)
    if slipstream.links:
        first_warnings.insert(0, slipstream.warning())
        result.settings["auto_links"] = slipstream.settings()
    result.diagnostics["warnings"][:0] = first_warnings
    result.diagnostics["excitation"] = excitation.to_dict()
    result.diagnostics["identifiability"] = result.identifiability()
    result.diagnostics["identify_with"] = {n: c.advice for n, c in result.coefficients.items()
                                           if c.advice and c.status in ("estimated", "unidentified")}
    notes = result.diagnostics.setdefault("notes", [])
    notes += list(getattr(model, "notes", ())) + excitation.notes() + slipstream.notes()  # propulsion choices
    set_by_model = [n for n in set_by_default if n not in user_fixed and n not in estimated]
    if set_by_model:
        notes.append("set, not fitted: " + ", ".join(
            f"{n} = {result.coefficients[n].value:.4g} {result.coefficients[n].unit}" for n in set_by_model)
            + (_low_speed_note(model) if "Xlin" in set_by_model else ""))
    return _with_propeller(result, campaign)


def _thrust_factor_warning(result, particulars) -> str | None:
    """XT is the thrust's share of the surge force, 1 − t.  A fitted value far from the particulars' thrust
    deduction (or outside 0.5–1.05 without one) says that the campaign confounds the thrust with the hull's
    u² resistance: the fit is good, the split is not physical."""
    c = result.coefficients.get("XT")
    if c is None or c.status != "fitted":
        return None
    se = float(c.stderr or 0.0)
    t = (particulars.hull or {}).get("thrust_deduction")
    expected = None
    if isinstance(t, (int, float)) and not isinstance(t, bool) and 0.0 <= t < 1.0:
        expected = 1.0 - float(t)
        if abs(c.value - expected) <= max(0.1, 2.0 * se):
            return None
        against = f"against 1 − t = {expected:.3g} from the particulars (thrust_deduction = {t:g})"
    elif 0.5 <= c.value <= 1.05:
        return None
    else:
        against = "outside 0.5–1.05, where 1 − t of a ship lies"
    fix = (f"--fix {result.model.kind}.XT={expected:.3g} holds it at the particulars' value, or runs at two or more "
           "propeller rates per speed would separate the two" if expected is not None else
           "runs at two or more propeller rates per speed would separate the two")
    return (f"XT, the thrust's share of the surge force (1 − t), came out {c.value:.3g} ± {se:.2g}, {against}: with the "
            "propeller at one rate per speed the thrust follows u², and the campaign can hardly tell it from the "
            f"hull's own u² resistance (the fit is good, the split between the two is not physical); {fix}.")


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


def _campaign_values(base, all_fixed, links, user_fixed, zero_columns) -> dict:
    """What the campaign alone says of the coefficients the user fixed: name -> value, for those it
    determines (|t| > 2) when they are freed (for the plausibility check of the fixed values)."""
    freed = {n: v for n, v in all_fixed.items() if n not in user_fixed or n in zero_columns}
    try:
        problem = base.with_parameters(freed, links)
        # the fit's weights carry the user's values (a wrong one inflates its DOF's residuals): weigh again
        residuals = problem.residuals(problem.theta(OLS(refine=1).fit(problem).coef_))
        problem = problem.with_weights({d: 1.0 / max(float(np.mean(r**2)), 1e-30 * base.weights[d] ** -1)
                                        for d, r in residuals.items()})
        ols = OLS(refine=1).fit(problem)
    except FitError:
        return {}
    theta = problem.theta(ols.coef_)
    cov = problem.covariance_theta(ols.cov_)
    out = {}
    for name in user_fixed:
        if name in problem.pmap.free:
            i = problem.pmap.names.index(name)
            se = float(np.sqrt(cov[i, i])) if np.isfinite(cov[i, i]) and cov[i, i] >= 0 else np.inf
            if np.isfinite(se) and abs(theta[i]) > 2 * se:
                out[name] = float(theta[i])
    return out


def _result(campaign, model, design, problem, estimator, theta, cov, weights, estimated=None, unexcited=()) -> FitResult:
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
    estimated = estimated or {}
    for i, (name, term) in enumerate(zip(model.names, model.terms)):
        if name in estimated:
            coefficients[name] = Coefficient(name, float(theta[i]), units[name], "estimated", group=term.group,
                                             source=estimated[name][1], advice=advice_for(term))
        elif name in unexcited:
            coefficients[name] = Coefficient(name, float(theta[i]), units[name], "unidentified", group=term.group,
                                             advice=advice_for(term))
        elif name in pmap.fixed:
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
                                             group=term.group, vif=diag["vif"].get(name),
                                             advice=None if finite else advice_for(term))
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

"""Estimators, links, fixed coefficients, diagnostics, the nonlinear decay constant, harmonic analysis."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.errors import FitError, ModelSpecError
from shipid.identify import ConstrainedLS, NonlinearLS, OLS, Ridge, fit_model
from shipid.identify.harmonic import harmonic_derivatives

from helpers import make_synthetic


def test_ridge_chooses_penalty_by_cross_validation_over_runs():
    campaign, model, truth = make_synthetic("abkowitz", noise=0.05, seed=11)
    ridge = Ridge(folds=4)
    result = fit_model(campaign, model, ridge)
    assert ridge.alpha_ in ridge.alphas
    scores = ridge.cv_scores_
    assert scores[ridge.alpha_] == min(scores.values())
    # the heaviest penalty is worse than the chosen one: the CV curve is not flat
    assert scores[max(scores)] > scores[ridge.alpha_]
    assert result.settings["chosen"]["alpha_"] == ridge.alpha_


def test_ridge_note_is_kept_beside_the_set_coefficients_note(lagrangian_clean):
    campaign, model, _ = lagrangian_clean          # its low-speed drag is set, not fitted
    notes = fit_model(campaign, model, Ridge(folds=3)).diagnostics["notes"]
    assert any(n.startswith("ridge penalty") for n in notes), notes
    assert any(n.startswith("set, not fitted: ") and "Xlin" in n for n in notes), notes


def test_fixed_and_linked_coefficients(lagrangian_clean):
    campaign, model, truth = lagrangian_clean
    fixed = {"Yvdot": truth["Yvdot"]}
    links = {"Kauv": ("Yauv", truth["Kauv"] / truth["Yauv"])}
    result = fit_model(campaign, model, OLS(), fixed=fixed, links=links)
    assert result.coefficients["Yvdot"].status == "fixed" and result.coefficients["Yvdot"].value == truth["Yvdot"]
    assert result.coefficients["Kauv"].status == "linked"
    assert result.coefficients["Kauv"].value == pytest.approx(truth["Kauv"], rel=1e-6)
    assert result.coefficients["Nrdot"].value == pytest.approx(truth["Nrdot"], rel=1e-6)
    with pytest.raises(ModelSpecError):
        fit_model(campaign, model, OLS(), fixed={"Ynothing": 1.0})


def test_constrained_enforces_physical_signs():
    campaign, model, truth = make_synthetic("lagrangian", noise=0.0, seed=2)
    # a bound that contradicts physics (anti-damping roll) is refused, not silently dropped
    with pytest.raises(FitError, match="contradictory bounds on Kp"):
        fit_model(campaign, model, ConstrainedLS(bounds={"Kp": (1.0, None)}))
    signs = {t.name: t.sign for t in model.terms}
    bad_truth = dict(truth)
    constrained = fit_model(campaign, model, ConstrainedLS(bounds={"Yauv": (abs(truth["Yauv"]) * 2, None)}))
    assert constrained.coefficients["Yauv"].value >= abs(truth["Yauv"]) * 2 * (1 - 1e-9)
    for name, c in constrained.coefficients.items():
        if c.status == "fitted" and signs[name] < 0:
            assert c.value <= 1e-9 * abs(bad_truth[name] or 1.0)


def test_diagnostics_flag_single_speed_collinearity():
    from shipid.synthetic import example_particulars, pmm_samples, standard_test_matrix, synthesize_campaign
    from shipid.models import make_model

    from helpers import plausible_coefficients

    part = example_particulars()
    # the terms as printed: at one speed |u|r, u²r and Norrbin's |v|r are exactly collinear (the default's
    # strip cross-flow drag is not, so it leaves nothing exactly undetermined here)
    model = make_model("lagrangian", cubic="plain", crossflow="norrbin")
    runs = standard_test_matrix(part.U0, speeds=(1.0,), L=part.L)
    samples = pmm_samples(runs, rate=10)
    truth = plausible_coefficients(model, part, samples, magnitude=100.0)
    campaign = synthesize_campaign(model, truth, part, runs, samples, noise=0.01)
    result = fit_model(campaign, model)
    text = " ".join(result.diagnostics["warnings"])
    assert "cannot be determined" in text and "three or more carriage speeds" in text
    assert result.coefficients["Yauv"].vif > 1000
    # at one speed |u|v and u²v cannot be told apart: the error bars must say so, not pretend
    z_finite = []
    for name, c in result.coefficients.items():
        if c.status == "unidentified":
            assert not np.isfinite(c.stderr) and c.ci95 is None
        elif c.status == "fitted":
            z_finite.append((c.value - truth[name]) / c.stderr)
    assert any(c.status == "unidentified" for c in result.coefficients.values())
    assert np.max(np.abs(z_finite)) < 6.0


def test_nonlinear_recovers_the_decay_constant():
    # slow runs (0.1 and 0.3 U0) are what make the low-speed drag and its decay identifiable
    campaign, model, truth = make_synthetic("lagrangian", roll=False, rudder=False, seed=5, low_speed="fit", decay=0.8,
                                            speeds=(0.1, 0.3, 0.6, 1.0, 1.2))
    estimator = NonlinearLS(bounds=(0.1, 5.0))
    result = fit_model(campaign, model.__class__(dofs=model.dofs, rudder=False, low_speed="fit", decay=2.0), estimator)
    assert estimator.value_ == pytest.approx(0.8, rel=1e-3)
    assert result.settings["nonlinear"]["decay"]["value"] == estimator.value_
    # the result holds the model at the estimate (the problem the estimator solved), not the one given
    assert result.model.options["decay"] == estimator.value_
    assert estimator.solved_problem.model is result.model
    assert any(n.startswith("decay = ") for n in result.diagnostics["notes"])


def test_nonlinear_needs_the_model_and_campaign_on_the_problem(lagrangian_clean):
    from shipid.identify.problem import LinearProblem, ParameterMap, design_of

    campaign, model, _ = lagrangian_clean
    design = design_of(model, campaign)
    energy = np.zeros(len(model.names))
    for A, index in design.blocks.values():
        energy[index] += np.sum(A**2, axis=0)
    unexcited = {n: 0.0 for n, e in zip(model.names, energy) if e == 0}
    bare = LinearProblem(design, ParameterMap.build(model.names, unexcited), {d: 1.0 for d in model.dofs})
    with pytest.raises(FitError, match="carries its model and campaign"):
        NonlinearLS().fit(bare)


def test_a_user_strategy_gets_what_it_needs_from_the_problem(lagrangian_clean):
    """The estimator protocol: any object with fit(problem) works through fit_model, and the problem
    carries the model (its signs), the campaign and the run strata publicly."""
    from shipid.identify import Estimator

    campaign, model, _ = lagrangian_clean

    class Recording(Estimator):
        name = "recording"

        def fit(self, problem):
            self._seen = problem
            inner = OLS().fit(problem)
            self.coef_, self.cov_, self._problem = inner.coef_, inner.cov_, problem
            return self

    estimator = Recording()
    result = fit_model(campaign, model, estimator)
    problem = estimator._seen
    assert problem.model is model and problem.campaign is campaign
    assert problem.signs == {t.name: t.sign for t in model.terms if t.sign} and problem.signs
    assert set(problem.strata) == set(campaign.runs.index)
    assert problem.strata[campaign.runs.index[0]] == (campaign.runs["test_type"].iloc[0], round(float(campaign.runs["U"].iloc[0]), 3))
    assert np.array_equal(result.values, fit_model(campaign, model, OLS()).values)
    assert result.settings["estimator"] == {"estimator": "recording"}


def test_make_estimator_names_and_options():
    from shipid.errors import InputError
    from shipid.identify import AutoLS, ESTIMATOR_NAMES, make_estimator

    assert ESTIMATOR_NAMES[0] == "auto"
    for name in ESTIMATOR_NAMES:
        assert make_estimator(name).name == name
    assert make_estimator("constrained", solver=None).solver is None  # an option not given is left at its default
    assert make_estimator("auto", solver="SCS").solver == "SCS"
    assert isinstance(make_estimator("auto", tolerance=0.01), AutoLS)
    with pytest.raises(InputError, match="takes no option 'solver'") as info:
        make_estimator("ols", solver="SCS")
    assert "auto, constrained" in str(info.value)
    with pytest.raises(InputError, match="unknown estimator 'lasso'"):
        make_estimator("lasso")


def test_harmonic_analysis_recovers_linear_derivatives():
    """A model linear in the motion: the classic in-phase / quadrature analysis of pure sway and pure
    yaw gives exactly the linear derivatives of the model (its Jacobian about straight running)."""
    from shipid.synthetic import example_particulars, pmm_samples, standard_test_matrix, synthesize_campaign
    from shipid.models import make_model

    part = example_particulars(roll=False)
    model = make_model("lagrangian", ("X", "Y", "N"))
    truth = {n: 0.0 for n in model.names}
    truth.update(Xudot=-20.0, Yvdot=-300.0, Yrdot=-40.0, Nrdot=-250.0, Yauv=-450.0, Yaur=90.0, Nauv=-400.0, Naur=-350.0)
    runs = standard_test_matrix(part.U0, roll=False, L=part.L)
    campaign = synthesize_campaign(model, truth, part, runs, pmm_samples(runs, rate=20))
    table = harmonic_derivatives(campaign)
    assert set(table.test_type) == {"pure_sway", "pure_yaw"}
    vessel = fit_model(campaign, model, fixed={"Xudot": -20.0, "Xlin": 0.0, "Ylin": 0.0, "Nlin": 0.0}).to_vessel()
    for _, row in table.iterrows():
        lin = vessel.linear_derivatives(U=row["U"])
        names = ("Yv", "Yvdot", "Nv", "Nvdot") if row["test_type"] == "pure_sway" else ("Yr", "Yrdot", "Nr", "Nrdot")
        for name in names:
            assert row[name] == pytest.approx(lin[name], rel=1e-6, abs=1e-9), name
    # and the values are the model's: e.g. Yv = Yauv U / (½ρUL²)
    sway = table[table.test_type == "pure_sway"].iloc[0]
    assert sway["Yv"] == pytest.approx(truth["Yauv"] / (0.5 * part.rho * part.L**2), rel=1e-6)
    assert sway["Yvdot"] == pytest.approx(truth["Yvdot"] / (0.5 * part.rho * part.L**3), rel=1e-6)

"""The default estimator (AutoLS): the physical signs imposed where they cost nothing in-sample,
released (with a warning) where the data hold to the wrong sign."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.identify import AutoLS, ConstrainedLS, OLS, fit_model
from shipid.identify.estimators import default_estimator
from shipid.models import make_model, model_for_campaign
from shipid.synthetic import example_particulars, pmm_samples, standard_test_matrix, synthesize_campaign

from helpers import plausible_coefficients

DOFS = ("X", "Y", "N")


def _abkowitz_campaign(changes: dict, seed=3, noise=0.02):
    part = example_particulars(roll=False)
    model = make_model("abkowitz", DOFS, rudder=False)
    runs = standard_test_matrix(part.U0, roll=False, rudder=False, L=part.L, speeds=(0.8, 1.0, 1.2))
    samples = pmm_samples(runs, rate=10.0)
    truth = plausible_coefficients(model, part, samples, seed=seed)
    truth.update(changes)
    return synthesize_campaign(model, truth, part, runs, samples, noise=noise, seed=seed + 1), model, truth


@pytest.fixture(scope="module")
def contradicted():
    """A campaign whose truth gives a damping term (Yv) the wrong sign by a wide margin and a yaw term
    (Nr) the wrong sign by 4 standard errors: the first must be released, the second imposed."""
    model = make_model("abkowitz", DOFS, rudder=False)
    assert model.term("Yv").sign < 0 and model.term("Nr").sign < 0
    clean, _, truth = _abkowitz_campaign({})
    se = fit_model(clean, model, OLS()).coefficients["Nr"].stderr
    campaign, model, truth = _abkowitz_campaign({"Yv": 2 * abs(truth["Yv"]), "Nr": 4 * se})
    ols = fit_model(campaign, model, OLS())
    auto = AutoLS()
    return campaign, model, truth, ols, fit_model(campaign, model, auto), auto


def test_auto_is_ols_when_ols_has_the_physical_signs(lagrangian_clean):
    campaign, model, truth = lagrangian_clean
    ols = fit_model(campaign, model, OLS())
    auto_estimator = AutoLS()
    auto = fit_model(campaign, model, auto_estimator)
    assert auto_estimator.choice_ == "ols" and auto_estimator.active_ == [] and auto_estimator.violations_ == {}
    assert np.array_equal(auto.values, ols.values)
    assert auto.settings["estimator"] == {"estimator": "auto", "tolerance": 0.005, "solver": None}


def test_auto_imposes_the_cheap_sign_and_releases_the_contradicted_one(contradicted):
    campaign, model, truth, ols, auto, estimator = contradicted
    assert ols.coefficients["Nr"].value > 0 and ols.coefficients["Yv"].value > 0  # OLS violates both
    assert estimator.choice_ == "constrained"
    assert "Nr" in estimator.active_ and auto.coefficients["Nr"].status == "at bound"
    assert auto.coefficients["Nr"].value == 0.0
    assert "Yv" in estimator.released_ and estimator.released_["Yv"] > estimator.tolerance
    assert auto.coefficients["Yv"].status == "fitted" and auto.coefficients["Yv"].value > 0
    assert max(estimator.cost_.values()) <= estimator.tolerance
    warning = " ".join(auto.diagnostics["warnings"])
    assert "wrong physical sign" in warning and "Yv = +" in warning
    assert any("Nr held at 0" in n for n in auto.diagnostics["notes"])
    assert auto.settings["chosen"]["active_"] == estimator.active_


def test_auto_keeps_the_in_sample_fit(contradicted):
    campaign, model, truth, ols, auto, estimator = contradicted
    for dof in DOFS:
        # a residual up by at most `tolerance` moves R² by at most tolerance·(1 − R²)
        r2_ols, r2_auto = ols.metrics[dof]["r2"], auto.metrics[dof]["r2"]
        assert r2_auto >= r2_ols - 1.0001 * estimator.tolerance * (1 - r2_ols), dof
    # imposing every sign (the constrained estimator) costs the fit what the release saved
    forced = fit_model(campaign, model, ConstrainedLS())
    assert forced.metrics["Y"]["r2"] < ols.metrics["Y"]["r2"] - 10 * estimator.tolerance * (1 - ols.metrics["Y"]["r2"])


def test_zero_tolerance_imposes_nothing_that_costs(contradicted):
    campaign, model, truth, ols, auto, _ = contradicted
    strict = AutoLS(tolerance=0.0)
    result = fit_model(campaign, model, strict)
    assert {"Yv", "Nr"} <= set(strict.released_)
    assert result.coefficients["Nr"].value == pytest.approx(ols.coefficients["Nr"].value, rel=1e-9)


def test_default_estimator_is_auto(lagrangian_clean):
    campaign, model, _ = lagrangian_clean
    assert isinstance(default_estimator(), AutoLS)
    assert fit_model(campaign, model).settings["estimator"]["estimator"] == "auto"


def test_auto_on_the_bundled_mariner_campaign(mariner_campaign):
    """The measurement of issue 8 as a check: on the Mariner campaign the default estimator fits as
    well in-sample as OLS (each DOF's residual within the tolerance) and every sign it reports imposed holds."""
    model = model_for_campaign("lagrangian", mariner_campaign)
    ols = fit_model(mariner_campaign, model, OLS())
    estimator = AutoLS()
    auto = fit_model(mariner_campaign, model, estimator)
    for dof in model.dofs:
        r2_ols = ols.metrics[dof]["r2"]
        assert auto.metrics[dof]["r2"] >= r2_ols - 1.0001 * estimator.tolerance * (1 - r2_ols), dof
    signs = {t.name: t.sign for t in model.terms}
    for name in estimator.active_:
        assert auto.coefficients[name].value * signs[name] >= 0 and auto.coefficients[name].status == "at bound"
    for name, c in auto.coefficients.items():
        if signs[name] and c.status == "fitted" and c.value * signs[name] < 0:
            assert name in estimator.released_, name  # a wrong sign left standing is one the data hold to, and said

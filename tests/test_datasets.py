"""Golden tests on the bundled campaigns (datasets/)."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.identify.validate import compare_models
from shipid.models import model_for_campaign


def test_lagrangian_predicts_held_out_container_runs(container_campaign):
    """The issue's bar: R² ≥ 0.98 per DOF on held-out runs of the Son & Nomoto campaign."""
    models = {"lagrangian": model_for_campaign("lagrangian", container_campaign)}
    comparison = compare_models(container_campaign, models, folds=5)
    for dof, m in comparison.heldout_metrics["lagrangian"].items():
        assert m["r2"] >= 0.98, (dof, m)


def test_mariner_both_models(mariner_campaign):
    models = {kind: model_for_campaign(kind, mariner_campaign) for kind in ("lagrangian", "abkowitz")}
    assert mariner_campaign.dofs == ("X", "Y", "N")
    comparison = compare_models(mariner_campaign, models, folds=5)
    for kind in models:
        for dof in ("Y", "N"):
            assert comparison.heldout_metrics[kind][dof]["r2"] >= 0.98, (kind, dof)


def test_abkowitz_recovers_published_mariner_derivatives(mariner_campaign):
    """The Mariner campaign was generated from the published Abkowitz set: the linear derivatives
    come back within a few percent (noise and derived accelerations explain the rest)."""
    from shipid.identify import fit_model

    model = model_for_campaign("abkowitz", mariner_campaign, asymmetry=True)
    result = fit_model(mariner_campaign, model)
    # MSS's Mariner equations carry the rigid-body centripetal force inside Y and N (no −m u r term on
    # the left), so the published Yr, Nr are Yr_H − m', Nr_H − m' xG'; the campaign holds the
    # hydrodynamic force τ_H alone
    m, xg = 798e-5, -0.023
    published = {"Yv": -1160e-5, "Yr": -499e-5 + m, "Nv": -264e-5, "Nr": -166e-5 + m * xg, "Yd": 278e-5, "Nd": -139e-5}
    for name, value in published.items():
        fitted = result.coefficients[name].value
        assert abs(fitted - value) <= 0.05 * abs(value), (name, fitted, value)
    assert np.isfinite(result.diagnostics["condition_number"])


def test_lagrangian_recovers_published_added_masses(container_campaign):
    """The linked added-mass coefficients (acceleration and Coriolis regressors fitted as one set)
    come back as Son & Nomoto's published added masses, in the prime system."""
    from shipid.identify import fit_model

    model = model_for_campaign("lagrangian", container_campaign)
    table = fit_model(container_campaign, model).coefficient_table().set_index("name")
    my, ly, alphay, Jx, Jz = 0.007049, 0.0313, 0.05, 0.0000034, 0.000419
    published = {"Yvdot": -my, "Yrdot": -my * alphay, "Ypdot": my * ly, "Kpdot": -Jx, "Nrdot": -Jz}
    for name, value in published.items():
        assert table.loc[name, "prime_at_U0"] == pytest.approx(value, rel=0.03), name

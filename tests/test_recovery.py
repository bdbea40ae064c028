"""Recovery: campaigns generated from known coefficients of each model's own structure are fitted back."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.identify import OLS, ConstrainedLS, Ridge, fit_model

from helpers import make_synthetic


def _max_relative_error(result, truth):
    errors = {n: abs(c.value - truth[n]) / abs(truth[n]) for n, c in result.coefficients.items()
              if c.status == "fitted" and truth[n] != 0}
    worst = max(errors, key=errors.get)
    return errors[worst], worst


@pytest.mark.parametrize("fixture", ["lagrangian_clean", "abkowitz_clean"])
def test_noise_free_recovery_is_exact(fixture, request):
    campaign, model, truth = request.getfixturevalue(fixture)
    result = fit_model(campaign, model, OLS())
    error, worst = _max_relative_error(result, truth)
    assert error < 1e-6, f"{worst} recovered to {error:.2e} relative"
    forces = result.predict(campaign)
    for dof in model.dofs:
        measured = campaign.column(dof)
        assert np.max(np.abs(forces[dof] - measured)) <= 1e-6 * np.max(np.abs(measured))


@pytest.mark.parametrize("kind", ["lagrangian", "abkowitz"])
def test_noise_free_recovery_three_dof(kind):
    campaign, model, truth = make_synthetic(kind, roll=False, seed=4)
    result = fit_model(campaign, model, OLS())
    error, worst = _max_relative_error(result, truth)
    assert error < 1e-6, f"{worst} recovered to {error:.2e} relative"


@pytest.mark.parametrize("kind", ["lagrangian", "abkowitz"])
def test_noisy_recovery_within_intervals(kind):
    campaign, model, truth = make_synthetic(kind, noise=0.02, seed=7)
    result = fit_model(campaign, model, OLS())
    z = np.array([(c.value - truth[n]) / c.stderr for n, c in result.coefficients.items() if c.status == "fitted"])
    covered = np.mean(np.abs(z) <= 1.96)
    # white noise: the 95 % intervals cover the truth about 95 % of the time; never wildly outside
    assert covered >= 0.85, f"only {covered:.0%} of intervals contain the truth"
    assert np.max(np.abs(z)) < 5.0
    # the fitted forces are close to the noise-free forces: the residual is the noise
    clean = model.forces(truth, __import__("shipid").models.Kinematics.from_campaign(campaign), campaign.particulars)
    fitted = result.predict(campaign)
    for dof in model.dofs:
        noise_level = 0.02 * np.std(clean[dof])
        assert np.sqrt(np.mean((fitted[dof] - clean[dof]) ** 2)) < 0.3 * noise_level


def test_noisy_recovery_with_derived_accelerations():
    """The campaign without acceleration columns: they are derived (harmonic fit / Savitzky-Golay)
    from the velocities (noise is on the forces), and the linked added masses still come back within their intervals."""
    from helpers import plausible_coefficients
    from shipid.synthetic import example_particulars, pmm_samples, standard_test_matrix, synthesize_campaign
    from shipid.models import make_model

    part = example_particulars()
    model = make_model("lagrangian", low_speed="set")
    runs = standard_test_matrix(part.U0, L=part.L)
    samples = pmm_samples(runs, rate=10.0)
    truth = plausible_coefficients(model, part, samples, seed=9, magnitude=100.0)
    campaign = synthesize_campaign(model, truth, part, runs, samples, noise=0.02, seed=9, keep_accelerations=False)
    # static runs (every velocity constant) get exactly zero accelerations, recorded as "constant"
    sources = set(campaign.acceleration_source.values())
    assert sources <= {"harmonic", "savgol", "constant"} and "harmonic" in sources, sources
    result = fit_model(campaign, model, OLS())
    for name in ("Yvdot", "Yrdot", "Nrdot", "Kpdot", "Ypdot"):
        c = result.coefficients[name]
        if name == "Ypdot" and c.status == "estimated":
            continue  # a random roll-sway coupling may make M_RB + M_A indefinite: then it is replaced by an estimate
        assert c.status == "fitted", (name, c.status)
        assert abs(c.value - truth[name]) <= 4 * c.stderr, (name, c.value, truth[name], c.stderr)


def test_ridge_and_constrained_agree_with_ols_on_clean_data(lagrangian_clean):
    campaign, model, truth = lagrangian_clean
    ols = fit_model(campaign, model, OLS())
    ridge = fit_model(campaign, model, Ridge(folds=3))
    constrained = fit_model(campaign, model, ConstrainedLS())
    for result in (ridge, constrained):
        for dof in model.dofs:
            assert result.metrics[dof]["r2"] > 0.999999
    # the truth satisfies the physical signs, so the constraints are inactive and the optimum is the same
    a, b = ols.values, constrained.values
    assert np.allclose(a, b, rtol=1e-3, atol=1e-6 * np.abs(a).max())


def test_added_masses_are_one_parameter_across_dofs(lagrangian_clean):
    campaign, model, truth = lagrangian_clean
    term = model.term("Yrdot")
    assert term.dofs == ("X", "Y", "K", "N")
    result = fit_model(campaign, model, OLS())
    assert result.coefficients["Yrdot"].value == pytest.approx(truth["Yrdot"], rel=1e-6)
    # one parameter: moving it moves the force of every equation it enters, by Kirchhoff's regressors
    # (Fossen 2011, eq. 6.43: τ_A = −M_A ν̇ − C_A(ν)ν with M_A[Y,r] = M_A[N,v] = −Y_ṙ): the same number
    # in X, Y and N, not one per equation
    from shipid.models import Kinematics

    k = Kinematics.from_campaign(campaign)
    values = dict(zip(model.names, result.values))
    delta = 0.1 * abs(values["Yrdot"])
    before = model.forces(values, k, campaign.particulars)
    after = model.forces({**values, "Yrdot": values["Yrdot"] + delta}, k, campaign.particulars)
    expected = {"X": -k.r**2, "Y": k.rdot, "K": 0.0 * k.u, "N": k.vdot + k.u * k.r}
    for dof in model.dofs:
        change = after[dof] - before[dof]
        assert np.allclose(change, delta * expected[dof], rtol=1e-9, atol=1e-9 * np.abs(delta * expected["N"]).max()), dof

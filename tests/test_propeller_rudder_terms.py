"""The Lagrangian model's propeller and rudder terms (shipid.models.propulsion): the MMG slipstream inflow
and the thrust from the rate n against their published forms, zero force in the zero state, port/starboard
mirror symmetry, recovery of the coefficients from data the model generated, and the defaults and messages
model_for_campaign gives for what a campaign measured."""
from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import plausible_coefficients
from shipid.errors import ModelSpecError
from shipid.identify import fit_model
from shipid.identify.metrics import dof_metrics
from shipid.identify.propeller import kt_model_options, propeller_for_campaign, propeller_from_hull
from shipid.models import PropulsionWarning, make_model, model_for_campaign, model_from_spec
from shipid.models.base import Kinematics, NumpyOps
from shipid.models.propulsion import slipstream_inflow_squared, thrust_from_rate
from shipid.synthetic import example_particulars, pmm_samples, standard_test_matrix, synthesize_campaign

# a model-scale single-screw ship: KVLCC2's MMG propeller and rudder (Yasukawa & Yoshimura 2015) on the
# synthetic container hull of shipid.synthetic
HULL = {"propeller_diameter": 0.15, "wake_fraction": 0.40, "KT": [0.2931, -0.2753, -0.1385], "rudder_height": 0.24,
        "slipstream_kappa": 0.50, "thrust_deduction": 0.22}
RHO = 1000.0


def _particulars(**hull):
    return dataclasses.replace(example_particulars(), hull={**HULL, **hull})


def _constants(part=None):
    part = part or _particulars()
    return make_model("lagrangian", rudder=True, propeller="kt", rudder_inflow="slipstream").constants(part)


def _rate(U, part):
    """A rate near the self-propulsion point of the model: J ≈ 0.5 at U."""
    return (1 - HULL["wake_fraction"]) * U / (0.5 * HULL["propeller_diameter"])


# --- the formulas --------------------------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(u=st.floats(0.05, 3.0), J=st.floats(0.05, 0.68))
def test_slipstream_inflow_is_the_mmg_formula(u, J):
    """u_R²/ε² = u²(1 − w)² (η [1 + κ(√(1 + 8K_T/(πJ²)) − 1)]² + 1 − η), the MMG form with K_T and J,
    equals the form written with the thrust that the model evaluates (finite at u = 0); over the curve's
    positive thrust (K_T = 0 at J = 0.70)."""
    c = _constants()
    D, w = c.diameter, c.wake
    n = u * (1 - w) / (J * D)
    KT = np.polyval(c.kt[::-1], J)
    T = RHO * n**2 * D**4 * KT
    mmg = (u * (1 - w)) ** 2 * (c.eta * (1 + c.kappa * (np.sqrt(1 + 8 * KT / (np.pi * J**2)) - 1)) ** 2 + 1 - c.eta)
    ours = slipstream_inflow_squared(np.array([u]), np.array([T]), c, RHO, NumpyOps)[0]
    assert ours == pytest.approx(mmg, rel=1e-12)
    assert thrust_from_rate(np.array([n]), np.array([u]), c, RHO, NumpyOps)[0] == pytest.approx(T, rel=1e-9)


def test_bollard_pull_and_no_rate():
    c = _constants()
    T = np.array([50.0])
    # at u = 0 the rudder sees only the slipstream: η κ² 8T/(ρπD²)
    assert slipstream_inflow_squared(np.zeros(1), T, c, RHO, NumpyOps)[0] == pytest.approx(
        c.eta * c.kappa**2 * 8 * T[0] / (RHO * np.pi * c.diameter**2), rel=1e-12)
    # no rate, no thrust, at any speed (the open-water curve is not extrapolated to J → ∞)
    u = np.array([0.0, 0.5, 2.0])
    assert np.all(thrust_from_rate(np.zeros(3), u, c, RHO, NumpyOps) == 0.0)
    # beyond the J where K_T = 0 the curve gives no (negative) thrust
    n = np.array([1.0])
    assert thrust_from_rate(n, np.array([5.0]), c, RHO, NumpyOps)[0] == 0.0


def test_constants_come_from_options_then_hull_data():
    part = _particulars()
    c = _constants(part)
    assert c.diameter == 0.15 and c.wake == 0.40 and c.kappa == 0.5 and c.kappa_given
    assert c.eta == pytest.approx(0.15 / 0.24) and c.kt == tuple(HULL["KT"])
    # H_R from the rudder's area and aspect ratio (Λ = H²/A) when no height is given
    no_height = dataclasses.replace(part, hull={k: v for k, v in HULL.items() if k != "rudder_height"} | {
        "rudder_area": 0.0288, "rudder_aspect_ratio": 2.0})
    assert _constants(no_height).eta == pytest.approx(0.15 / 0.24)
    model = make_model("lagrangian", rudder=True, propeller="kt", rudder_inflow="slipstream", slipstream_kappa=0.7,
                       wake_fraction=0.3)
    assert model.constants(part).kappa == 0.7 and model.constants(part).wake == 0.3
    bare = dataclasses.replace(part, hull={})
    c = model.constants(bare)
    assert c.kappa == 0.7 and c.missing_for("kt", "slipstream") == [
        "propeller_diameter", "KT", "rudder_height (or rudder_area and rudder_aspect_ratio)"]
    with pytest.raises(ModelSpecError, match="propeller_diameter"):
        model.forces(np.zeros(len(model.names)), Kinematics(u=np.ones(2), rps=np.ones(2)), bare)


# --- the terms: zero state, mirror symmetry ---------------------------------------------------------------
PROPULSION_OPTIONS = [
    dict(propeller="thrust", rudder_inflow="slipstream"),
    dict(propeller="kt", rudder_inflow="slipstream"),
    dict(propeller="thrust", rudder_inflow="u"),
    dict(propeller="kt", rudder_inflow="u"),
    dict(propeller="none", rudder_inflow="u"),
]


def _new_terms(model):
    return [t for t in model.terms if t.group in ("rudder", "propeller")]


@pytest.mark.parametrize("options", PROPULSION_OPTIONS, ids=lambda o: f"{o['propeller']}-{o['rudder_inflow']}")
def test_every_propeller_and_rudder_term_is_zero_in_the_zero_state(options):
    part = _particulars()
    model = make_model("lagrangian", rudder=True, **options)
    terms = _new_terms(model)
    assert terms and all(t.sign in (-1, 0, 1) for t in terms)
    zero = model.transform(Kinematics(u=np.zeros(1)), part)
    for term in terms:
        assert all(np.all(np.asarray(r) == 0.0) for r in term.regressor(zero, NumpyOps)), term.name
    # ... and so is the whole model (no force at rest without rate, thrust or motion)
    forces = model.forces(np.ones(len(model.names)), Kinematics(u=np.zeros(1)), part)
    assert all(np.all(f == 0.0) for f in forces.values())


@pytest.mark.parametrize("options", PROPULSION_OPTIONS, ids=lambda o: f"{o['propeller']}-{o['rudder_inflow']}")
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6))
def test_propeller_and_rudder_terms_are_mirror_symmetric(options, seed):
    """v, r, δ, p, φ → − (u, n, T unchanged): X regressors even, Y, K, N regressors odd."""
    rng = np.random.default_rng(seed)
    part = _particulars()
    model = make_model("lagrangian", rudder=True, **options)
    n = 40
    state = dict(u=rng.uniform(-0.3, 2.0, n), v=rng.uniform(-0.6, 0.6, n), p=rng.uniform(-0.3, 0.3, n),
                 r=rng.uniform(-0.4, 0.4, n), phi=rng.uniform(-0.2, 0.2, n), delta=rng.uniform(-0.6, 0.6, n),
                 rps=rng.uniform(-2.0, 25.0, n), thrust=rng.uniform(-5.0, 60.0, n))
    if options["propeller"] == "kt":
        state["thrust"] = np.zeros(n)
    mirrored = {k: (-x if k in ("v", "r", "p", "phi", "delta") else x) for k, x in state.items()}
    a = model.transform(Kinematics(**state), part)
    b = model.transform(Kinematics(**mirrored), part)
    for term in _new_terms(model):
        for dof, ra, rb in zip(term.dofs, term.regressor(a, NumpyOps), term.regressor(b, NumpyOps)):
            sign = 1.0 if dof == "X" else -1.0
            assert np.allclose(rb, sign * ra, rtol=1e-12, atol=1e-12 * (np.abs(ra).max() + 1e-300)), (term.name, dof)


# --- recovery ------------------------------------------------------------------------------------------
def _propeller_campaign(propeller: str, noise: float = 0.005, seed: int = 3):
    """A PMM campaign at three speeds, rudder runs at 0.8, 1.0 and 1.2 times the nominal rate, drift and
    yaw with rudder; forces from the Lagrangian model itself with plausible coefficients."""
    part = _particulars()
    runs = standard_test_matrix(part.U0, roll=False, rudder=True, L=part.L, speeds=(0.8, 1.0, 1.2))
    extra = []
    for U in (0.8 * part.U0, 1.2 * part.U0):
        for d, f in ((-20, 0.8), (10, 1.2), (20, 1.2), (-10, 0.8)):
            extra.append(dict(test_type="static_rudder", U=U, delta_deg=d, note=f"n factor {f}"))
        extra.append(dict(test_type="pure_yaw", U=U, delta_deg=15, amplitude=0.4 / 1.5, omega=1.5 * U / part.L))
        extra.append(dict(test_type="static_rudder", U=U, delta_deg=-20, beta_deg=-8))
    runs = pd.concat([runs, pd.DataFrame(extra)], ignore_index=True)
    runs["run"] = [f"R{i + 1:03d}" for i in range(len(runs))]
    factor = runs["note"].fillna("n factor 1").str.extract(r"n factor ([\d.]+)")[0].astype(float).to_numpy()
    samples = pmm_samples(runs, rate=10)
    n_of_run = dict(zip(runs["run"], [_rate(U, part) * f for U, f in zip(runs["U"], factor)]))
    samples["n"] = samples["run"].map(n_of_run).to_numpy()
    model = make_model("lagrangian", ("X", "Y", "N"), rudder=True, propeller=propeller, rudder_inflow="slipstream",
                       low_speed="set")
    c = model.constants(part)
    thrust = None
    if propeller == "thrust":
        def thrust(s):
            return thrust_from_rate(s["n"].to_numpy(), s["u"].to_numpy(), c, part.rho, NumpyOps)
    # (the model's signal of the rate is rps, the campaign's column n)
    truth = plausible_coefficients(model, part, samples.assign(rps=samples["n"], thrust=0.0 if thrust is None else
                                                               thrust(samples)), seed=seed, magnitude=100.0)
    campaign = synthesize_campaign(model, truth, part, runs, samples, noise=noise, seed=seed + 1, thrust=thrust)
    return campaign, model, truth


@pytest.mark.parametrize("propeller", ["kt", "thrust"])
def test_recovery_of_the_propeller_and_slipstream_rudder_terms(propeller):
    campaign, model, truth = _propeller_campaign(propeller)
    assert ("thrust" in campaign.samples.columns) == (propeller == "thrust")
    result = fit_model(campaign, model)
    for term in _new_terms(model):
        c = result.coefficients[term.name]
        assert c.status in ("fitted", "at bound"), (term.name, c.status)
        assert abs(c.value - truth[term.name]) <= max(5 * (c.stderr or 0.0), 0.03 * abs(truth[term.name])), \
            (term.name, c.value, truth[term.name], c.stderr)
    for dof in model.dofs:
        assert result.metrics[dof]["r2"] > 0.999


def test_recovery_fails_with_the_wrong_inflow():
    """The check above can fail: the same data fitted with u² + k·T inflow (no slipstream) miss the rudder
    force at the varied loadings by more than the noise."""
    campaign, model, truth = _propeller_campaign("thrust", noise=0.0005)
    right = fit_model(campaign, model)
    wrong = fit_model(campaign, make_model("lagrangian", ("X", "Y", "N"), rudder=True, propeller="thrust",
                                           rudder_inflow="u", low_speed="set"), auto_links=False)
    for dof in ("Y", "N"):
        assert wrong.metrics[dof]["rmse"] > 3 * right.metrics[dof]["rmse"], dof


# --- what model_for_campaign chooses ------------------------------------------------------------------------
def _campaign_with(columns: dict, hull: dict):
    part = dataclasses.replace(example_particulars(False), hull=hull)
    runs = standard_test_matrix(part.U0, roll=False, rudder=True, L=part.L, speeds=(1.0,))
    samples = pmm_samples(runs, rate=2)
    for name, value in columns.items():
        samples[name] = value
    model = make_model("lagrangian", ("X", "Y", "N"), rudder=True, low_speed="set")
    truth = plausible_coefficients(model, part, samples, magnitude=100.0)
    return synthesize_campaign(model, truth, part, runs, samples)


def test_rate_without_thrust_uses_the_open_water_curve_with_a_note():
    campaign = _campaign_with({"n": 10.0}, HULL)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PropulsionWarning)
        model = model_for_campaign("lagrangian", campaign)
    assert model.options["propeller"] == "kt" and model.options["rudder_inflow"] == "slipstream"
    assert any("open-water curve" in n for n in model.notes) and any("slipstream" in n for n in model.notes)
    result = fit_model(campaign, model)
    assert any("open-water curve" in n for n in result.diagnostics["notes"])
    # the vessel file then carries the hull's curve for the simulators, in the apparent advance ratio
    prop = result.propeller
    assert prop is not None and prop == propeller_from_hull(campaign.particulars)
    u, n = 1.0, 9.0
    c = model.constants(campaign.particulars)
    assert prop.thrust(u, n, RHO) == pytest.approx(thrust_from_rate(np.array([n]), np.array([u]), c, RHO, NumpyOps)[0])
    assert model_for_campaign("lagrangian", campaign, **kt_model_options(prop)).constants(
        campaign.particulars).wake == 0.0


def test_rate_that_cannot_be_used_warns():
    campaign = _campaign_with({"n": 10.0}, {"rudder_area": 0.03})
    with pytest.warns(PropulsionWarning, match="propeller_diameter"):
        model = model_for_campaign("lagrangian", campaign)
    assert model.options["propeller"] == "none" and model.options["rudder_inflow"] == "u"
    assert "XT" not in model.names
    with pytest.warns(PropulsionWarning, match="cannot use n"):
        abk = model_for_campaign("abkowitz", campaign)
    assert not abk.options["thrust"]
    notes = []
    assert propeller_for_campaign(campaign, notes) is None and "no open-water curve" in notes[0]


def test_measured_thrust_is_used_and_the_slipstream_needs_kappa():
    with_kappa = _campaign_with({"n": 10.0, "thrust": 20.0}, HULL)
    model = model_for_campaign("lagrangian", with_kappa)
    assert model.options["propeller"] == "thrust" and model.options["rudder_inflow"] == "slipstream"
    assert "XTdd" not in model.names and "YRd" in model.names
    no_kappa = _campaign_with({"n": 10.0, "thrust": 20.0}, {k: v for k, v in HULL.items() if k != "slipstream_kappa"})
    model = model_for_campaign("lagrangian", no_kappa)
    assert model.options["rudder_inflow"] == "u" and {"XTdd", "YTd", "NTd"} <= set(model.names)
    assert any("slipstream_kappa" in n for n in model.notes)
    assert model_for_campaign("abkowitz", no_kappa).notes == [
        "the propeller rate n is not used by the abkowitz model: its thrust term uses the measured thrust"]
    # the user's choice wins
    assert model_for_campaign("lagrangian", no_kappa, rudder_inflow="slipstream").options["rudder_inflow"] == "slipstream"
    assert model_for_campaign("lagrangian", no_kappa, propeller="none").options["thrust"] is False


def test_rate_and_thrust_together_are_refused_in_kt_mode():
    campaign = _campaign_with({"n": 10.0, "thrust": 20.0}, HULL)
    model = make_model("lagrangian", ("X", "Y", "N"), rudder=True, propeller="kt")
    with pytest.raises(ModelSpecError, match="propeller='thrust'"):
        fit_model(campaign, model)
    with pytest.raises(ValueError, match="contradicts"):
        make_model("lagrangian", thrust=True, propeller="kt")
    with pytest.raises(ValueError, match="slipstream"):
        make_model("lagrangian", rudder=True, propeller="none", rudder_inflow="slipstream")


def test_kt_mode_takes_the_simulators_thrust_input():
    """The simulators hold the rate through the vessel's propeller model and pass the thrust (n = 0): the
    kt model then uses that thrust, in X and in the rudder's slipstream."""
    part = _particulars()
    model = make_model("lagrangian", ("X", "Y", "N"), rudder=True, propeller="kt", rudder_inflow="slipstream")
    theta = np.zeros(len(model.names))
    theta[model.names.index("XT")] = 0.8
    theta[model.names.index("NRd")] = 3.0
    u, n, delta = np.array([1.0]), np.array([9.0]), np.array([0.2])
    T = thrust_from_rate(n, u, model.constants(part), part.rho, NumpyOps)
    by_rate = model.forces(theta, Kinematics(u=u, rps=n, delta=delta), part)
    by_thrust = model.forces(theta, Kinematics(u=u, thrust=T, delta=delta), part)
    assert by_rate["X"][0] == pytest.approx(0.8 * T[0]) and by_thrust["X"][0] == pytest.approx(by_rate["X"][0])
    assert by_thrust["N"][0] == pytest.approx(by_rate["N"][0]) and by_rate["N"][0] > 0


def test_specs_of_earlier_versions_keep_their_terms():
    """A vessel file written before the options cubic, crossflow, rudder_drift, rudder_inflow existed holds
    its model's options without them: it is rebuilt with the terms it had (Norrbin's cross-flow terms, the
    printed cubic polynomial, u² and T rudder terms)."""
    old = {"kind": "lagrangian", "dofs": ["X", "Y", "N"], "options": {
        "rudder": True, "thrust": True, "heel": False, "low_speed": "match", "decay": None,
        "time_constants": [120.0, 120.0, 60.0], "dihedral_x": "vvphiphi", "transition": 0.1}}
    model = model_from_spec(old)
    assert {"Yavr", "Narv", "XTdd", "NTd", "Nuud"} <= set(model.names) and "Ycf0" not in model.names
    assert model.term("Yrrr").formula == ("r³",) and model.term("Xuvv").formula == ("u v²",)
    assert not any(n.startswith(("XR", "NR", "Xauvd")) for n in model.names)
    new = model_from_spec(make_model("lagrangian", ("X", "Y", "N"), rudder=True, thrust=True).spec())
    assert new.term("Yrrr").formula == ("r³/U",) and "Ycf0" in new.names and "Yavr" not in new.names


def test_container_from_its_rate_alone(container_campaign):
    """The container campaign without its thrust column, with the published open-water line K_T = 0.527 −
    0.455 J in the hull data: the model takes the thrust from n (propeller="kt"), recovers the thrust
    deduction 1 − t = 0.825 of the published model, and predicts the propeller-load-variation runs (n at 0.8
    and 1.2 × the self-propulsion rate) it did not see — which a model without the propeller cannot."""
    part = container_campaign.particulars
    campaign = dataclasses.replace(container_campaign, samples=container_campaign.samples.drop(columns=["thrust"]),
                                   particulars=dataclasses.replace(part, hull={**part.hull, "KT": [0.527, -0.455]}))
    model = model_for_campaign("lagrangian", campaign)
    assert model.options["propeller"] == "kt" and "XT" in model.names
    runs = campaign.runs
    held = list(runs.index[(runs["test_type"] == "other") & runs["note"].fillna("").str.contains("load variation")])
    assert len(held) == 4
    full = fit_model(campaign, model)
    assert full.coefficients["XT"].value == pytest.approx(1 - part.hull["thrust_deduction"], rel=0.01)
    assert full.metrics["X"]["r2"] > 0.999

    def heldout_x(m):
        result = fit_model(campaign.select(runs=held, exclude=True), m)
        test = campaign.select(runs=held)
        return dof_metrics(test.column("X"), result.predict(test)["X"])["r2"]

    assert heldout_x(model) > 0.99
    assert heldout_x(model_for_campaign("lagrangian", campaign, propeller="none")) < 0.5


@pytest.mark.parametrize("propeller", ["kt", "thrust"])
def test_vessel_file_and_casadi_export_give_the_same_forces(propeller, tmp_path):
    """A slipstream/kt model fitted, saved and loaded gives bit-for-bit its forces (the propulsion constants
    come from the particulars the file carries); the casadi export (thrust input, as the simulators drive
    it) gives the same sums."""
    from shipid.vessel import load_vessel

    campaign, model, _ = _propeller_campaign(propeller)
    vessel = fit_model(campaign, model).to_vessel()
    path = tmp_path / "p.vessel.json"
    vessel.save(path)
    back = load_vessel(path)
    rng = np.random.default_rng(4)
    nu = np.column_stack([rng.uniform(0, 1.5, 30), rng.uniform(-0.3, 0.3, 30), np.zeros(30), rng.uniform(-0.2, 0.2, 30)])
    delta, T, n = rng.uniform(-0.5, 0.5, 30), rng.uniform(0, 40, 30), rng.uniform(0, 15, 30)
    kwargs = dict(delta=delta, rps=n) if propeller == "kt" else dict(delta=delta, thrust=T)
    assert np.array_equal(back.forces(nu, **kwargs), vessel.forces(nu, **kwargs))
    f = vessel.to_casadi()
    for i in range(5):
        got = np.asarray(f(nu[i], np.zeros(4), 0.0, delta[i], T[i])).ravel()
        want = vessel.forces(nu[i], delta=delta[i], thrust=T[i])
        assert np.allclose(got, want, rtol=1e-12, atol=1e-9 * np.abs(want).max())

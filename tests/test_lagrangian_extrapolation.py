"""The Lagrangian model extrapolates by physics (issue 8): its cubic lift-and-drag terms scale as 1/U as the
prime system implies and fade at rest; its cross-flow drag is the strip integral, whose one coefficient
per moment ties drift, yaw and their combination; and so it extrapolates to yaw runs it never saw (Mariner
pure yaw), to larger drift and to other speeds (KVLCC2 static campaign, and an MMG hull polynomial whose
training drift angles are coarse), and keeps 5-fold R² ≥ 0.99 on the bundled campaigns."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from shipid.data.campaign import Campaign
from shipid.identify import fit_model
from shipid.identify.metrics import dof_metrics
from shipid.models import make_model, model_for_campaign
from shipid.models.base import Kinematics, NumpyOps
from shipid.models.lagrangian import crossflow_integrals
from shipid.synthetic import example_particulars

ROOT = Path(__file__).resolve().parents[1]
LEGACY = dict(cubic="plain", crossflow="norrbin", rudder_drift=False)


def _heldout_r2(campaign, held, **options):
    model = model_for_campaign("lagrangian", campaign, **options)
    result = fit_model(campaign.select(runs=held, exclude=True), model)
    test = campaign.select(runs=held)
    predicted = result.predict(test)
    return {dof: dof_metrics(test.column(dof), predicted[dof])["r2"] for dof in model.dofs}


# --- the regressors ----------------------------------------------------------------------------------------
@settings(max_examples=80, deadline=None)
@given(U=st.floats(0.55, 3.0), beta=st.floats(-0.6, 0.6), rp=st.floats(-0.25, 0.25))
def test_cubic_terms_scale_as_in_the_prime_system(U, beta, rp):
    """Above five times the transition speed each cubic regressor is its prime monomial times U² (½ρL² aside):
    v³/U = U² v'³, r³/U = U² r'³/L³ …, to 1 % (U is the bow/stern flow speed, U(1 + r'²/8) here)."""
    part = example_particulars()   # U0 = 1.1 m/s, U_t = 0.11 m/s
    model = make_model("lagrangian", ("X", "Y", "N"), sway_cubic=True)
    L = part.L
    u, v, r = U * np.cos(beta), -U * np.sin(beta), rp * U / L
    k = model.transform(Kinematics(u=np.array([u]), v=np.array([v]), r=np.array([r])), part)
    vp = v / U
    prime = {"Yvvv": vp**3, "Yrrr": rp**3 / L**3, "Yrrv": rp**2 * vp / L**2, "Yvvr": vp**2 * rp / L,
             "Xuvv": (u / U) * vp**2, "Xurr": (u / U) * rp**2 / L**2}
    for name, value in prime.items():
        got = model.term(name).regressor(k, NumpyOps)[0][0]
        assert got == pytest.approx(U**2 * value, rel=0.01, abs=1e-12 * U**2), name


def test_cubic_terms_are_finite_and_vanish_at_rest():
    part = example_particulars()
    model = make_model("lagrangian", ("X", "Y", "N"))
    Ut = model.options["transition"] * part.U0
    cubic = [t for t in model.terms if t.powers.get("U") == -1]
    assert len(cubic) == 9 and "Yvvv" not in model.names      # v³/U only with sway_cubic
    rng = np.random.default_rng(1)
    for scale in (1e-6, 1e-3, Ut, 10 * Ut):
        d = rng.normal(size=(3, 500))
        u, v, r = scale * d[0], scale * d[1], scale * d[2] / part.L
        k = model.transform(Kinematics(u=u, v=v, r=r), part)
        speed2 = u**2 + v**2 + (0.5 * part.L * r) ** 2
        for term in cubic:
            reg = term.regressor(k, NumpyOps)[0]
            # |cubic| ≤ 0.57/U_t · speed³ everywhere: finite, and → 0 at rest faster than the speed²
            assert np.all(np.isfinite(reg)) and np.all(np.abs(reg) <= 0.6 / Ut * speed2**1.5 + 1e-300), term.name
    assert all(np.all(t.regressor(model.transform(Kinematics(u=np.zeros(1)), part), NumpyOps)[0] == 0) for t in cubic)
    # a hull turning at rest (|r|L/2 well above U_t): r³/U becomes the quadratic yaw damping 2 |r|r / L
    r = np.array([0.5, -1.0])
    k = model.transform(Kinematics(r=r), part)
    assert model.term("Nrrr").regressor(k, NumpyOps)[0] == pytest.approx(2 * np.abs(r) * r / part.L, rel=1e-3)


@settings(max_examples=40, deadline=None)
@given(v=st.floats(-2.0, 2.0), r=st.floats(-0.05, 0.05))
def test_crossflow_integrals_are_the_strip_integral(v, r):
    L = 100.0
    J = crossflow_integrals(np.array([v]), np.array([r]), L, 2)
    scale = v * v + (r * L / 2) ** 2
    for m in range(3):
        def f(x):
            return (x / L) ** m * abs(v + x * r) * (v + x * r) / L
        points = [-v / r] if r != 0 and abs(v / r) < L / 2 else None
        exact = quad(f, -L / 2, L / 2, points=points, epsabs=1e-13 * max(scale, 1e-30), limit=200)[0]
        assert J[m][0] == pytest.approx(exact, abs=2e-5 * scale + 1e-300), m


def test_crossflow_integrals_limits_and_symmetry():
    L = 50.0
    v = np.array([0.3, -0.7, 0.0, 0.0])
    r = np.array([0.0, 0.0, 0.02, -0.04])
    J0, J1, J2 = crossflow_integrals(v, r, L, 2)
    assert J0[:2] == pytest.approx(np.abs(v[:2]) * v[:2], rel=1e-14) and np.all(J1[:2] == 0.0)  # pure drift
    assert np.all(J0[2:] == 0.0) and np.all(J2[2:] == 0.0)            # pure yaw: the even moments vanish exactly
    assert J1[2:] == pytest.approx(np.abs(r[2:]) * r[2:] * L**2 / 32, rel=1e-5)
    mv, mr = -v, -r
    K0, K1, K2 = crossflow_integrals(mv, mr, L, 2)
    assert np.all(K0 == -J0) and np.all(K1 == -J1) and np.all(K2 == -J2)


@pytest.mark.parametrize("dofs", [("X", "Y", "N"), ("X", "Y", "K", "N")])
def test_default_terms_zero_state_and_mirror_symmetry(dofs):
    """Every term of the default model (hull, cross-flow, rudder, propeller): zero regressor in the zero
    state, X even and Y, K, N odd under v, r, δ, p, φ → −."""
    part = dataclasses.replace(example_particulars(), hull={"propeller_diameter": 0.15})
    model = make_model("lagrangian", dofs, rudder=True, thrust=True)
    zero = model.transform(Kinematics(u=np.zeros(1)), part)
    for t in model.terms:
        assert all(np.all(np.asarray(x) == 0.0) for x in t.regressor(zero, NumpyOps)), t.name
    rng = np.random.default_rng(7)
    n = 50
    s = dict(u=rng.uniform(-0.5, 2.0, n), v=rng.uniform(-1, 1, n), p=rng.uniform(-0.2, 0.2, n), r=rng.uniform(-0.3, 0.3, n),
             phi=rng.uniform(-0.2, 0.2, n), delta=rng.uniform(-0.6, 0.6, n), thrust=rng.uniform(0, 50, n),
             udot=rng.normal(size=n), vdot=rng.normal(size=n), pdot=rng.normal(size=n), rdot=rng.normal(size=n))
    flip = ("v", "r", "p", "phi", "delta", "vdot", "rdot", "pdot")
    a = model.transform(Kinematics(**s), part)
    b = model.transform(Kinematics(**{k: (-x if k in flip else x) for k, x in s.items()}), part)
    for t in model.terms:
        for dof, ra, rb in zip(t.dofs, t.regressor(a, NumpyOps), t.regressor(b, NumpyOps)):
            sign = 1.0 if dof == "X" else -1.0
            ra, rb = np.broadcast_to(ra, (n,)), np.broadcast_to(rb, (n,))
            assert np.allclose(rb, sign * ra, rtol=1e-12, atol=1e-12 * (np.abs(ra).max() + 1e-300)), (t.name, dof)


# --- Mariner: pure yaw held out ------------------------------------------------------------------------------
def test_mariner_pure_yaw_is_predicted_from_yaw_with_drift(mariner_campaign):
    held = list(mariner_campaign.runs.index[mariner_campaign.runs["test_type"] == "pure_yaw"])
    r2 = _heldout_r2(mariner_campaign, held)
    assert r2["Y"] >= 0.95 and r2["N"] >= 0.95 and r2["X"] >= 0.95, r2
    # the terms as printed (Norrbin's cross terms, cubic polynomial) do not: the failure this fixes
    legacy = _heldout_r2(mariner_campaign, held, **LEGACY)
    assert legacy["Y"] < 0.5, legacy


# --- drift extrapolation on the MMG hull polynomial of KVLCC2 -----------------------------------------------------
# Yasukawa & Yoshimura (2015) hull coefficients (shared/reference/coefficients.md §5), L7 model
MMG_HULL = dict(R0=0.022, Xvv=-0.040, Xvr=0.002, Xrr=0.011, Xvvvv=0.771,
                Yv=-0.315, Yr=0.083, Yvvv=-1.607, Yvvr=0.379, Yvrr=-0.391, Yrrr=0.008,
                Nv=-0.137, Nr=-0.049, Nvvv=-0.030, Nvvr=-0.294, Nvrr=0.055, Nrrr=-0.013)


def _mmg_hull_campaign(betas, rotating_arm=True, noise=1e-3, seed=2):
    """A static captive campaign (one sample per run) of the MMG hull forces alone (the propeller's thrust
    balancing R0 at β = 0, no rudder), plus the added-mass Coriolis forces of a rotating arm."""
    L, d, rho, U0 = 7.0, 0.46, 1000.0, 1.179
    c = MMG_HULL
    rows = []
    for U in U0 * np.array([0.5, 0.6, 0.7, 0.8, 0.9, 1.0]):
        rows += [dict(test_type="static_drift", U=U, beta_deg=b, rp=0.0) for b in betas]
        if rotating_arm:
            rows += [dict(test_type="rotating_arm", U=U, beta_deg=b, rp=rp) for b in (-8.0, 0.0, 8.0) for rp in (-0.4, 0.3)]
    runs = pd.DataFrame(rows)
    runs.index = [f"H{i + 1:03d}" for i in range(len(runs))]
    runs.index.name = "run"
    U = runs["U"].to_numpy()
    beta = np.radians(runs["beta_deg"].to_numpy())
    u, v, rp = U * np.cos(beta), -U * np.sin(beta), runs["rp"].to_numpy()
    r, vp = rp * U / L, v / U
    q = 0.5 * rho * L * d * U**2
    X = q * (c["Xvv"] * vp**2 + c["Xvr"] * vp * rp + c["Xrr"] * rp**2 + c["Xvvvv"] * vp**4)
    Y = q * (c["Yv"] * vp + c["Yr"] * rp + c["Yvvv"] * vp**3 + c["Yvvr"] * vp**2 * rp + c["Yvrr"] * vp * rp**2 + c["Yrrr"] * rp**3)
    N = q * L * (c["Nv"] * vp + c["Nr"] * rp + c["Nvvv"] * vp**3 + c["Nvvr"] * vp**2 * rp + c["Nvrr"] * vp * rp**2 + c["Nrrr"] * rp**3)
    mx, my = 0.022 * 0.5 * rho * L**2 * d, 0.223 * 0.5 * rho * L**2 * d
    X, Y = X + my * v * r, Y - mx * u * r
    rng = np.random.default_rng(seed)
    z = np.zeros(len(runs))
    samples = pd.DataFrame({"run": runs.index, "t": z, "u": u, "v": v, "r": r, "udot": z, "vdot": z, "rdot": z})
    for name, f in (("X", X), ("Y", Y), ("N", N)):
        samples[name] = f + noise * np.std(f) * rng.standard_normal(len(f))
    part = dataclasses.replace(example_particulars(False), name="KVLCC2 L7 hull (MMG)", L=L, B=1.27, T=d,
                               displacement=3.27, rho=rho, mass=3270.0, Iz=3270.0 * (0.25 * L) ** 2, xG=0.25, U0=U0)
    runs["static"] = True
    return Campaign(particulars=part, runs=runs, samples=samples, acceleration_source={k: "static" for k in runs.index},
                    source="test: MMG hull polynomial")


def test_drift_beyond_the_fitted_range_follows_the_hull():
    campaign = _mmg_hull_campaign((-30, -25, -20, -15, -10, -5, -2.5, 2.5, 5, 10, 15, 20, 25, 30))
    held = list(campaign.runs.index[np.abs(campaign.runs["beta_deg"]) >= 20])
    r2 = _heldout_r2(campaign, held)
    assert r2["Y"] >= 0.95 and r2["N"] >= 0.95, r2


def test_two_drift_levels_bound_the_extrapolation():
    """Two drift angles below the range to predict and no yaw: |u|v, |v|v and v³/U all scale as U² at a given
    drift angle, so with v³/U in the model (``sway_cubic``) their split is left to noise and the prediction
    at 20°-30° is wild; the default (the cross-flow drag carries the large-drift force) stays bounded."""
    campaign = _mmg_hull_campaign((-30, -20, -10, -5, 5, 10, 20, 30), rotating_arm=False)
    held = list(campaign.runs.index[np.abs(campaign.runs["beta_deg"]) >= 20])
    r2 = _heldout_r2(campaign, held)
    assert r2["Y"] >= 0.85 and r2["N"] >= 0.95, r2
    with_cubic = _heldout_r2(campaign, held, sway_cubic=True)
    assert with_cubic["Y"] < 0.0, with_cubic


# --- the KVLCC2 static campaign (datasets/kvlcc2_static, MMG with propeller and rudder) -------------------------
@pytest.fixture(scope="module")
def kvlcc2():
    path = ROOT / "datasets" / "kvlcc2_static"
    if not (path / "static.csv").is_file():
        pytest.skip("datasets/kvlcc2_static is not there")
    from shipid.data import read_campaign

    return read_campaign(path)


def test_kvlcc2_large_drift_held_out(kvlcc2):
    held = list(kvlcc2.runs.index[np.abs(kvlcc2.runs["beta_deg"].fillna(0.0)) >= 20])
    r2 = _heldout_r2(kvlcc2, held)
    assert r2["Y"] >= 0.95 and r2["N"] >= 0.95 and r2["X"] >= 0.9, r2


@pytest.mark.parametrize("which", ["rudder runs", "all runs"])
def test_kvlcc2_lowest_and_highest_speed_held_out(kvlcc2, which):
    runs = kvlcc2.runs
    U = runs["U"]
    mask = (U == U.min()) | (U == U.max())
    if which == "rudder runs":
        mask &= (runs["test_type"] == "static_rudder") & (runs["beta_deg"].fillna(0.0) == 0)
    r2 = _heldout_r2(kvlcc2, list(runs.index[mask]))
    assert r2["Y"] >= 0.95 and r2["N"] >= 0.95 and r2["X"] >= 0.95, r2


# --- 5-fold on the bundled campaigns ----------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("name", ["mariner", "container_son_nomoto", "kvlcc2_static"])
def test_five_fold_over_runs_on_the_bundled_campaigns(name):
    from shipid.data import read_campaign
    from shipid.identify.folds import split_folds

    path = ROOT / "datasets" / name
    if not path.is_dir():
        pytest.skip(f"datasets/{name} is not there")
    campaign = read_campaign(path)
    strata = {run: (row["test_type"], round(float(row["U"]), 3)) for run, row in campaign.runs.iterrows()}
    model = model_for_campaign("lagrangian", campaign)
    run_col = campaign.samples["run"].to_numpy()
    predicted = {dof: np.full(len(run_col), np.nan) for dof in model.dofs}
    for held in split_folds(campaign.run_ids, 5, 0, strata=strata):
        result = fit_model(campaign.select(runs=held, exclude=True), model)
        mask = np.isin(run_col, held)
        for dof, f in result.predict(campaign.select(runs=held)).items():
            predicted[dof][mask] = f
    for dof in model.dofs:
        assert dof_metrics(campaign.column(dof), predicted[dof])["r2"] >= 0.99, dof

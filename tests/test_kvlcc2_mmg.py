"""The KVLCC2 MMG truth model (datasets/kvlcc2.py) and its static captive campaign (datasets/kvlcc2_static).

Cross-checks against the published MMG set (Yasukawa & Yoshimura 2015, shared/reference/coefficients.md §5):
the hull derivatives come back by least squares from the noise-free static forces once the propeller and
rudder parts are removed; the rudder force of a run equals the MMG formula written out by hand; and the
mirror properties the MMG structure implies (and the propeller-side asymmetry it publishes) hold.
"""
from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "datasets" / "kvlcc2_static"


def _load():
    name = "shipid_dataset_kvlcc2"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, ROOT / "datasets" / "kvlcc2.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module  # its dataclasses look themselves up there
        spec.loader.exec_module(module)
    return sys.modules[name]


kv = _load()
SHIP = kv.KVLCC2()
N0 = float(SHIP.self_propulsion_rps(SHIP.U0))


@pytest.fixture(scope="module")
def truth():
    return pd.read_csv(CAMPAIGN / "truth.csv", dtype={"run": str})


@pytest.fixture(scope="module")
def measured():
    return pd.read_csv(CAMPAIGN / "static.csv", dtype={"run": str})


# --- the published numbers back -------------------------------------------------------------------------
def test_hull_derivatives_back_by_least_squares(truth):
    """XH = X - XP - XR - my' v' r', YH = Y - YR + mx' u' r', NH = N - NR from the written noise-free table
    (7 significant digits), made MMG-nondimensional, regressed on the MMG's hull regressors: the published
    R0', X'vv ... N'rrr come back.  The rotating-arm runs are what makes the r' terms identifiable."""
    L, d = SHIP.L, SHIP.d
    to_mmg = L / d                                       # X'(1/2 rho U^2 L^2) = X'_MMG (1/2 rho U^2 L d)
    vp, rp, up = truth["v"].to_numpy(), truth["r"].to_numpy(), truth["u"].to_numpy()
    mx_p, my_p = SHIP.mx / (0.5 * SHIP.rho * L**3), SHIP.my / (0.5 * SHIP.rho * L**3)
    XH = (truth["X"] - truth["XP"] - truth["XR"] - my_p * vp * rp).to_numpy() * to_mmg
    YH = (truth["Y"] - truth["YR"] + mx_p * up * rp).to_numpy() * to_mmg
    NH = (truth["N"] - truth["NR"]).to_numpy() * to_mmg
    # the components the file gives agree with this decomposition
    np.testing.assert_allclose(XH, truth["XH"] * to_mmg, atol=2e-6)
    np.testing.assert_allclose(YH, truth["YH"] * to_mmg, atol=2e-6)
    A = np.column_stack([np.ones_like(vp), vp**2, vp * rp, rp**2, vp**4])
    cx, *_ = np.linalg.lstsq(A, XH, rcond=None)
    B = np.column_stack([vp, rp, vp**3, vp**2 * rp, vp * rp**2, rp**3])
    cy, *_ = np.linalg.lstsq(B, YH, rcond=None)
    cn, *_ = np.linalg.lstsq(B, NH, rcond=None)
    published_x = [-0.022, -0.040, 0.002, 0.011, 0.771]
    published_y = [-0.315, 0.083, -1.607, 0.379, -0.391, 0.008]
    published_n = [-0.137, -0.049, -0.030, -0.294, 0.055, -0.013]
    np.testing.assert_allclose(cx, published_x, atol=5e-6)
    np.testing.assert_allclose(cy, published_y, atol=5e-6)
    np.testing.assert_allclose(cn, published_n, atol=5e-6)


def test_without_rotating_arm_the_yaw_terms_are_not_identifiable(truth):
    """Static runs alone (r = 0): the r' columns of the hull regression vanish (the README's reason for the
    rotating-arm runs)."""
    static = truth["test_type"] != "rotating_arm"
    rp = truth.loc[static, "r"].to_numpy()
    assert np.all(rp == 0) and (~static).sum() >= 9
    arm = truth.loc[~static]
    assert arm["r"].nunique() >= 3 and (arm["beta_deg"] != 0).any() and (arm["beta_deg"] == 0).any()


def test_rudder_force_against_the_formula_by_hand(truth):
    """A straight run with rudder (beta = r = 0): the file's Y is the rudder force alone, and it equals the MMG
    formula evaluated here with scalars: J = u (1 - wP0)/(n Dp), KT(J), uR with the slipstream, FN, YR."""
    row = truth[(truth["test_type"] == "static_rudder") & (truth["U"] == 1.179) & (truth["delta_deg"] == 20)].iloc[0]
    U, n, delta = float(row["U"]), float(row["n"]), math.radians(20.0)
    J = U * (1 - 0.40) / (n * 0.216)
    KT = 0.2931 - 0.2753 * J - 0.1385 * J * J
    eta = 0.216 / 0.345
    uR = 1.09 * U * (1 - 0.40) * math.sqrt(eta * (1 + 0.5 * (math.sqrt(1 + 8 * KT / (math.pi * J * J)) - 1)) ** 2
                                           + 1 - eta)
    FN = 0.5 * 1000.0 * 0.0539 * uR**2 * 2.747 * math.sin(delta)        # alphaR = delta: no inflow angle
    q, L = 0.5 * 1000.0 * U**2 * 7.0**2, 7.0
    YR = -(1 + 0.312) * FN * math.cos(delta)
    NR = -(-0.5 * L + 0.312 * (-0.464 * L)) * FN * math.cos(delta)
    XR = -(1 - 0.387) * FN * math.sin(delta)
    assert row["Y"] == pytest.approx(YR / q, rel=1e-6)
    assert row["N"] == pytest.approx(NR / (q * L), rel=1e-6)
    assert row["XR"] == pytest.approx(XR / q, rel=1e-6)
    # signs: starboard rudder pushes the stern to port and turns the bow to starboard
    assert row["Y"] < 0 < row["N"] and row["XR"] < 0
    # magnitude: the slipstream makes uR exceed the ship speed, about 1.06 U at this loading
    assert 1.0 < uR / U < 1.15 and row["uR"] == pytest.approx(uR / U, rel=1e-6)


def test_self_propulsion_point_is_the_same_advance_ratio_at_every_speed():
    Us = np.array(kv.speeds())
    n = SHIP.self_propulsion_rps(Us)
    J = Us * (1 - SHIP.wP0) / (n * SHIP.Dp)
    np.testing.assert_allclose(J, J[0], rtol=1e-12)
    F, T = SHIP.mmg_forces(Us, 0 * Us, 0 * Us, 0 * Us, n)
    np.testing.assert_allclose(F[:, 0], 0.0, atol=1e-12 * T.max())
    assert 0.27 < J[0] < 0.28 and 11.8 < N0 < 11.9        # J = 0.2763, n = 11.85 rps at 1.179 m/s
    # off the point the balance goes the right way
    assert SHIP.mmg_forces(SHIP.U0, 0.0, 0.0, 0.0, 1.05 * N0)[0][0] > 0 > SHIP.mmg_forces(SHIP.U0, 0.0, 0.0, 0.0, 0.95 * N0)[0][0]


# --- mirror properties ----------------------------------------------------------------------------------
angles = st.floats(min_value=-30.0, max_value=30.0, allow_nan=False)
rudders = st.floats(min_value=-35.0, max_value=35.0, allow_nan=False)
rates = st.floats(min_value=-0.6, max_value=0.6, allow_nan=False)
speeds_ = st.floats(min_value=0.5, max_value=1.3, allow_nan=False)


def _forces(ship, U, beta_deg, delta_deg, rp, n=None):
    b = math.radians(beta_deg)
    n = float(ship.self_propulsion_rps(U)) if n is None else n
    tau, _ = ship.hull_forces(U * math.cos(b), -U * math.sin(b), rp * U / ship.L, math.radians(delta_deg), n)
    return tau


@settings(max_examples=60, deadline=None)
@given(vp=st.floats(min_value=-0.5, max_value=0.5), rp=rates)
def test_hull_polynomial_mirrors(vp, rp):
    a, b = SHIP.hull_prime(vp, rp), SHIP.hull_prime(-vp, -rp)
    assert b[0] == pytest.approx(a[0], abs=1e-15)
    assert b[1] == pytest.approx(-a[1], abs=1e-15) and b[2] == pytest.approx(-a[2], abs=1e-15)


@settings(max_examples=60, deadline=None)
@given(U=speeds_, beta=angles, delta=rudders, rp=rates)
def test_symmetric_propeller_side_mirrors_exactly(U, beta, delta, rp):
    """With the propeller-side asymmetries of the set removed (gammaR and C2 the same for both signs), the
    whole model mirrors: (beta, delta, r') -> (-beta, -delta, -r') flips Y and N and keeps X."""
    ship = kv.KVLCC2(gammaR_pos=0.5, gammaR_neg=0.5, C2_pos=1.35, C2_neg=1.35)
    a, b = _forces(ship, U, beta, delta, rp), _forces(ship, U, -beta, -delta, -rp)
    scale = np.abs(a) + 1e-9
    np.testing.assert_allclose(b * np.array([1, -1, -1]), a, atol=1e-12 * scale.max())


@settings(max_examples=60, deadline=None)
@given(U=speeds_, delta=rudders)
def test_published_rudder_mirrors_in_straight_flow(U, delta):
    """The published set at beta = r = 0: the rudder sees no inflow angle, so delta -> -delta mirrors exactly."""
    a, b = _forces(SHIP, U, 0.0, delta, 0.0), _forces(SHIP, U, 0.0, -delta, 0.0)
    assert b[0] == pytest.approx(a[0], rel=1e-12, abs=1e-12)
    assert b[1] == pytest.approx(-a[1], rel=1e-12, abs=1e-12) and b[2] == pytest.approx(-a[2], rel=1e-12, abs=1e-12)


@settings(max_examples=40, deadline=None)
@given(U=speeds_, beta=st.floats(min_value=2.0, max_value=30.0))
def test_published_drift_asymmetry_has_the_sign_of_gammaR(U, beta):
    """The set's flow straightening is stronger for betaR > 0 (gammaR 0.640 against 0.395), so the rudder's
    stabilising moment in drift is larger for positive drift: the mirror of N fails in that direction, and the
    hull part alone mirrors exactly."""
    cp = SHIP.components(U * math.cos(math.radians(beta)), -U * math.sin(math.radians(beta)), 0.0, 0.0,
                         float(SHIP.self_propulsion_rps(U)))
    cm = SHIP.components(U * math.cos(math.radians(-beta)), -U * math.sin(math.radians(-beta)), 0.0, 0.0,
                         float(SHIP.self_propulsion_rps(U)))
    assert cp["NH"] == pytest.approx(-cm["NH"], rel=1e-12)
    assert float(cp["NR"]) < 0 < float(cm["NR"]) and abs(float(cp["NR"])) > abs(float(cm["NR"]))


# --- the campaign files ---------------------------------------------------------------------------------
def test_files_are_the_generators_output(tmp_path):
    info = kv.write_static_campaign(tmp_path, seed=1)
    for name in ("vessel.json", "static.csv", "truth.csv"):
        assert (info["folder"] / name).read_bytes() == (CAMPAIGN / name).read_bytes(), name
    _, other, _ = kv.static_campaign(seed=2)
    _, same, _ = kv.static_campaign(seed=1)
    assert not np.allclose(other["Y"], same["Y"], rtol=0, atol=0)


def test_campaign_is_what_the_issue_asks(measured):
    assert measured["U"].nunique() == 6 and set(measured["U"]) == set(kv.speeds())
    assert measured["beta_deg"].min() == -30 and measured["beta_deg"].max() == 30
    assert measured["delta_deg"].min() == -35 and measured["delta_deg"].max() == 35
    both = measured[(measured["beta_deg"] != 0) & (measured["delta_deg"] != 0)]
    assert len(both) >= 36 and set(both["test_type"]) == {"drift_rudder"}
    assert set(measured["test_type"]) == {"resistance", "static_drift", "static_rudder", "drift_rudder", "rotating_arm"}
    assert measured["run"].is_unique
    # one propeller rate per speed, at the self-propulsion point
    per_speed = measured.groupby("U")["n"].nunique()
    assert (per_speed == 1).all()
    np.testing.assert_allclose(measured.groupby("U")["n"].first(), np.round(SHIP.self_propulsion_rps(np.array(kv.speeds())), 3))


def test_prime_state_matches_the_descriptors(measured):
    b = np.radians(measured["beta_deg"])
    np.testing.assert_allclose(measured["u"], np.cos(b), atol=1e-7)
    np.testing.assert_allclose(measured["v"], -np.sin(b), atol=1e-7)
    straight = measured["test_type"] != "rotating_arm"
    assert (measured.loc[straight, "r"] == 0).all() and (measured.loc[~straight, "r"] != 0).all()


def test_noise_is_small_and_present(measured, truth):
    vessel = json.loads((CAMPAIGN / "vessel.json").read_text())
    assert vessel["prime"] is True and vessel["scale"] == 45.7 and vessel["L"] == 7.0
    q = 0.5 * vessel["rho"] * measured["U"] ** 2 * vessel["L"] ** 2
    for dof, lever in (("X", 1.0), ("Y", 1.0), ("N", vessel["L"])):
        err = (measured[dof] - truth[dof]) * q * lever                  # N, N m
        spread = (truth[dof] * q * lever).std()
        assert 0.002 * spread < err.std() < 0.01 * spread, dof          # sigma = 0.5 % of the spread + a floor
    rel = measured["thrust"] / truth["thrust"] - 1
    assert 0.001 < rel.std() < 0.006


def test_vessel_particulars(measured):
    vessel = json.loads((CAMPAIGN / "vessel.json").read_text())
    for key in ("name", "L", "B", "T", "displacement", "rho", "g", "mass", "Ix", "Iz", "xG", "zG", "GM", "U0"):
        assert key in vessel, key
    assert vessel["mass"] == pytest.approx(vessel["rho"] * vessel["displacement"])
    assert vessel["Iz"] == pytest.approx(vessel["mass"] * (0.25 * vessel["L"]) ** 2)
    hull = vessel["hull"]
    assert hull["propeller_diameter"] == 0.216 and hull["AR"] == 0.0539 and hull["CB"] == 0.81
    assert hull["wake_fraction"] == 0.40


def test_reader_gives_one_sample_per_run_in_si(measured, truth):
    from shipid.data import read_campaign
    from shipid.errors import CampaignError

    try:
        campaign = read_campaign(CAMPAIGN)
    except CampaignError as exc:  # pragma: no cover - until shipid.data reads static.csv
        pytest.skip(f"the campaign reader does not read static.csv yet: {exc}")
    assert len(campaign.runs) == len(measured) == len(campaign.samples)
    assert campaign.dofs == ("X", "Y", "N")
    s = campaign.samples.set_index("run").loc[measured["run"]]
    U = measured["U"].to_numpy()
    np.testing.assert_allclose(np.hypot(s["u"], s["v"]), U, rtol=1e-6)
    q = 0.5 * 1000.0 * U**2 * 7.0**2
    np.testing.assert_allclose(s["Y"], measured["Y"].to_numpy() * q, rtol=1e-6)
    np.testing.assert_allclose(s["r"], measured["r"].to_numpy() * U / 7.0, rtol=1e-6, atol=1e-12)
    for a in ("udot", "vdot", "rdot"):
        assert (s[a] == 0).all()


def test_lagrangian_fit_of_the_static_table(measured):
    """The toolkit's Lagrangian model fitted to the table explains the MMG forces (R² = 0.9976, 0.9995, 0.9980
    when written); the Abkowitz X, a polynomial without the MMG's v'^4 and wake terms, does worse (0.88)."""
    import warnings

    from shipid.data import read_campaign
    from shipid.errors import CampaignError
    from shipid.identify import fit_model
    from shipid.models import model_for_campaign

    try:
        campaign = read_campaign(CAMPAIGN)
    except CampaignError as exc:  # pragma: no cover - until shipid.data reads static.csv
        pytest.skip(f"the campaign reader does not read static.csv yet: {exc}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = fit_model(campaign, model_for_campaign("lagrangian", campaign))
    for dof in ("X", "Y", "N"):
        assert result.metrics[dof]["r2"] > 0.99, dof

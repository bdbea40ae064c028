"""The empirical added-mass estimates (shipid.models.empirical) against published sets, their units in
each model, and the physics they must keep (scale invariance of the prime values, a positive-definite
mass matrix)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from shipid.data.campaign import Particulars
from shipid.models import make_model
from shipid.models.empirical import R44, clarke_1983, prime_added_mass, soding_surge
from shipid.models.mass import mass_matrix_problems

# stated factors within which an estimate must agree with the published values
SWAY_YAW = 1.3       # Clarke's diagonal sway and yaw added mass
SURGE = 2.5          # Söding's surge added mass (Son & Nomoto's mx' is small)
ROLL = 2.0           # Fossen's 0.3 Ix


def _ship(name, L, B, T, displacement, Ix=None, Iz=None, rho=1025.0, zG=0.0, U0=7.0):
    mass = rho * displacement
    return Particulars(name=name, L=L, B=B, T=T, displacement=displacement, rho=rho, g=9.81, mass=mass,
                       Ix=Ix if Ix is not None else mass * (0.35 * B) ** 2, Iz=Iz if Iz is not None else mass * (0.25 * L) ** 2,
                       xG=0.0, zG=zG, GM=1.0, U0=U0)


MARINER = _ship("Mariner", 160.93, 23.17, 8.23, 16629.7)
# Son & Nomoto's container: Ix' = 0.0000176 (prime, ½ρL⁵)
CONTAINER = _ship("S-175", 175.0, 25.4, 8.5, 21222.0, Ix=0.0000176 * 0.5 * 1025.0 * 175.0**5)
KVLCC2 = _ship("KVLCC2 L7", 7.0, 1.27, 0.46, 3.27, rho=1000.0, U0=1.18)


def _within(estimate, published, factor):
    assert np.sign(estimate) == np.sign(published), (estimate, published)
    ratio = abs(estimate / published)
    assert 1.0 / factor <= ratio <= factor, f"estimate {estimate:.4g} is {ratio:.3g}x the published {published:.4g}"


def test_clarke_and_soding_against_the_mariner():
    """Chislett & Strøm-Tejsen's PMM values (MSS mariner.m): Xudot' = -42e-5, Yvdot' = -748e-5, Nrdot' = -43.8e-5."""
    est = prime_added_mass(MARINER, symmetric=False)
    _within(est["Yvdot"][0], -748e-5, SWAY_YAW)
    _within(est["Nrdot"][0], -43.8e-5, SWAY_YAW)
    _within(est["Xudot"][0], -42e-5, SURGE)
    # the couplings are published as tiny and even of opposite signs: the estimate must at least be a weak coupling
    for name in ("Yrdot", "Nvdot"):
        assert abs(est[name][0]) < 0.3 * np.sqrt(est["Yvdot"][0] * est["Nrdot"][0])


def test_estimates_against_the_son_and_nomoto_container():
    """Son & Nomoto (1982): mx' = 0.000238, my' = 0.007049, Jx' = 0.0000034, Jz' = 0.000419 (prime, ½ρL³ / ½ρL⁵);
    their sway-roll coupling my'·ly' = 0.007049·0.0313."""
    est = prime_added_mass(CONTAINER, symmetric=False)
    _within(-est["Yvdot"][0], 0.007049, SWAY_YAW)
    _within(-est["Nrdot"][0], 0.000419, SWAY_YAW)
    _within(-est["Xudot"][0], 0.000238, SURGE)
    _within(-est["Kpdot"][0], 0.0000034, ROLL)
    # Kvdot = my·(depth of the sway added mass): strip theory's 4T/(3π) against their ly = 0.0313 L
    _within(est["Kvdot"][0], 0.007049 * 0.0313, ROLL)


def test_estimates_against_the_kvlcc2_mmg_values():
    """Yasukawa & Yoshimura (2015): mx' = 0.022, my' = 0.223, Jz' = 0.011 with ½ρL²d (½ρL⁴d for Jz)."""
    est = prime_added_mass(KVLCC2, symmetric=False)
    to_mmg = KVLCC2.L / KVLCC2.T          # ½ρL³ -> ½ρL²d
    _within(-est["Yvdot"][0] * to_mmg, 0.223, SWAY_YAW)
    _within(-est["Nrdot"][0] * to_mmg, 0.011, SWAY_YAW)
    _within(-est["Xudot"][0] * to_mmg, 0.022, SURGE)


def test_clarke_formula_values():
    """The regression itself at a hand-checked point: L/B = 7, B/T = 2.5, C_B = 0.7."""
    L, B, T, CB = 7.0, 1.0, 0.4, 0.7
    S = np.pi * (T / L) ** 2
    c = clarke_1983(L, B, T, CB)
    assert c["Yvdot"] == pytest.approx(-S * (1 + 0.16 * 0.7 * 2.5 - 5.1 / 49))
    assert c["Yrdot"] == pytest.approx(-S * (0.67 / 7 - 0.0033 * 6.25))
    assert c["Nvdot"] == pytest.approx(-S * (1.1 / 7 - 0.041 * 2.5))
    assert c["Nrdot"] == pytest.approx(-S * (1 / 12 + 0.017 * 0.7 * 2.5 - 0.33 / 7))
    assert soding_surge(1025.0, 1000.0, 50.0) == pytest.approx(-2.7 * 1025.0 * 1000.0 ** (5 / 3) / 2500.0)


def test_estimates_in_each_models_units():
    lag = make_model("lagrangian", rudder=False)
    abk = make_model("abkowitz", rudder=False)
    p = CONTAINER
    q3, q4, q5 = (0.5 * p.rho * p.L**k for k in (3, 4, 5))
    prime = prime_added_mass(p, symmetric=False)
    si = lag.added_mass_estimates(p)
    assert set(si) == {t.name for t in lag.terms if t.group == "added mass"}
    assert si["Yvdot"][0] == pytest.approx(prime["Yvdot"][0] * q3)
    assert si["Nrdot"][0] == pytest.approx(prime["Nrdot"][0] * q5)
    # the symmetric model's one sway-yaw coupling is the mean of Clarke's two
    assert si["Yrdot"][0] == pytest.approx(0.5 * (prime["Yrdot"][0] + prime["Nvdot"][0]) * q4)
    assert si["Kpdot"][0] == pytest.approx(-R44 * p.Ix)
    assert si["Xudot"][0] == pytest.approx(lag.surge_added_mass_estimate(p))
    assert "Clarke" in si["Yvdot"][1] and "Söding" in si["Xudot"][1] and "Fossen" in si["Kpdot"][1]
    pr = abk.added_mass_estimates(p)
    assert {"Nvdot", "Kvdot", "Npdot"} <= set(pr)
    assert pr["Nvdot"][0] == pytest.approx(prime["Nvdot"][0]) and pr["Yrdot"][0] == pytest.approx(prime["Yrdot"][0])
    assert pr["Xudot"][0] == pytest.approx(abk.surge_added_mass_estimate(p))


def test_hull_outside_the_regressions_says_so():
    rig = _ship("semi", 104.5, 65.0, 17.75, 37431.0)
    assert "outside the ship-shaped hulls" in prime_added_mass(rig, symmetric=True)["Yvdot"][1]
    assert "outside" not in prime_added_mass(CONTAINER, symmetric=True)["Yvdot"][1]


@settings(max_examples=40, deadline=None)
@given(L=st.floats(20.0, 350.0), LB=st.floats(4.0, 9.0), BT=st.floats(2.0, 4.5), CB=st.floats(0.5, 0.85),
       scale=st.floats(0.01, 1.0))
def test_prime_estimates_are_scale_free(L, LB, BT, CB, scale):
    """Froude scaling: a geometrically similar model has the same prime added masses."""
    B = L / LB
    T = B / BT
    full = _ship("full", L, B, T, CB * L * B * T)
    model = _ship("model", L * scale, B * scale, T * scale, CB * L * B * T * scale**3)
    a, b = prime_added_mass(full, True), prime_added_mass(model, True)
    for name in a:
        assert b[name][0] == pytest.approx(a[name][0], rel=1e-9, abs=1e-15)


@settings(max_examples=40, deadline=None)
@given(L=st.floats(20.0, 350.0), LB=st.floats(4.0, 9.0), BT=st.floats(2.0, 4.5), CB=st.floats(0.5, 0.85),
       zG=st.floats(-1.0, 0.3), kind=st.sampled_from(["lagrangian", "abkowitz"]), roll=st.booleans())
def test_estimated_mass_matrix_is_positive_definite(L, LB, BT, CB, zG, kind, roll):
    """Ship-like particulars (kxx = 0.35 B, kzz = 0.25 L, CG from 1 T above to 0.3 T below the waterline):
    M_RB + M_A of the estimates is positive definite and every diagonal added mass positive."""
    B = L / LB
    T = B / BT
    p = _ship("ship", L, B, T, CB * L * B * T, zG=zG * T)
    model = make_model(kind, ("X", "Y", "K", "N") if roll else ("X", "Y", "N"), rudder=False)
    values = {n: v for n, (v, _) in model.added_mass_estimates(p).items()}
    assert mass_matrix_problems(model, values, p) == []
    assert all(values[n] < 0 for n in ("Xudot", "Yvdot", "Nrdot") + (("Kpdot",) if roll else ()))

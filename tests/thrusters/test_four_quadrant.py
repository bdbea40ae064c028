"""The four-quadrant set (Smogeli 2006 via MarPowSim) and the thruster–current interaction it gives."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from shipid.thrusters import parse_thrusters
from shipid.thrusters.four_quadrant import BOLLARD_FACTOR, SMOGELI, FourQuadrant
from shipid.thrusters.timedomain import ThrusterSystem


def test_bollard_coefficients_of_the_smogeli_set():
    assert BOLLARD_FACTOR == pytest.approx(math.pi / 8 * (0.7 * math.pi) ** 2)
    assert float(SMOGELI.ct(0.0)) * BOLLARD_FACTOR == pytest.approx(0.445, abs=5e-4)
    assert float(SMOGELI.ct(math.pi)) * BOLLARD_FACTOR == pytest.approx(-0.347, abs=5e-4)
    assert SMOGELI.kt0 == pytest.approx(0.445, abs=5e-4)
    assert SMOGELI.kt0_reverse == pytest.approx(0.347, abs=5e-4)
    assert SMOGELI.kq0 == pytest.approx(0.0666, abs=5e-5)
    assert SMOGELI.kq0_reverse == pytest.approx(0.0628, abs=5e-5)


def test_bollard_pull_of_the_4_m_thruster_matches_marpowsim():
    """MarPowSim thrusterInit.m: Tbp = 490 kN, Qbp = 295 kNm, Pbp = 3.8 MW at nbp = 2.05 rps, D = 4 m."""
    t, q = SMOGELI.thrust_torque(2.05, 0.0, 1025.0, 4.0)
    assert t == pytest.approx(490e3, rel=0.01)
    assert q == pytest.approx(295e3, rel=0.01)
    assert 2 * math.pi * 2.05 * q == pytest.approx(3.8e6, rel=0.01)


def test_symbolic_polynomials_equal_the_fourier_series():
    c, s = ca.SX.sym("c"), ca.SX.sym("s")
    f = ca.Function("f", [c, s], list(SMOGELI.coefficients(c, s)))
    beta = np.linspace(-math.pi, math.pi, 721)
    ct, cq = (np.array(v).ravel() for v in f(np.cos(beta)[None], np.sin(beta)[None]))
    assert np.allclose(ct, SMOGELI.ct(beta), atol=1e-9)
    assert np.allclose(cq, SMOGELI.cq(beta), atol=1e-9)


def test_thrust_falls_with_positive_advance_speed():
    va = np.linspace(0.0, 4.0, 41)
    t, q = SMOGELI.thrust_torque(2.0, va, 1025.0, 4.0)
    assert np.all(np.diff(t) < 0.0) and np.all(np.diff(q) < 0.0)
    assert t[-1] < 0.8 * t[0]


def test_bollard_speed_reproduces_the_thrust_both_ways():
    for thrust in (3e5, -2e5):
        n = SMOGELI.rps_for_bollard(thrust, 1025.0, 3.2)
        t, _ = SMOGELI.thrust_torque(n, 0.0, 1025.0, 3.2)     # the series (numpy) against the polynomials
        assert np.sign(n) == np.sign(thrust)
        assert t == pytest.approx(thrust, rel=1e-9)


def _single(kind="azimuth", **extra):
    data = {"settings": {"interaction": "none"},
            "thruster": [{"name": "P", "kind": kind, "x": -80.0, "y": 0.0, "max_thrust": 5e5, "diameter": 4.0, **extra},
                         {"name": "BT", "kind": "tunnel", "x": 80.0, "y": 0.0, "max_thrust": 2e5, "diameter": 2.5},
                         {"name": "ST", "kind": "tunnel", "x": -60.0, "y": 0.0, "max_thrust": 1e5, "diameter": 2.0}]}
    return parse_thrusters(data)


def _details(system, state, nu):
    x, v, al = ca.SX.sym("x", system.state_size), ca.SX.sym("v", 3), ca.SX.sym("a", system.n)
    d = system.details(x, v, al)
    keys = sorted(d)
    out = ca.Function("d", [x, v, al], [d[k] for k in keys])(state, nu, np.ones(system.n))
    return {k: np.array(o).ravel() for k, o in zip(keys, out)}


def test_system_thrust_falls_with_advance_speed():
    system = ThrusterSystem.from_layout(_single(), hull_loss=1.0)
    state = system.initial_state(alpha=[0.0, 0, 0], thrust=[3e5, 0.0, 0.0])
    bollard = _details(system, state, [0.0, 0.0, 0.0])["thrust_eff"][0]
    assert bollard == pytest.approx(3e5, rel=1e-12)
    ahead = [_details(system, state, [u, 0.0, 0.0])["thrust_eff"][0] for u in (0.5, 1.0, 2.0, 3.0)]
    assert bollard > ahead[0] > ahead[1] > ahead[2] > ahead[3]
    # a sway speed does not load a unit pushing ahead
    assert _details(system, state, [0.0, 1.0, 0.0])["va"][0] == pytest.approx(0.0)
    # a yaw rate moves the unit at x = −80 m to port (v = r·x < 0): pushing to port, it advances
    side = system.initial_state(alpha=[-math.pi / 2, 0, 0], thrust=[3e5, 0, 0])
    d = _details(system, side, [0.0, 0.0, 0.01])
    assert d["va"][0] == pytest.approx(0.8)
    assert d["thrust_eff"][0] < 3e5


def test_power_is_positive_and_equals_two_pi_n_q():
    system = ThrusterSystem.from_layout(_single(), hull_loss=1.0)
    for nu in ([0.0, 0.0, 0.0], [0.8, -0.3, 0.004], [-1.0, 0.5, -0.01]):
        state = system.initial_state(alpha=[0.7, 0, 0], thrust=[3e5, 1.5e5, -8e4])
        d = _details(system, state, nu)
        assert np.all(d["power"] > 0.0)
        assert np.allclose(d["power"], 2 * math.pi * d["rps"] * d["torque"], rtol=1e-12)
    # at bollard the power is K_Q0·ρ·n³·D⁵·2π
    d = _details(system, system.initial_state(thrust=[3e5, 0, 0]), [0, 0, 0])
    n = d["rps"][0]
    assert d["power"][0] == pytest.approx(2 * math.pi * SMOGELI.kq0 * 1025.0 * n ** 3 * 4.0 ** 5, rel=1e-9)


def test_user_arrays_and_bad_sets():
    half = FourQuadrant(tuple(0.5 * np.array(SMOGELI.a_t)), tuple(0.5 * np.array(SMOGELI.b_t)),
                        SMOGELI.a_q, SMOGELI.b_q)
    system = ThrusterSystem.from_layout(_single(), hull_loss=1.0,
                                        four_quadrant=(half.a_t, half.b_t, half.a_q, half.b_q))
    state = system.initial_state(thrust=[3e5, 0, 0])
    # the bollard relation follows the set: the same thrust at Va = 0, but a faster shaft
    d = _details(system, state, [0, 0, 0])
    d0 = _details(ThrusterSystem.from_layout(_single(), hull_loss=1.0), state, [0, 0, 0])
    assert d["thrust_eff"][0] == pytest.approx(3e5)
    assert d["rps"][0] == pytest.approx(d0["rps"][0] * math.sqrt(2.0))
    with pytest.raises(ValueError):
        FourQuadrant((0.1, 0.2), (0.0,), (0.1, 0.2), (0.0, 0.1))
    with pytest.raises(ValueError):
        FourQuadrant((-0.1, 0.0), (0.0, 0.0), (0.1, 0.0), (0.0, 0.0))     # no thrust ahead

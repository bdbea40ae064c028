"""Thruster–thruster (Lehn) and thruster–hull factors, the no-diameter fallbacks, power and fuel."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from shipid.thrusters import parse_thrusters
from shipid.thrusters.interaction import HullTable, jet_pairs, lehn_inline, lehn_steered_sx
from shipid.thrusters.power import BOLLARD_THRUST_PER_POWER, fuel_rate
from shipid.thrusters.timedomain import ThrusterSystem


def test_lehn_inline_values():
    """t = 1 − 0.75^((x/D)^(2/3)): 0.569 at x/D = 5, 0.737 at 10 (the brief's 0.47/0.70 are not this formula's)."""
    assert lehn_inline(5.0, 1.0) == pytest.approx(1 - 0.75 ** (5 ** (2 / 3)))
    assert lehn_inline(5.0, 1.0) == pytest.approx(0.569, abs=0.0005)
    assert lehn_inline(10.0, 1.0) == pytest.approx(0.737, abs=0.0005)
    assert lehn_inline(20.0, 2.0) == pytest.approx(lehn_inline(10.0, 1.0))
    assert lehn_inline(0.0, 1.0) == 0.0


def test_steering_correction():
    t = lehn_inline(5.0, 1.0)
    assert lehn_steered_sx(t, 0.0) == pytest.approx(t)
    phis = np.linspace(0.0, 90.0, 19)
    vals = np.array([lehn_steered_sx(t, p) for p in phis])
    assert np.all(np.diff(vals) > 0.0) and vals[-1] > 0.99
    # t_φ = t + (1 − t)·φ³/(130/t³ + φ³) written out at 10°
    assert lehn_steered_sx(t, 10.0) == pytest.approx(t + (1 - t) * 1000.0 / (130.0 / t ** 3 + 1000.0))


def _tandem(spacing=20.0, diameter=4.0, with_d=True):
    """Two azimuths on the centreline, AZA forward of AZB by ``spacing`` m, and two tunnels."""
    d = {"diameter": diameter} if with_d else {}
    data = {"settings": {"interaction": "none"},
            "thruster": [{"name": "AZA", "kind": "azimuth", "x": -60.0 + spacing, "y": 0.0, "max_thrust": 5e5, **d},
                         {"name": "AZB", "kind": "azimuth", "x": -60.0, "y": 0.0, "max_thrust": 5e5, **d},
                         {"name": "BT", "kind": "tunnel", "x": 80.0, "y": 0.0, "max_thrust": 2e5},
                         {"name": "ST", "kind": "tunnel", "x": -30.0, "y": 0.0, "max_thrust": 1e5}]}
    return parse_thrusters(data)


def _teff(system, alpha, thrust, nu=(0.0, 0.0, 0.0)):
    x, v, al = ca.SX.sym("x", system.state_size), ca.SX.sym("v", 3), ca.SX.sym("a", system.n)
    _, t_eff, _ = system.forces(x, v, al)
    f = ca.Function("f", [x, v, al], [t_eff])
    return np.array(f(system.initial_state(alpha=alpha, thrust=thrust), nu, np.ones(system.n))).ravel()


def test_a_jet_onto_a_downstream_unit_costs_lehns_factor():
    lay = _tandem(spacing=20.0, diameter=4.0)                  # x/D = 5
    system = ThrusterSystem.from_layout(lay, hull_loss=1.0, current_interaction=False)
    t5 = lehn_inline(20.0, 4.0)
    # AZA pushes ahead: its jet goes aft, straight onto AZB (equal loading)
    t_eff = _teff(system, [0.0, 0.0, 0, 0], [3e5, 3e5, 0, 0])
    assert t_eff[1] == pytest.approx(3e5 * t5, rel=1e-12)
    assert t_eff[0] == pytest.approx(3e5)                        # AZB's jet goes aft, away from AZA
    # AZA pushes astern: its jet goes forward, away; now AZB pushing astern flushes AZA
    t_eff = _teff(system, [math.pi, math.pi, 0, 0], [3e5, 3e5, 0, 0])
    assert t_eff[1] == pytest.approx(3e5) and t_eff[0] == pytest.approx(3e5 * t5, rel=1e-12)
    # steered 30° off the line: the steering correction
    t_eff = _teff(system, [math.radians(30.0), 0.0, 0, 0], [3e5, 3e5, 0, 0])
    assert t_eff[1] == pytest.approx(3e5 * lehn_steered_sx(t5, 30.0), rel=1e-9)
    # an idle upstream unit flushes nothing; a weaker one less than Lehn's equal-load value
    assert _teff(system, [0.0, 0.0, 0, 0], [0.0, 3e5, 0, 0])[1] == pytest.approx(3e5)
    weak = _teff(system, [0.0, 0.0, 0, 0], [0.75e5, 3e5, 0, 0])[1]
    assert weak == pytest.approx(3e5 * (1.0 - 0.5 * (1.0 - t5)), rel=1e-12)  # loss × √(0.75e5/3e5)


def test_the_jet_rule_reaches_twenty_diameters_and_skips_tunnels():
    assert len(jet_pairs(_tandem(spacing=79.0, diameter=4.0).thrusters)) == 2
    assert jet_pairs(_tandem(spacing=81.0, diameter=4.0).thrusters) == []
    assert jet_pairs(_tandem(spacing=20.0, with_d=False).thrusters) == []
    system = ThrusterSystem.from_layout(_tandem(spacing=20.0), thruster_interaction=False, hull_loss=1.0,
                                        current_interaction=False)
    assert _teff(system, [0.0, 0.0, 0, 0], [3e5, 3e5, 0, 0])[1] == pytest.approx(3e5)


def test_units_without_a_diameter_get_no_interactions_and_say_so():
    system = ThrusterSystem.from_layout(_tandem(spacing=20.0, with_d=False))
    assert any("AZA" in note and "no diameter" in note for note in system.notes)
    bollard = _teff(system, [0.0, 0.0, 0, 0], [3e5, 3e5, 1e5, 5e4])
    moving = _teff(system, [0.0, 0.0, 0, 0], [3e5, 3e5, 1e5, 5e4], nu=(2.0, 1.0, 0.01))
    assert np.allclose(bollard, moving) and np.allclose(bollard, 0.96 * np.array([3e5, 3e5, 1e5, 5e4]))


def test_hull_loss_defaults_and_tables():
    data = {"settings": {"interaction": "none"},
            "thruster": [{"name": "A", "kind": "azimuth", "x": -60.0, "y": 0.0, "max_thrust": 5e5, "hull_loss": 0.9},
                         {"name": "B", "kind": "tunnel", "x": 80.0, "y": 0.0, "max_thrust": 2e5},
                         {"name": "C", "kind": "tunnel", "x": -40.0, "y": 0.0, "max_thrust": 2e5}]}
    lay = parse_thrusters(data)
    system = ThrusterSystem.from_layout(lay)
    assert system.hull == [0.9, 0.96, 0.96]                     # the layout's value, else the paper's 4 %
    table = HullTable([0.0, 90.0, 180.0, 270.0], [0.8, 1.0, 0.9, 1.0])
    system = ThrusterSystem.from_layout(lay, hull_loss={"A": table, "B": 1.0, "C": ([0.0, 180.0], [1.0, 0.5])})
    for deg, want in ((0.0, 0.8), (45.0, 0.9), (135.0, 0.95), (315.0, 0.9), (-45.0, 0.9), (360.0, 0.8)):
        got = _teff(system, [math.radians(deg), 0, 0], [1e5, 0, 0])[0]
        assert got == pytest.approx(1e5 * want, rel=1e-12), deg
        assert table(math.radians(deg)) == pytest.approx(want)
    assert _teff(system, [0.0, 0, 0], [0, 1e5, 1e5])[1:] == pytest.approx([1e5, 0.75e5])   # C at 90°: halfway
    with pytest.raises(ValueError):
        HullTable([0.0, 90.0], [1.0, 1.2])
    with pytest.raises(ValueError):
        ThrusterSystem.from_layout(lay, hull_loss=0.0)


def test_fallback_power_and_fuel():
    system = ThrusterSystem.from_layout(_tandem(spacing=20.0, with_d=False))
    x, v, al = ca.SX.sym("x", system.state_size), ca.SX.sym("v", 3), ca.SX.sym("a", system.n)
    _, _, power = system.forces(x, v, al)
    f = ca.Function("p", [x, v, al], [power])
    p1 = np.array(f(system.initial_state(thrust=[1e5, 2e5, -1e5, 0.0]), [0, 0, 0], np.ones(4))).ravel()
    p_rated = 5e5 / BOLLARD_THRUST_PER_POWER
    assert p1[0] == pytest.approx(p_rated * 0.2 ** 1.5) and p1[1] == pytest.approx(p_rated * 0.4 ** 1.5)
    assert p1[2] > 0.0 and p1[3] == 0.0
    # 1 MW of shaft power, 210 g/kWh, 90 % transmission: 233.3 kg/h
    assert fuel_rate(1e6) == pytest.approx(1e3 * 210.0 / 0.9 / 1e3 / 3600.0)
    assert fuel_rate(1e6, sfoc_g_per_kWh=190.0, transmission_efficiency=1.0) == pytest.approx(190.0 / 3600.0)
    sym = ca.SX.sym("p")
    assert float(ca.Function("f", [sym], [fuel_rate(sym)])(2e6)) == pytest.approx(fuel_rate(2e6))
    with pytest.raises(ValueError):
        fuel_rate(1e6, sfoc_g_per_kWh=-1.0)


def test_layout_power_kw_sets_the_fallback_rating():
    data = {"settings": {"interaction": "none"},
            "thruster": [{"name": "A", "kind": "azimuth", "x": -60.0, "y": 0.0, "max_thrust": 5e5, "power_kw": 3000.0},
                         {"name": "B", "kind": "tunnel", "x": 80.0, "y": 0.0, "max_thrust": 2e5},
                         {"name": "C", "kind": "tunnel", "x": -40.0, "y": 0.0, "max_thrust": 2e5}]}
    system = ThrusterSystem.from_layout(parse_thrusters(data))
    assert system.p_rated[0] == pytest.approx(3000e3 * 0.93)       # P = P_B·η_M, DNV-ST-0111 Table 3-4


def test_a_hull_loss_table_in_the_thruster_file_reaches_the_time_domain():
    import casadi as ca

    from shipid.errors import ThrusterFileError
    from shipid.thrusters.layout import parse_thrusters

    base = {"thruster": [
        {"name": "AZ", "kind": "azimuth", "x": -70.0, "y": 0.0, "max_thrust": 4e5, "diameter": 3.0,
         "hull_loss_deg": [[0.0, 0.8], [90.0, 1.0], [180.0, 0.9], [270.0, 1.0]]},
        {"name": "T1", "kind": "tunnel", "x": 70.0, "y": 0.0, "max_thrust": 2e5},
        {"name": "T2", "kind": "tunnel", "x": 60.0, "y": 0.0, "max_thrust": 2e5}]}
    layout = parse_thrusters(base)
    system = ThrusterSystem.from_layout(layout, current_interaction=False, thruster_interaction=False)
    s, v, a = ca.SX.sym("s", 6), ca.SX.sym("v", 3), ca.SX.sym("a", 3)
    f = ca.Function("f", [s, v, a], [system.forces(s, v, a)[1]])
    for angle, factor in ((0.0, 0.8), (45.0, 0.9), (180.0, 0.9)):
        x = system.initial_state(alpha=[np.radians(angle), 0, 0], thrust=[1e5, 0, 0])
        assert float(f(x, [0, 0, 0], [1, 1, 1])[0]) == pytest.approx(factor * 1e5)
    bad = {"thruster": [dict(base["thruster"][0], hull_loss_deg=[[0.0, 1.2], [90.0, 1.0]])] + base["thruster"][1:]}
    with pytest.raises(ThrusterFileError, match="hull_loss_deg"):
        parse_thrusters(bad)

"""The paper's winch control (eqs. 9–12): which winches are active in each quadrant of the error, their
haul-in speeds, the constant-tension lee winches and the DP mode's brake."""
from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from shipid.mooring.lines import MooringLines
from shipid.mooring.winch_control import (WinchGains, active_mask, active_mode_commands, brake_commands,
                                          default_winch_gains)

LINES = MooringLines()
GAINS = default_winch_gains(LINES)


def _controller(gains=GAINS, lines=LINES, dt=0.05):
    eta, nu, sp, T, z = (ca.SX.sym(n, k) for n, k in (("eta", 3), ("nu", 3), ("sp", 2), ("T", 4), ("z", 2)))
    cmd, z1, info = active_mode_commands(gains, lines, eta, nu, sp, T, z, dt)
    f = ca.Function("ctl", [eta, nu, sp, T, z], [cmd, z1, info["active_mask"], info["bearings"], info["u_tot"]])

    def run(error_deg, size=3.0, eta=(0.0, 0.0, 0.0), nu=(0.0, 0.0, 0.0), T=(500e3,) * 4, z=(0.0, 0.0)):
        a = np.deg2rad(error_deg)
        sp = np.array(eta[:2]) + size * np.array([np.cos(a), np.sin(a)])
        out = f(np.asarray(eta, float), np.asarray(nu, float), sp, np.asarray(T, float), np.asarray(z, float))
        return [np.asarray(o).ravel() for o in out]
    return run


# error bearing (deg, clockwise from north) -> active lines (0 NE, 1 NW, 2 SW, 3 SE anchors)
QUADRANTS = [(0, {0, 1}), (20, {0, 1}), (-40, {0, 1}), (60, {0, 3}), (90, {0, 3}), (130, {0, 3}),
             (150, {2, 3}), (180, {2, 3}), (-150, {2, 3}), (-120, {1, 2}), (-90, {1, 2}), (-60, {1, 2}), (300, {1, 2})]


@pytest.mark.parametrize("bearing, expected", QUADRANTS)
def test_active_winches_are_the_two_pulling_towards_the_target(bearing, expected):
    run = _controller()
    cmd, _, mask, beta, u_tot = run(bearing)
    assert set(np.flatnonzero(mask > 0.5)) == expected
    # each active winch hauls in (pay-out negative) at cos(∠e − ∠winch)·‖u_tot‖, within ±90° of the error
    a = np.deg2rad(bearing)
    for i in expected:
        assert np.cos(a - beta[i]) > 0
        assert cmd[i] == pytest.approx(-np.cos(a - beta[i]) * np.linalg.norm(u_tot), rel=1e-9)
    # lee winches at the lee tension: no speed
    for i in set(range(4)) - expected:
        assert cmd[i] == 0.0


def test_the_papers_figure5_example_rig_west_of_target_hauls_in_on_0_and_3():
    cmd, _, mask, _, _ = _controller()(90.0)
    assert list(mask) == [1, 0, 0, 1] and cmd[0] < 0 and cmd[3] < 0 and cmd[0] == pytest.approx(cmd[3])


def test_ties_and_no_error():
    run = _controller()
    # error along line 0: its neighbours 1 and 3 are both at 90° — the lower index wins, with no speed
    cmd, _, mask, _, _ = run(45.0)
    assert list(mask) == [1, 1, 0, 0] and abs(cmd[1]) < 1e-12 and cmd[0] < 0
    cmd, _, mask, _, _ = run(0.0, size=0.0)                      # no error: atan2 gives north
    assert list(mask) == [1, 1, 0, 0] and np.all(cmd == 0.0)
    s = ca.SX.sym("b", 4)
    f = ca.Function("m", [s], [active_mask(0.3, s)])
    assert list(np.asarray(f([0.3, 0.3, 0.3, 2.0])).ravel()) == [1, 1, 0, 0]


def test_bearings_follow_the_rig():
    eta = np.array([10.0, -5.0, np.deg2rad(30)])
    beta = LINES.bearings(eta)
    c, s = np.cos(eta[2]), np.sin(eta[2])
    for i in range(4):
        xb, yb, _ = LINES.fairleads[i]
        fair = eta[:2] + [c * xb - s * yb, s * xb + c * yb]
        d = LINES.anchors[i, :2] - fair
        assert beta[i] == pytest.approx(np.arctan2(d[1], d[0]))
    _, _, mask, beta_c, _ = _controller()(90.0, eta=tuple(eta))
    assert beta_c == pytest.approx(beta)


def test_lee_winches_hold_their_tension():
    lee = LINES.layout.lee_tension
    cmd, *_ = _controller()(90.0, T=(800e3, lee + 200e3, lee - 100e3, 900e3))
    assert cmd[1] == pytest.approx(GAINS.tension_gain * 200e3) and cmd[1] > 0       # pays out above
    assert cmd[2] == pytest.approx(-GAINS.tension_gain * 100e3) and cmd[2] < 0      # hauls in below


def test_commands_are_clipped_to_the_winch_speed():
    cmd, *_ = _controller()(90.0, size=500.0, T=(500e3, 5e6, 0.0, 500e3))
    assert np.abs(cmd).max() == pytest.approx(1.0) and np.all(np.abs(cmd) <= 1.0)


def test_d_term_brakes_an_approaching_rig_in_the_vector_form_only():
    nu = (0.0, 0.3, 0.0)                                         # closing on a target to the east at 0.3 m/s
    cmd_v, _, mask, _, u_tot = _controller()(90.0, size=1.0, nu=nu)
    assert u_tot[1] < 0 and cmd_v[0] > 0 and cmd_v[3] > 0      # the active winches pay out: braking
    paper = dataclasses.replace(GAINS, projection="paper")
    cmd_p, *_ = _controller(paper)(90.0, size=1.0, nu=nu)
    assert cmd_p[0] < 0 and cmd_p[3] < 0                          # the printed eqs. 11-12 still haul in
    cmd_v0, *_ = _controller()(120.0)
    cmd_p0, *_ = _controller(paper)(120.0)
    assert cmd_p0 == pytest.approx(cmd_v0)                        # identical for a P-only output


def test_integral_with_anti_windup():
    gains = dataclasses.replace(GAINS, I=1e3, F_max=1e5)
    _, z1, *_ = _controller(gains, dt=0.1)(0.0, size=2.0, z=(50.0, 0.0))
    assert z1 == pytest.approx([50.2, 0.0])
    _, z1, *_ = _controller(gains, dt=0.1)(0.0, size=2.0, z=(99.99, 0.0))
    assert z1[0] == pytest.approx(100.0)                           # |I·∫e| ≤ F_max
    _, z1, *_ = _controller(dt=0.1)(0.0, size=2.0, z=(50.0, 0.0))
    assert np.all(z1 == 0.0)                                     # default: no integral (the winch integrates)


def test_dp_mode_brakes_every_winch_at_294kN():
    T = ca.SX.sym("T", 4)
    f = ca.Function("b", [T], [brake_commands(LINES.layout, GAINS, T)])
    cmd = np.asarray(f([294e3, 500e3, 100e3, 1e7])).ravel()
    assert cmd[0] == 0.0 and cmd[1] == pytest.approx(GAINS.tension_gain * 206e3) and cmd[2] < 0 and cmd[3] == 1.0


def test_default_gains_of_the_study_layout():
    g = GAINS
    assert g.k1 == pytest.approx(1.0 / 1471e3)
    assert g.P == pytest.approx(19.9e3, rel=0.01) and g.D == pytest.approx(1.14e6, rel=0.01) and g.I == 0.0
    assert g.tension_gain == pytest.approx(0.243e-6, rel=0.01)
    assert g.notes["lee_time_constant_s"] == pytest.approx(15.1, abs=0.1)
    with pytest.raises(ValueError):
        WinchGains(P=1.0, D=1.0, k1=1.0, tension_gain=1.0, projection="other")

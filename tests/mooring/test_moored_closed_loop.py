"""Closed-loop smoke tests: a 3-DOF rig (M = diag(6.2e7, 6.2e7, 5e10), D = diag(5e5, 5e5, 1e9)) on the study's
four HMPE lines under the paper's winch control, compiled as one step."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from shipid.mooring.lines import MooringLines
from shipid.mooring.loop import MooringLoop
from shipid.mooring.winch_control import active_mode_commands, default_winch_gains
from shipid.mooring.winches import winch_step
from shipid.simulate import LinearPlant

DT = 0.1


@pytest.fixture(scope="module")
def loop():
    plant = LinearPlant(np.diag([6.2e7, 6.2e7, 5e10]), np.diag([5e5, 5e5, 1e9]), name="semi-submersible rig")
    return MooringLoop(plant, mode="active", dt=DT, compile="never")


def _series(res, name, n=4):
    return np.array([res[f"{name}_{i}"] for i in range(n)])


def _assert_winch_limits(res, lim):
    Ld = _series(res, "Ldot")
    assert np.abs(Ld).max() <= lim.max_speed + 1e-9
    assert np.abs(np.diff(Ld, axis=1)).max() <= lim.max_acceleration * DT + 1e-9


@pytest.mark.parametrize("direction_deg", [0.0, 30.0, 45.0, 135.0, 250.0])
def test_rig_pushed_by_500kN_returns_to_its_setpoint(loop, direction_deg):
    a = np.deg2rad(direction_deg)
    res = loop.simulate(1500.0, force=(500e3 * np.cos(a), 500e3 * np.sin(a), 0.0))
    R, t = res["R"], res.t
    assert R.max() > 1.0                                         # it was pushed off ...
    assert np.all(R[t > 600] < 2.0)                              # ... and came back within 2 m
    assert R[-1] < 0.1
    # the winches hold the push: the pulling lines above, the lee lines at the lee tension
    T = _series(res, "T")[:, -1]
    F = MooringLines().earth_loads([res["x"][-1], res["y"][-1], res["psi"][-1]], _series(res, "L")[:, -1])[0]
    assert F[:2] == pytest.approx([-500e3 * np.cos(a), -500e3 * np.sin(a)], abs=2e3)
    lee = _series(res, "active")[:, -1] < 0.5
    assert lee.sum() == 2 and T[lee] == pytest.approx([500e3, 500e3], abs=5e3)
    _assert_winch_limits(res, loop.lines.layout.winch)


@pytest.mark.parametrize("direction_deg", np.arange(0.0, 360.0, 45.0))
def test_a_5m_offset_is_removed_without_oscillation(loop, direction_deg):
    a = np.deg2rad(direction_deg)
    sp = (5.0 * np.cos(a), 5.0 * np.sin(a))
    res = loop.simulate(800.0, x0=loop.initial_state((0.0, 0.0, 0.0)), setpoint=sp)
    along = res["x"] * np.cos(a) + res["y"] * np.sin(a)
    assert along.max() - 5.0 < 0.05                              # no overshoot
    assert np.all(np.diff(along) > -1e-3)                        # monotone approach
    t_in = res.t[np.argmax(res["R"] < 0.25)]
    assert 100.0 < t_in < 400.0
    assert np.abs(res["psi"]).max() < np.deg2rad(0.1)
    _assert_winch_limits(res, loop.lines.layout.winch)


def test_a_push_beyond_the_winches_pull_is_rendered(loop):
    lim = loop.lines.layout.winch
    res = loop.simulate(400.0, force=(1.4e6, 0.0, 0.0))        # the two south lines hold ≈ 1.06 MN at most
    T, Ld, t = _series(res, "T"), _series(res, "Ldot"), res.t
    assert T.max() > lim.max_pull                                # the limit is reached ...
    _assert_winch_limits(res, lim)
    over = T[:, :-1] >= lim.max_pull                             # ... never hauled in against ...
    assert np.all(~over | (Ld[:, 1:] >= Ld[:, :-1] - 1e-12) | (Ld[:, 1:] >= 0))
    late = t > 150                                               # ... and rendered, just above it
    assert T[:, late].max() < lim.max_pull + lim.render_band
    assert res["x"][-1] > 20.0                                   # the rig is dragged off: thruster needed


def test_dp_mode_brakes_every_line_at_294kN():
    plant = LinearPlant(np.diag([6.2e7, 6.2e7, 5e10]), np.diag([5e5, 5e5, 1e9]))
    brake = MooringLoop(plant, mode="brake", dt=DT, compile="never")
    res = brake.simulate(300.0)
    assert _series(res, "T")[:, -1] == pytest.approx(np.full(4, 294e3), abs=1e3)
    assert res["R"].max() < 1e-6


def test_the_mooring_pieces_stay_cheap():
    lines = MooringLines()
    gains = default_winch_gains(lines)
    eta, nu, sp, z = ca.SX.sym("eta", 3), ca.SX.sym("nu", 3), ca.SX.sym("sp", 2), ca.SX.sym("z", 2)
    w = ca.SX.sym("w", 8)
    tau, T = lines.line_loads(eta, w[:4])
    cmd, z1, _ = active_mode_commands(gains, lines, eta, nu, sp, T, z, 0.05)
    f = ca.Function("mooring", [eta, nu, sp, w, z], [tau, T, cmd, z1, winch_step(w, cmd, T, 0.05)])
    assert f.n_instructions() < 600                              # ≈ 450: well inside the study's 30 µs a step
    plant = LinearPlant(np.diag([6.2e7, 6.2e7, 5e10]), np.diag([5e5, 5e5, 1e9]))
    assert MooringLoop(plant, compile="never").system.n_instructions < 2000

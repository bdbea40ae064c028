"""Actuator dynamics and delivered forces of ThrusterSystem: rate limits, sectors while turning, failures,
and the conventions tying actuate/forces to the allocation."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from td_helpers import generalised

from shipid.thrusters.sectors import owned_sectors
from shipid.thrusters.timedomain import ThrusterSystem

DT = 0.1


def _functions(system, known_failed=frozenset()):
    n = system.n
    state = ca.SX.sym("x", 2 * n)
    a_cmd, t_cmd = ca.SX.sym("a", n), ca.SX.sym("t", n)
    alive, nu = ca.SX.sym("alive", n), ca.SX.sym("nu", 3)
    act = ca.Function("act", [state, a_cmd, t_cmd, alive], [system.actuate(state, a_cmd, t_cmd, alive, DT)])
    d = system.details(state, nu, alive)
    frc = ca.Function("frc", [state, nu, alive], [d["tau"], d["thrust_eff"], d["power"], d["allowed"]])
    return act, frc


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def _inside(alpha, sectors, alive):
    for a, b, owner in sectors:
        if owner >= 0 and alive[owner] < 0.5:
            continue
        off = (alpha - a) % (2 * math.pi)
        if 1e-12 < off < b - a - 1e-12:
            return True
    return False


@pytest.mark.parametrize("layout_name", ["container", "drillship"])
def test_rate_limits_hold_over_a_closed_sequence_of_steps(layout_name, request):
    layout = request.getfixturevalue(layout_name)
    system = ThrusterSystem.from_layout(layout, azimuth_rate_deg_s=12.0, thrust_rate=0.2)
    step = system.step_function(DT)
    rng = np.random.default_rng(2)
    x = system.initial_state()
    alive = np.ones(system.n)
    length = max(abs(t.x) for t in layout.thrusters)
    demand = np.zeros(3)
    max_turn, max_ramp = math.radians(12.0) * DT, [0.2 * t.rated()[0] * DT for t in layout.thrusters]
    turned = 0.0
    for k in range(600):
        if k % 40 == 0:                                  # a new demand every 4 s, often beyond the limits
            demand = rng.normal(size=3) * [6e5, 6e5, 6e5 * length * 0.3]
        new = np.array(step(demand, x, [0.2, -0.1, 0.002], alive)[0]).ravel()
        for i, t in enumerate(layout.thrusters):
            da = _wrap(new[i] - x[i])
            assert abs(da) <= max_turn + 1e-12
            assert abs(new[system.n + i] - x[system.n + i]) <= max_ramp[i] * (1 + 1e-12)
            if t.kind != "azimuth":
                assert new[i] == pytest.approx(math.pi / 2 if t.kind == "tunnel" else 0.0)
            turned = max(turned, abs(da))
        x = new
    assert turned == pytest.approx(max_turn)              # the limit was actually reached


def test_commands_are_reached_and_forces_match_the_allocation(container):
    """With no losses modelled the settled forces are exactly the allocation's delivered force: the same
    conventions (direction clockwise from the bow, N = x·Fy − y·Fx) on both sides."""
    system = ThrusterSystem.from_layout(container, hull_loss=1.0, thruster_interaction=False, azimuth_reverse=False)
    act, frc = _functions(system)
    tau = ca.SX.sym("tau", 3)
    a, t, info = system.allocate(tau)
    alloc = ca.Function("alloc", [tau], [a, t, info["delivered"]])
    demand = np.array([-2e5, 3e5, -8e6])
    a_cmd, t_cmd, delivered = (np.array(v).ravel() for v in alloc(demand))
    x, alive = system.initial_state(), np.ones(system.n)
    for _ in range(400):                                 # 40 s: 180° at 12°/s, 0 → rated at 0.2/s
        x = np.array(act(x, a_cmd, t_cmd, alive)).ravel()
    assert np.allclose(_wrap(x[: system.n] - a_cmd), 0.0, atol=1e-12)
    assert np.allclose(x[system.n:], t_cmd, rtol=1e-12, atol=1e-6)
    tau_out, t_eff, power, _ = (np.array(v).ravel() for v in frc(x, [0.0, 0.0, 0.0], alive))
    assert np.allclose(tau_out, demand, rtol=1e-9)
    assert np.allclose(generalised(container, x[: system.n], t_eff), tau_out, rtol=1e-12)
    assert np.all(power >= 0.0)


def test_paper_hull_loss_is_the_default(container):
    system = ThrusterSystem.from_layout(container, thruster_interaction=False)
    _, frc = _functions(system)
    x = system.initial_state(alpha=np.zeros(system.n), thrust=[1e5, 1e5, 1e5, 2e5, 2e5])
    _, t_eff, _, _ = (np.array(v).ravel() for v in frc(x, [0.0, 0.0, 0.0], np.ones(system.n)))
    assert np.allclose(t_eff, 0.96 * np.array([1e5, 1e5, 1e5, 2e5, 2e5]), rtol=1e-9)


@pytest.mark.parametrize("k", [0, 3])
def test_a_failed_thruster_delivers_nothing(container, k):
    system = ThrusterSystem.from_layout(container)
    act, frc = _functions(system)
    x = system.initial_state(alpha=[0, 0, 0, 0.3, -0.4], thrust=[1e5, -5e4, 4e4, 3e5, 2e5])
    alive = np.ones(system.n)
    alive[k] = 0.0
    cmd_a, cmd_t = x[: system.n] + 0.5, np.array([2e5, 2e5, 1e5, 4e5, 4e5])
    nxt = np.array(act(x, cmd_a, cmd_t, alive)).ravel()
    assert nxt[system.n + k] == 0.0
    assert nxt[k] == x[k]                                 # a dead unit holds its angle
    tau, t_eff, power, _ = (np.array(v).ravel() for v in frc(nxt, [0.5, 0.2, 0.001], alive))
    assert t_eff[k] == 0.0 and power[k] == 0.0
    # the others' forces do not change when the dead unit's state is zeroed by hand
    y = nxt.copy()
    y[system.n + k] = 0.0
    tau_all, t_eff_all, _, _ = (np.array(v).ravel() for v in frc(y, [0.5, 0.2, 0.001], np.ones(system.n)))
    others = [i for i in range(system.n) if i != k]
    assert np.allclose(t_eff[others], t_eff_all[others], rtol=1e-12)


def test_an_unaware_allocation_keeps_commanding_the_failed_unit_which_gives_nothing(container):
    system = ThrusterSystem.from_layout(container)
    step = system.step_function(DT)                       # allocation not aware of any failure
    alive = np.ones(system.n)
    alive[3] = 0.0                                        # AZP fails
    tau = ca.SX.sym("tau", 3)
    _, t_cmd, _ = system.allocate(tau)
    commanded = np.array(ca.Function("c", [tau], [t_cmd])([3e5, 0.0, 0.0])).ravel()
    assert commanded[3] > 0.0                             # the intact allocation still uses AZP
    x = system.initial_state()
    for _ in range(100):
        x, tau_out, t_eff, power, _ = (np.array(v).ravel() for v in step([3e5, 0.0, 0.0], x, [0, 0, 0], alive))
        assert t_eff[3] == 0.0 and power[3] == 0.0 and x[system.n + 3] == 0.0


def test_turning_goes_the_way_round_that_avoids_a_sector(container):
    """AZS's DNV sector (70°–110°, towards AZP): from 60° to 120° the short way crosses it, so it turns
    the long way, never inside, and keeps delivering thrust."""
    system = ThrusterSystem.from_layout(container, azimuth_reverse=False)
    act, frc = _functions(system)
    k = system.names.index("AZS")
    sectors = owned_sectors(container)["AZS"]
    assert any(abs(math.degrees(a) - 70.0) < 1.0 and abs(math.degrees(b) - 110.0) < 1.0 for a, b, _ in sectors)
    x = system.initial_state(alpha=[0, 0, 0, 0, math.radians(60.0)], thrust=[0, 0, 0, 0, 2e5])
    cmd_a = x[: system.n].copy()
    cmd_a[k] = math.radians(120.0)
    cmd_t = np.array([0, 0, 0, 0, 2e5])
    alive = np.ones(system.n)
    first = None
    for _ in range(400):
        x = np.array(act(x, cmd_a, cmd_t, alive)).ravel()
        first = first if first is not None else _wrap(x[k] - math.radians(60.0))
        assert not _inside(x[k], sectors, alive)
        _, t_eff, _, allowed = (np.array(v).ravel() for v in frc(x, [0, 0, 0], alive))
        assert allowed[k] == 1.0 and t_eff[k] > 0.0
    assert first < 0.0                                    # it turned anticlockwise, the long way
    assert _wrap(x[k] - cmd_a[k]) == pytest.approx(0.0, abs=1e-12)
    # with AZP dead its protecting sector is not in force: the short way is taken
    alive[3] = 0.0
    y = system.initial_state(alpha=[0, 0, 0, 0, math.radians(60.0)], thrust=[0, 0, 0, 0, 2e5])
    y = np.array(act(y, cmd_a, cmd_t, alive)).ravel()
    assert _wrap(y[k] - math.radians(60.0)) > 0.0


@pytest.mark.parametrize("noise", [-1e-15, 0.0, 1e-15])
def test_a_command_onto_a_sector_edge_is_reached_the_short_way(container, noise):
    """The allocation puts a unit exactly on an edge; rounding must not send it the long way round."""
    system = ThrusterSystem.from_layout(container)
    act, frc = _functions(system)
    k = system.names.index("AZS")
    edge = min(a for a, _, _ in owned_sectors(container)["AZS"])
    x = system.initial_state(alpha=[0, 0, 0, 0, edge - 0.5], thrust=[0, 0, 0, 0, 2e5])
    cmd_a = x[: system.n].copy()
    cmd_a[k] = math.atan2(math.sin(edge), math.cos(edge)) + noise
    nxt = np.array(act(x, cmd_a, [0, 0, 0, 0, 2e5], np.ones(system.n))).ravel()
    assert _wrap(nxt[k] - x[k]) > 0.0
    for _ in range(60):
        nxt = np.array(act(nxt, cmd_a, [0, 0, 0, 0, 2e5], np.ones(system.n))).ravel()
    assert _wrap(nxt[k] - edge) == pytest.approx(0.0, abs=1e-12)
    _, t_eff, _, allowed = (np.array(v).ravel() for v in frc(nxt, [0, 0, 0], np.ones(system.n)))
    assert allowed[k] == 1.0 and t_eff[k] > 0.0


def test_inside_a_sector_in_force_no_thrust_is_delivered(drillship):
    """AZ2 (middle of the bow group) has sectors on both sides: from 0° to 180° either way crosses one, so
    it turns the short way and delivers nothing while inside; its thrust setting ramps down meanwhile."""
    system = ThrusterSystem.from_layout(drillship, azimuth_reverse=False)
    act, frc = _functions(system)
    k = system.names.index("AZ2")
    sectors = owned_sectors(drillship)["AZ2"]
    alive = np.ones(system.n)
    x = system.initial_state(thrust=[0, 4e5, 0, 0, 0, 0, 0, 0])
    cmd_a = x[: system.n].copy()
    cmd_a[k] = math.radians(170.0)
    cmd_t = np.zeros(system.n)
    cmd_t[k] = 4e5
    was_inside, previous = False, x[system.n + k]
    for _ in range(300):
        x = np.array(act(x, cmd_a, cmd_t, alive)).ravel()
        _, t_eff, _, allowed = (np.array(v).ravel() for v in frc(x, [0.3, 0.0, 0.0], alive))
        if _inside(x[k], sectors, alive):
            was_inside = True
            # nothing pushes into the sector (when the inflow makes a small ahead setting's open-water
            # thrust negative, the force points out of it and is let through)
            assert (allowed[k] == 0.0 and t_eff[k] == 0.0) or t_eff[k] < 0.0
            assert x[system.n + k] <= previous
        else:
            assert allowed[k] == 1.0 or t_eff[k] == 0.0
        previous = x[system.n + k]
    assert was_inside
    assert _wrap(x[k] - cmd_a[k]) == pytest.approx(0.0, abs=1e-12)
    assert x[system.n + k] == pytest.approx(4e5)          # ramped up again once through


def test_state_layout_and_initial_state(drillship):
    system = ThrusterSystem.from_layout(drillship)
    assert system.n == 8 and system.state_size == 16 and system.names[-1] == "BT2"
    x0 = system.initial_state()
    assert x0.shape == (16,) and np.all(x0[8:] == 0.0)
    assert x0[6] == pytest.approx(math.pi / 2) and x0[0] == 0.0


def test_a_command_behind_an_azimuth_is_met_running_astern(container):
    """The allocation's demand is delivered either way; with astern running the unit turns less than a
    quarter turn (plus the hysteresis) instead of slewing round, and its thrust is negative."""
    forward = ThrusterSystem.from_layout(container, hull_loss=1.0, thruster_interaction=False, azimuth_reverse=False)
    astern = ThrusterSystem.from_layout(container, hull_loss=1.0, thruster_interaction=False)
    tau = ca.SX.sym("tau", 3)
    a, t, info = astern.allocate(tau)
    alloc = ca.Function("alloc", [tau], [a, t])
    demand = np.array([-2e5, 0.0, 0.0])                   # astern: behind the azimuths that point ahead
    a_cmd, t_cmd = (np.array(v).ravel() for v in alloc(demand))
    results = {}
    for name, system in (("forward", forward), ("astern", astern)):
        act, frc = _functions(system)
        x, alive = system.initial_state(), np.ones(system.n)
        travel = np.zeros(system.n)
        for _ in range(400):
            new = np.array(act(x, a_cmd, t_cmd, alive)).ravel()
            travel += np.abs(_wrap(new[: system.n] - x[: system.n]))
            x = new
        tau_out = np.array(frc(x, [0.0, 0.0, 0.0], alive)[0]).ravel()
        assert np.allclose(tau_out, demand, rtol=1e-6, atol=1.0), name
        results[name] = (x, travel)
    azimuths = [k for k, th in enumerate(container.thrusters) if th.kind == "azimuth"]
    x, travel = results["astern"]
    assert all(x[astern.n + k] < 0 for k in azimuths)
    assert all(travel[k] < results["forward"][1][k] - math.radians(60) for k in azimuths)


def test_a_demand_too_small_to_steer_by_does_not_turn_the_azimuth(container):
    system = ThrusterSystem.from_layout(container)
    act, _ = _functions(system)
    k = [i for i, th in enumerate(container.thrusters) if th.kind == "azimuth"][0]
    x = system.initial_state(thrust=np.zeros(system.n))
    a_cmd, t_cmd = np.zeros(system.n), np.zeros(system.n)
    a_cmd[k], t_cmd[k] = math.radians(150.0), 0.01 * container.thrusters[k].rated()[0]
    new = np.array(act(x, a_cmd, t_cmd, np.ones(system.n))).ravel()
    assert new[k] == x[k]                                                  # holds its angle
    assert new[system.n + k] == pytest.approx(t_cmd[k] * math.cos(a_cmd[k]))  # pushes what projects on it

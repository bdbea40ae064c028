"""The thruster system as the simulator uses it: one SX step inside mapaccum, its size, its imports."""
from __future__ import annotations

import ast
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import shipid.thrusters as thrusters
from shipid.thrusters.timedomain import ThrusterSystem

NEW_MODULES = ("timedomain", "allocation_td", "four_quadrant", "interaction", "power", "sectors")
PACKAGE = Path(thrusters.__file__).resolve().parent


def _closed_loop_step(system, dt=0.1, known_failed=frozenset()):
    """x_{k+1} = step(x_k, u_k): thruster state with the demand, relative velocity and alive as inputs."""
    f = system.step_function(dt, known_failed)
    x = ca.SX.sym("x", system.state_size)
    u = ca.SX.sym("u", 6 + system.n)
    out = f(u[0:3], x, u[3:6], u[6:])
    return ca.Function("step", [x, u], [out[0], ca.vertcat(out[1], out[4])]), f


@pytest.mark.parametrize("layout_name", ["container", "drillship"])
def test_mapaccum_over_steps_equals_a_python_loop(layout_name, request):
    system = ThrusterSystem.from_layout(request.getfixturevalue(layout_name))
    step, f = _closed_loop_step(system)
    m = 150
    rng = np.random.default_rng(4)
    demand = np.repeat(rng.normal(size=(3, 5)) * [[5e5], [5e5], [3e7]], m // 5, axis=1)
    nu = np.tile([[0.4], [-0.2], [0.003]], (1, m))
    alive = np.ones((system.n, m))
    alive[1, m // 2:] = 0.0                                   # a failure halfway, unknown to the allocation
    inputs = np.vstack([demand, nu, alive])
    acc = step.mapaccum("acc", m)
    xs, outs = acc(system.initial_state(), inputs)
    x = system.initial_state()
    for k in range(m):
        x, y = step(x, inputs[:, k])
        x = np.array(x).ravel()
        assert np.allclose(np.array(xs[:, k]).ravel(), x, rtol=1e-12, atol=1e-6)
    assert np.all(np.isfinite(np.array(outs)))
    assert np.all(np.array(xs)[system.n + 1, m // 2:] == 0.0)


@pytest.mark.parametrize("layout_name, bound", [("container", 20000), ("drillship", 32000)])
def test_the_step_stays_small(layout_name, bound, request):
    """Allocation + actuation + forces in one SX Function (~2 ns per instruction when evaluated)."""
    system = ThrusterSystem.from_layout(request.getfixturevalue(layout_name))
    assert system.step_function(0.1).n_instructions() < bound
    lean = ThrusterSystem.from_layout(request.getfixturevalue(layout_name), scaling="none", passes=8)
    assert lean.step_function(0.1).n_instructions() < bound / 2


def test_new_modules_import_no_ui_and_no_higher_layers():
    banned = ("matplotlib", "shipid.cli", "shipid.report", "shipid.dp", "shipid.simulate")
    for name in NEW_MODULES:
        tree = ast.parse((PACKAGE / f"{name}.py").read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            mods = [node.module] if isinstance(node, ast.ImportFrom) and node.module else (
                [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            for mod in mods:
                assert not mod.startswith(banned), (name, mod)


def test_package_exports_the_time_domain_names_lazily():
    for name in ("ThrusterSystem", "TimeDomainAllocation", "FourQuadrant", "SMOGELI", "HullTable", "fuel_rate"):
        assert name in thrusters.__all__ and getattr(thrusters, name) is not None
    with pytest.raises(AttributeError):
        thrusters.no_such_name


def test_unknown_allocation_options_are_refused_at_once(container):
    with pytest.raises(TypeError, match="pases"):
        ThrusterSystem.from_layout(container, pases=4)
    with pytest.raises(ValueError):
        ThrusterSystem.from_layout(container, thrust_rate=0.0)

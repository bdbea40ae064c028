"""The time-domain allocation (shipid.thrusters.allocation_td): exactness, optimality, scaling, sectors,
failures — all on the numeric values of its casadi expressions."""
from __future__ import annotations

import math

import casadi as ca
import cvxpy as cp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize
from td_helpers import (allocation_function, container_layout, drillship_layout, evaluate, generalised,
                        random_directions, reference_set, scaled_norm)

from shipid.thrusters.allocation_td import TimeDomainAllocation, solve3_sym
from shipid.thrusters.sectors import allocation_arcs
from shipid.thrusters.timedomain import ThrusterSystem

LAYOUTS = {"container": lambda: container_layout(), "container_free": lambda: container_layout(True),
           "drillship": lambda: drillship_layout(), "drillship_free": lambda: drillship_layout(True)}
_FUNS: dict = {}


def _fun(name, known_failed=frozenset(), **kw):
    key = (name, frozenset(known_failed), tuple(sorted(kw.items())))
    if key not in _FUNS:
        lay = LAYOUTS[name]()
        _FUNS[key] = (lay, allocation_function(TimeDomainAllocation(lay, known_failed, **kw)))
    return _FUNS[key]


def _limits(fun, dirs, big=100.0):
    """The allocation's own limit along each direction: scale of a far-out demand × its size."""
    return evaluate(fun, dirs * big)[3].ravel() * big


def _cost(layout, thrust):
    return float(sum((f / t.rated()[0]) ** 2 for t, f in zip(layout.thrusters, thrust)))


def test_solve3_sym_inverts_a_symmetric_matrix():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(3, 3))
    m = a @ a.T + np.eye(3)
    r = rng.normal(size=3)
    x = solve3_sym([m[0, 0], m[0, 1], m[0, 2], m[1, 1], m[1, 2], m[2, 2]], list(r))
    assert np.allclose(m @ np.array(x, float), r, rtol=1e-12, atol=1e-12)


# bundled and 8-unit layouts; with the DNV sectors the attainable set is non-convex, and above ~80 % of the
# (convex-hull) limit an unlucky sector edge can cost a few % (see the allocation_td notes), so the
# sector layouts are held to exactness up to 0.8 of the limit, the convex ones up to 0.99
@pytest.mark.parametrize("name, fractions", [
    ("container", (0.2, 0.5, 0.8, 0.9)), ("container_free", (0.2, 0.5, 0.9, 0.99)),
    ("drillship", (0.2, 0.5, 0.8)), ("drillship_free", (0.2, 0.5, 0.9, 0.99)),
])
def test_a_feasible_demand_is_delivered_exactly(name, fractions):
    lay, fun = _fun(name)
    dirs = random_directions(lay, 400, seed=1)
    lim = _limits(fun, dirs)
    for frac in fractions:
        taus = dirs * (lim * frac)[:, None]
        alpha, thrust, delivered, scale, residual, util, _ = evaluate(fun, taus)
        assert np.all(scale.ravel() == 1.0)
        rel = scaled_norm(lay, delivered - taus) / scaled_norm(lay, taus)
        assert rel.max() < 1e-6, (frac, rel.max())
        # the commands themselves (not only the info output) give the demand
        for k in range(0, len(taus), 37):
            got = generalised(lay, alpha[k], thrust[k])
            assert scaled_norm(lay, got - taus[k]) < 1e-6 * scaled_norm(lay, taus[k])
        assert util.max() <= 1.0 + 1e-12


@pytest.mark.parametrize("name", ["container_free", "drillship_free"])
def test_unconstrained_optimum_matches_a_brute_force_minimiser(name):
    """No limit active: the cost Σ (T/Tmax)² equals scipy SLSQP's with the true circle constraints."""
    lay, fun = _fun(name)
    ts = lay.thrusters
    dirs = random_directions(lay, 6, seed=3)
    lim = _limits(fun, dirs)
    sizes = [t.rated()[0] for t in ts]
    cols = []
    for t in ts:
        if t.kind == "azimuth":
            cols += [(t, 0), (t, 1)]
        else:
            cols.append((t, 1 if t.kind == "tunnel" else 0))
    bmat = np.array([[1.0, 0.0, -t.y] if c == 0 else [0.0, 1.0, t.x] for t, c in cols]).T
    w = np.array([1.0 / t.rated()[0] ** 2 for t, _ in cols])
    for d, lm in zip(dirs, lim):
        tau = d * lm * 0.2
        alpha, thrust, _, _, _, util, _ = evaluate(fun, tau[None])
        assert util.max() < 1.0                                    # really no limit active
        scale = max(sizes)
        cons = [{"type": "eq", "fun": lambda f, tau=tau: (bmat @ (f * scale) - tau) / np.abs(tau).max()}]
        k = 0
        for t in ts:
            if t.kind == "azimuth":
                def circle(f, k=k, tm=t.rated()[0]):
                    return 1.0 - (f[k] ** 2 + f[k + 1] ** 2) * (scale / tm) ** 2
                cons.append({"type": "ineq", "fun": circle})
                k += 2
            else:
                cons.append({"type": "ineq", "fun": lambda f, k=k, tm=t.rated()[0]: 1.0 - (f[k] * scale / tm) ** 2})
                k += 1
        res = minimize(lambda f: float(np.sum(w * (f * scale) ** 2)), np.zeros(len(cols)), constraints=cons,
                       method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
        assert res.success
        assert _cost(lay, thrust[0]) == pytest.approx(res.fun, rel=1e-6)


@pytest.mark.parametrize("name", ["container_free", "drillship_free"])
def test_optimum_with_saturated_units_matches_a_conic_solver(name):
    """Limits active (demands near the limit): the cost equals the SOCP optimum (cvxpy, true circles)."""
    lay, fun = _fun(name)
    dirs = random_directions(lay, 10, seed=5)
    lim = _limits(fun, dirs)
    checked = 0
    for d, lm in zip(dirs, lim):
        tau = d * lm * 0.97
        _, thrust, _, _, _, util, _ = evaluate(fun, tau[None])
        if util.max() < 1.0 - 1e-9:
            continue                                              # nothing saturated: not this test
        checked += 1
        fref = max(t.rated()[0] for t in lay.thrusters)
        length = max(abs(t.x) for t in lay.thrusters)
        u = {t.name: cp.Variable(2 if t.kind == "azimuth" else 1) for t in lay.thrusters}
        force = [0, 0, 0]
        cons, cost = [], 0
        for t in lay.thrusters:
            fwd, rev = t.rated()
            v = u[t.name]
            cost = cost + cp.sum_squares(v)
            s = fwd / fref                                        # force in units of fref
            if t.kind == "azimuth":
                cons.append(cp.norm(v, 2) <= 1)
                fx, fy = s * v[0], s * v[1]
            else:
                cons += [v <= 1, v >= -rev / fwd]
                fx, fy = (0, s * v[0]) if t.kind == "tunnel" else (s * v[0], 0)
            force = [force[0] + fx, force[1] + fy, force[2] + (t.x * fy - t.y * fx) / length]
        cons += [force[0] == tau[0] / fref, force[1] == tau[1] / fref, force[2] == tau[2] / (fref * length)]
        prob = cp.Problem(cp.Minimize(cost), cons)
        prob.solve(solver="CLARABEL")
        assert _cost(lay, thrust[0]) == pytest.approx(prob.value, rel=1e-5)
    assert checked >= 3


@pytest.mark.parametrize("name", ["container_free", "drillship_free"])
def test_an_infeasible_demand_is_scaled_with_its_direction_kept(name):
    lay, fun = _fun(name)
    dirs = random_directions(lay, 300, seed=11)
    exact, _, _ = reference_set(lay, n_seg=128).limit(np.zeros_like(dirs), dirs, s_max=1e9)
    for over in (1.05, 2.0, 10.0):
        taus = dirs * (exact * over)[:, None]
        alpha, thrust, delivered, scale, _, util, _ = evaluate(fun, taus)
        cos = (np.einsum("ij,ij->i", delivered * [1, 1, 1e-2], taus * [1, 1, 1e-2])
               / np.linalg.norm(delivered * [1, 1, 1e-2], axis=1) / np.linalg.norm(taus * [1, 1, 1e-2], axis=1))
        assert cos.min() > 0.9999
        assert util.max() <= 1.0 + 1e-12
        for t, k in zip(lay.thrusters, range(len(lay.thrusters))):
            fwd, rev = t.rated()
            assert np.all(thrust[:, k] <= fwd * (1 + 1e-12)) and np.all(thrust[:, k] >= -rev * (1 + 1e-12))
        # delivered = scale·demand, and scale is the limit within the polygons' conservatism
        reached = np.einsum("ij,ij->i", delivered * [1, 1, 1e-2], dirs * [1, 1, 1e-2]) / np.einsum(
            "ij,ij->i", dirs * [1, 1, 1e-2], dirs * [1, 1, 1e-2]) / exact
        assert np.all(reached <= 1.0 + 2e-3)
        assert np.all(reached >= 0.95)
        assert np.allclose(scale.ravel() * over, reached, rtol=1e-6)


def test_with_dnv_sectors_infeasible_demands_stay_within_limits_and_mostly_keep_direction(container):
    """Non-convex set (the bundled layout's DNV sectors): limits always hold; the direction is kept for
    nearly all demands (a sector edge chosen by the paper's nearest-edge rule can miss)."""
    lay, fun = _fun("container")
    dirs = random_directions(lay, 500, seed=13)
    lim = _limits(fun, dirs)
    alpha, thrust, delivered, scale, residual, util, _ = evaluate(fun, dirs * (lim * 3.0)[:, None])
    assert util.max() <= 1.0 + 1e-12
    cos = np.einsum("ij,ij->i", delivered * [1, 1, 1e-2], dirs * [1, 1, 1e-2]) / (
        np.linalg.norm(delivered * [1, 1, 1e-2], axis=1) * np.linalg.norm(dirs * [1, 1, 1e-2], axis=1))
    assert np.mean(cos > 0.9999) >= 0.97
    assert np.all(scale <= 1.0)
    # the residual output flags every miss
    assert np.all(residual.ravel()[cos < 0.9999] > 1e-6)


def _inside(alpha, arcs, tol=1e-9):
    for a, b in arcs:
        off = (alpha - a) % (2 * math.pi)
        if tol < off < (b - a) - tol:
            return True
    return False


@pytest.mark.parametrize("name", ["container", "drillship"])
@settings(max_examples=60, deadline=None)
@given(x=st.floats(-3.0, 3.0), y=st.floats(-3.0, 3.0), n=st.floats(-3.0, 3.0), size=st.floats(0.01, 4.0))
def test_commanded_directions_never_point_into_a_forbidden_sector(name, x, y, n, size):
    lay, fun = _fun(name)
    arcs = allocation_arcs(lay)
    length = max(abs(t.x) for t in lay.thrusters)
    tau = np.array([x, y, n * length]) * 1e6 * size / max(math.hypot(math.hypot(x, y), n), 1e-3)
    alpha, thrust, *_ = evaluate(fun, tau[None])
    for k, t in enumerate(lay.thrusters):
        if t.kind == "azimuth" and thrust[0, k] > 1e-6 * t.rated()[0]:
            assert not _inside(alpha[0, k], arcs[t.name]), (t.name, math.degrees(alpha[0, k]))


@pytest.mark.parametrize("name, failed", [("container", {"AZP"}), ("container", {"BT1", "BT2"}),
                                          ("drillship", {"AZ2"}), ("drillship", {"AZ4", "AZ5", "AZ6"})])
def test_an_allocation_aware_of_a_failure_does_not_use_the_failed_units(name, failed):
    lay, fun = _fun(name, frozenset(failed))
    idx = [k for k, t in enumerate(lay.thrusters) if t.name in failed]
    dirs = random_directions(lay, 200, seed=17)
    lim = _limits(fun, dirs)
    taus = dirs * (lim * 0.5)[:, None]
    alpha, thrust, delivered, scale, *_ = evaluate(fun, taus)
    assert np.all(thrust[:, idx] == 0.0)
    assert np.all(scale == 1.0)
    rel = scaled_norm(lay, delivered - taus) / scaled_norm(lay, taus)
    assert rel.max() < 1e-6
    # and the failure case's limits are inside the intact ones
    _, fun_intact = _fun(name)
    assert np.all(lim <= _limits(fun_intact, dirs) * (1 + 1e-9))


def test_a_dof_no_working_unit_can_act_on_gives_finite_commands(container):
    """Only the stern tunnel left: no surge at all; the surge share is dropped, nothing is NaN."""
    failed = frozenset(t.name for t in container.thrusters if t.name != "ST1")
    lay, fun = _fun("container", failed)
    alpha, thrust, delivered, scale, residual, util, _ = evaluate(fun, np.array([[3e5, 1e5, -5e6], [1e5, 0, 0]]))
    assert np.all(np.isfinite(thrust)) and np.all(np.isfinite(alpha)) and np.all(np.isfinite(delivered))
    others = [k for k, t in enumerate(lay.thrusters) if t.name != "ST1"]
    assert np.all(thrust[:, others] == 0.0)
    assert abs(delivered[1]).max() < 1e-6                          # pure surge: nothing to give
    # the sway/yaw part it can act on: ST1's column (0, 1, x) — what it gives lies along it
    x_st = next(t.x for t in lay.thrusters if t.name == "ST1")
    assert delivered[0, 0] == 0.0 and delivered[0, 2] == pytest.approx(x_st * delivered[0, 1])
    assert util.max() <= 1.0 + 1e-12


def test_the_papers_redistribution_mode_is_exact_too(container_free):
    """tangent=False (saturated units held at their limits, the rest re-solved) is slower but exact."""
    lay, fun = _fun("container_free", passes=24, tangent=False)
    dirs = random_directions(lay, 200, seed=19)
    lim = _limits(fun, dirs)
    taus = dirs * (lim * 0.6)[:, None]
    _, _, delivered, *_ = evaluate(fun, taus)
    assert (scaled_norm(lay, delivered - taus) / scaled_norm(lay, taus)).max() < 1e-6


def test_system_allocate_matches_the_allocation_and_caches_cases(container):
    system = ThrusterSystem.from_layout(container)
    assert system.allocation(frozenset({"AZP"})) is system.allocation({"AZP"})
    tau = ca.SX.sym("tau", 3)
    a1, t1, _ = system.allocate(tau)
    f1 = ca.Function("f", [tau], [a1, t1])
    _, fun = _fun("container")
    demand = np.array([2e5, -1e5, 4e6])
    assert np.allclose(np.array(f1(demand)[1]).ravel(), evaluate(fun, demand[None])[1].ravel())
    with pytest.raises(ValueError):
        system.allocation({"NOPE"})


def test_thrust_biasing_keeps_the_bias_and_still_delivers_the_demand(container):
    system = ThrusterSystem.from_layout(container, azimuth_bias=0.1)
    # default directions: towards the azimuths' centroid — the two aft units push towards each other
    assert math.degrees(system.bias_directions["AZP"]) == pytest.approx(90.0)
    assert math.degrees(system.bias_directions["AZS"]) == pytest.approx(-90.0)
    fun = allocation_function(system)
    alpha, thrust, delivered, scale, *_ = evaluate(fun, np.zeros((1, 3)))
    k = [system.names.index("AZP"), system.names.index("AZS")]
    rated = container.thrusters[k[0]].rated()[0]
    assert np.allclose(thrust[0, k], 0.1 * rated, rtol=1e-9)       # the bias cancels: nothing else runs
    assert np.allclose(np.degrees(alpha[0, k]), [90.0, -90.0])
    assert np.abs(delivered).max() < 1e-6 * rated
    dirs = random_directions(container, 200, seed=23)
    _, plain = _fun("container")
    taus = dirs * (_limits(plain, dirs) * 0.5)[:, None]
    _, _, delivered, scale, _, util, _ = evaluate(fun, taus)
    assert np.all(scale == 1.0) and util.max() <= 1.0 + 1e-12
    assert (scaled_norm(container, delivered - taus) / scaled_norm(container, taus)).max() < 1e-6


def test_bias_directions_avoid_sectors_and_are_checked(container):
    system = ThrusterSystem.from_layout(container, azimuth_bias=0.05, bias_directions_deg={"AZS": 95.0})
    # 95° is inside AZS's DNV sector (70°–110°, protecting AZP): moved to the nearer edge, 110°
    assert math.degrees(system.bias_directions["AZS"]) == pytest.approx(110.0, abs=0.5)
    assert "AZP" not in system.bias_directions
    with pytest.raises(ValueError):
        ThrusterSystem.from_layout(container, azimuth_bias=0.05, bias_directions_deg={"BT1": 0.0})
    with pytest.raises(ValueError):
        ThrusterSystem.from_layout(container, azimuth_bias=1.5)

"""The sign-constrained least squares: the same optimum from every solver, the exact KKT point
(cross-checked by scipy's bounded least squares and by brute force over active sets), never
"unbounded", solver failures as typed errors."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import lsq_linear

from shipid.errors import FitError
from shipid.identify import ConstrainedLS, conic_solvers, fit_model
from shipid.identify.estimators import solve_bounded_ls
from shipid.models import model_for_campaign

SOLVERS = conic_solvers()


def _random_problem(seed, q=6, n=40, condition=1.0):
    """A scaled least-squares problem (unit-diagonal G, as the estimators see it) with sign bounds
    that the unconstrained optimum violates."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, q)) @ np.diag(np.logspace(0, -np.log10(condition), q)) @ rng.normal(size=(q, q))
    y = rng.normal(size=n) * 3.0
    s = np.linalg.norm(A, axis=0)
    A = A / s
    G, b = A.T @ A, A.T @ y
    x_ols = np.linalg.solve(G, b)
    # bound every other parameter on the side its OLS value is not on: those constraints bind
    lower = np.full(q, -np.inf)
    upper = np.full(q, np.inf)
    for j in range(0, q, 2):
        if x_ols[j] > 0:
            upper[j] = 0.0
        else:
            lower[j] = 0.0
    upper[1] = x_ols[1] - 0.5 * abs(x_ols[1]) - 0.1  # a bound that is not at zero
    return A, y, G, b, lower, upper


def _brute_force(G, b, lower, upper):
    """The optimum by enumeration of every active set: the feasible KKT point of least objective."""
    q = len(b)
    best, best_value = None, np.inf
    bounded = [j for j in range(q) if np.isfinite(lower[j]) or np.isfinite(upper[j])]
    for k in range(len(bounded) + 1):
        for held in itertools.combinations(bounded, k):
            for side in itertools.product(*[[v for v in (lower[j], upper[j]) if np.isfinite(v)] for j in held]):
                x = np.zeros(q)
                x[list(held)] = side
                free = [j for j in range(q) if j not in held]
                if free:
                    x[free] = np.linalg.solve(G[np.ix_(free, free)], b[free] - G[np.ix_(free, list(held))] @ x[list(held)])
                if np.all(x >= lower - 1e-12) and np.all(x <= upper + 1e-12):
                    value = 0.5 * x @ G @ x - b @ x
                    if value < best_value:
                        best, best_value = x, value
    return best


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000))
def test_bounded_optimum_is_the_exact_kkt_point(seed):
    A, y, G, b, lower, upper = _random_problem(seed)
    x, status = solve_bounded_ls(G, b, lower, upper)
    assert status == "optimal"
    reference = lsq_linear(A, y, bounds=(lower, upper), method="bvls", tol=1e-14).x
    brute = _brute_force(G, b, lower, upper)
    scale = np.abs(brute).max()
    assert np.abs(x - brute).max() <= 1e-9 * scale
    assert np.abs(reference - brute).max() <= 1e-7 * scale
    # KKT: the gradient of ½xᵀGx − bᵀx vanishes on the free parameters and pushes outwards on the held ones
    g = G @ x - b
    free = (x > lower) & (x < upper)
    assert np.abs(g[free]).max(initial=0.0) <= 1e-9 * np.abs(b).max()
    assert np.all(g[x == lower] >= -1e-9 * np.abs(b).max()) and np.all(g[x == upper] <= 1e-9 * np.abs(b).max())
    assert not free.all()  # the bounds do bind


@pytest.mark.parametrize("solver", SOLVERS)
def test_every_solver_gives_the_same_optimum_and_never_unbounded(solver):
    # full rank but ill-conditioned (condition number of G ~1e8): the plain quadratic form of this problem
    # is where a solver could see a direction of descent that is rounding
    A, y, G, b, lower, upper = _random_problem(3, q=8, condition=1e4)
    brute = _brute_force(G, b, lower, upper)
    x, status = solve_bounded_ls(G, b, lower, upper, solver=solver)
    assert status == "optimal"
    assert np.abs(x - brute).max() <= 1e-6 * np.abs(brute).max()


@pytest.fixture(scope="module")
def container_constrained(container_campaign):
    model = model_for_campaign("lagrangian", container_campaign)
    estimator = ConstrainedLS()
    result = fit_model(container_campaign, model, estimator)
    return result, estimator


def test_constrained_fit_of_the_container_campaign_is_solver_independent(container_constrained):
    result, clarabel = container_constrained
    problem = clarabel.solved_problem
    assert clarabel.settings()["solver"] is None and clarabel.status_ == "optimal"  # Clarabel by default
    assert clarabel.active_, "the test needs active constraints"
    assert len(SOLVERS) >= 2, SOLVERS
    reference = problem.theta(clarabel.coef_)
    for solver in SOLVERS[1:]:
        other = ConstrainedLS(solver=solver).fit(problem)
        assert other.status_ == "optimal"
        theta = problem.theta(other.coef_)
        assert other.active_ == clarabel.active_, solver
        # coefficient by coefficient, relative to its size (or to the largest at its unit when it is 0)
        for i, name in enumerate(problem.pmap.names):
            assert abs(theta[i] - reference[i]) <= 1e-6 * abs(reference[i]) + 1e-12 * np.abs(reference).max(), (solver, name)


def test_container_constraints_hold_and_are_reported(container_constrained):
    result, estimator = container_constrained
    signs = {t.name: t.sign for t in result.model.terms}
    for name, c in result.coefficients.items():
        if c.status in ("fitted", "at bound") and signs[name]:
            assert c.value * signs[name] >= 0.0, name
    assert {n for n, c in result.coefficients.items() if c.status == "at bound"} == set(estimator.active_)
    assert any("held at a bound" in n for n in result.diagnostics["notes"])


def test_a_bound_that_binds_is_met_exactly_with_a_lower_rss(lagrangian_clean):
    campaign, model, truth = lagrangian_clean
    bound = abs(truth["Yauv"]) * 2
    loose = fit_model(campaign, model, ConstrainedLS(bounds={"Yauv": (bound * 0.1, None)}))
    tight_estimator = ConstrainedLS(bounds={"Yauv": (bound, None)})
    tight = fit_model(campaign, model, tight_estimator)
    assert tight.coefficients["Yauv"].value == pytest.approx(bound, rel=1e-12)
    assert tight.coefficients["Yauv"].status == "at bound" and "Yauv" in tight_estimator.active_
    assert tight.metrics["Y"]["r2"] < loose.metrics["Y"]["r2"]


def test_unknown_solver_and_solver_failure_are_fit_errors(monkeypatch):
    A, y, G, b, lower, upper = _random_problem(1)
    with pytest.raises(FitError, match="solver NOSUCH is not available.*CLARABEL"):
        solve_bounded_ls(G, b, lower, upper, solver="nosuch")
    import cvxpy as cp

    def ends_infeasible(self, *args, **kwargs):
        self._status = "infeasible_inaccurate"
        return None

    monkeypatch.setattr(cp.Problem, "solve", ends_infeasible)
    monkeypatch.setattr(cp.Problem, "status", property(lambda self: self._status))
    with pytest.raises(FitError, match="'infeasible_inaccurate' with the solver CLARABEL"):
        solve_bounded_ls(G, b, lower, upper)

    def raises(self, *args, **kwargs):
        raise cp.error.SolverError("numerical trouble")

    monkeypatch.setattr(cp.Problem, "solve", raises)
    with pytest.raises(FitError, match="solver CLARABEL failed: numerical trouble"):
        solve_bounded_ls(G, b, lower, upper)


def test_unconstrained_optimum_inside_the_bounds_calls_no_solver(monkeypatch):
    A, y, G, b, lower, upper = _random_problem(2)
    x_ols = np.linalg.solve(G, b)
    import cvxpy as cp

    monkeypatch.setattr(cp.Problem, "solve", lambda *a, **k: pytest.fail("solver called"))
    x, status = solve_bounded_ls(G, b, x_ols - 1.0, x_ols + 1.0)
    assert status == "unconstrained" and np.allclose(x, x_ols, rtol=1e-12)

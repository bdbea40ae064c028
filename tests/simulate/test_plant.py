"""The time-domain plant built from a vessel file: equations, current, mass-matrix checks, integrator order."""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from shipid.errors import VesselFileError
from shipid.simulate import Plant, current_velocity_earth, rk4_step
from shipid.vessel import load_vessel

MODELS = Path(__file__).resolve().parents[2] / "models"


@pytest.fixture(scope="module")
def container():
    return load_vessel(MODELS / "container_son_nomoto_lagrangian.vessel.json")


@pytest.fixture(scope="module")
def plant(container):
    return Plant(container)


def test_state_layout_follows_the_vessel_dofs(container):
    assert Plant(container).state_names == ("u", "v", "p", "r", "x", "y", "phi", "psi")
    assert Plant(container, roll=False).state_names == ("u", "v", "r", "x", "y", "psi")
    mariner = load_vessel(MODELS / "mariner_lagrangian.vessel.json")
    assert Plant(mariner).ndof == 3


def test_at_rest_in_still_water_nothing_moves(plant):
    xdot = plant.updfcn(0.0, plant.state(psi=0.7), None)
    assert np.allclose(xdot, 0.0, atol=1e-12)


def test_external_force_accelerates_through_the_mass_matrix(plant):
    tau = np.array([1e5, 0.0, 0.0, 0.0, 0.0, 0.0])
    xdot = plant.updfcn(0.0, plant.state(), tau)
    assert xdot[0] == pytest.approx(1e5 / plant.M[0, 0], rel=1e-12)


def test_hull_in_a_current_feels_the_relative_flow(plant):
    """Held still in a current from the bow = moving ahead through still water at that speed (r = 0:
    the rigid-body Coriolis terms vanish in both cases), in every heading."""
    for psi in (0.0, 0.9, -2.0):
        vc = 0.8
        current = current_velocity_earth(vc, psi)          # from straight ahead of a ship heading psi
        held = plant.updfcn(0.0, plant.state(psi=psi), None, current)
        moving = plant.updfcn(0.0, plant.state(u=vc, psi=psi), None)
        assert np.allclose(held[:4], moving[:4], rtol=1e-10, atol=1e-12)
        # the held hull does not move in the earth frame, the moving one does
        assert np.allclose(held[4:6], 0.0) and moving[4] ** 2 + moving[5] ** 2 == pytest.approx(vc**2)


def test_a_mass_matrix_that_is_not_positive_definite_is_refused(container):
    bad = copy.deepcopy(container)
    bad.coefficients["Yvdot"]["value"] = 5.0 * bad.particulars.mass   # added mass of the wrong sign
    with pytest.raises(VesselFileError, match="not positive definite.*sway"):
        Plant(bad, source="bad.vessel.json")


def test_rk4_is_fourth_order(plant):
    f = plant.function()
    x0 = plant.state(u=1.0, v=0.3, r=0.01, p=0.01)
    u = np.zeros(6)
    p = np.array([0.2, -0.1])

    def run(dt, n):
        x = x0
        for _ in range(n):
            x = np.asarray(rk4_step(lambda a, b, c: np.asarray(f(a, b, c)).ravel(), x, u, p, dt)).ravel()
        return x

    ref = run(0.05, 400)
    e1 = np.abs(run(2.0, 10) - ref).max()
    e2 = np.abs(run(1.0, 20) - ref).max()
    assert 10.0 < e1 / e2 < 24.0


@settings(max_examples=25, deadline=None)
@given(u=st.floats(-1.0, 1.0), v=st.floats(-1.0, 1.0), r=st.floats(-0.005, 0.005))
def test_coasting_in_still_water_loses_kinetic_energy(plant, u, v, r):
    """With no external force the hull's forces dissipate: d/dt (½ νᵀ M ν) ≤ 0 at DP speeds."""
    x = plant.state(u=u, v=v, r=r)
    nu = x[:4]
    nudot = plant.updfcn(0.0, x, None)[:4]
    M = 0.5 * (plant.M + plant.M.T)
    assert nu @ M @ nudot <= 1e-9 * max(1.0, abs(nu @ M @ nu))

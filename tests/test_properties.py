"""Physics as property tests: prime round trip, port/starboard symmetry, zero motion, no work by
Coriolis forces, dissipation of the fitted Lagrangian damping."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shipid.kinetics import added_mass_matrix, inertial_force, rigid_body_inertia_matrix
from shipid.units import PrimeSystem

finite = st.floats(-1e3, 1e3, allow_nan=False)
kinds = st.sampled_from(["velocity", "angular_velocity", "acceleration", "angular_acceleration", "force", "moment",
                         "mass", "inertia", "time", "length", "angle"])


@given(value=finite, kind=kinds, L=st.floats(0.5, 400), U=st.floats(0.05, 20), rho=st.floats(990, 1030))
def test_prime_round_trip(value, kind, L, U, rho):
    ps = PrimeSystem(L, rho)
    back = ps.from_prime(ps.to_prime(value, kind, U), kind, U)
    assert back == pytest.approx(value, rel=1e-12, abs=1e-12)


@given(value=st.floats(0.1, 10), U=st.floats(0.1, 10))
def test_prime_force_scale(value, U):
    ps = PrimeSystem(10.0, 1000.0)
    assert ps.to_prime(value, "force", U) == pytest.approx(value / (0.5 * 1000 * U**2 * 100))


state = st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-1, 1), st.floats(-1, 1))


@settings(max_examples=60, deadline=None)
@given(nu=state, m=st.floats(1, 100), mx=st.floats(0, 10), my=st.floats(1, 50), Iz=st.floats(1, 100),
       Ix=st.floats(0.5, 20), xg=st.floats(-1, 1), zg=st.floats(-1, 1), c=st.floats(-5, 5))
def test_coriolis_forces_do_no_work(nu, m, mx, my, Iz, Ix, xg, zg, c):
    """νᵀ C(ν) ν = 0 for rigid body and added mass alike (Kirchhoff's C is skew in this sense)."""
    u, v, p, r = (np.array([x]) for x in nu)
    zero = np.zeros(1)
    for M in (rigid_body_inertia_matrix(m, Ix, Iz, xg, zg),
              added_mass_matrix({"Xudot": -mx, "Yvdot": -my, "Yrdot": c, "Nrdot": -Iz, "Kpdot": -Ix, "Ypdot": 0.1 * c})):
        X, Y, K, N = inertial_force(M, u, v, p, r, zero, zero, zero, zero)
        power = u * X + v * Y + p * K + r * N
        scale = max(1.0, float(np.abs(M).max())) * (1 + sum(x * x for x in nu))
        assert abs(power[0]) <= 1e-9 * scale


def test_kirchhoff_matches_fossen_three_dof():
    """The 3-DOF added-mass Coriolis terms of Fossen (2011, eq. 6.47) written out by hand."""
    Xud, Yvd, Yrd, Nrd = -10.0, -40.0, -3.0, -90.0
    M = added_mass_matrix({"Xudot": Xud, "Yvdot": Yvd, "Yrdot": Yrd, "Nrdot": Nrd})
    u, v, r = np.array([2.0]), np.array([0.3]), np.array([0.05])
    zero = np.zeros(1)
    X, Y, K, N = inertial_force(M, u, v, zero, r, zero, zero, zero, zero)
    tau_A = -np.array([X[0], Y[0], N[0]])
    C_A = np.array([[0, 0, Yvd * v[0] + Yrd * r[0]], [0, 0, -Xud * u[0]], [-Yvd * v[0] - Yrd * r[0], Xud * u[0], 0]])
    expected = -C_A @ np.array([u[0], v[0], r[0]])
    assert np.allclose(tau_A, expected)


def _mirror(nu, phi, delta):
    u, v, p, r = nu.T
    return np.column_stack([u, -v, -p, -r]), -phi, -delta


@pytest.fixture(scope="module")
def fitted_vessels(container_campaign):
    from shipid.identify import fit_model
    from shipid.models import model_for_campaign

    return {kind: fit_model(container_campaign, model_for_campaign(kind, container_campaign)).to_vessel()
            for kind in ("lagrangian", "abkowitz")}


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10**6))
def test_port_starboard_symmetry(fitted_vessels, seed):
    rng = np.random.default_rng(seed)
    nu = np.column_stack([rng.uniform(3, 9, 20), rng.uniform(-1.5, 1.5, 20), rng.uniform(-0.05, 0.05, 20), rng.uniform(-0.03, 0.03, 20)])
    phi, delta = rng.uniform(-0.2, 0.2, 20), rng.uniform(-0.17, 0.17, 20)
    nudot = rng.normal(scale=0.01, size=(20, 4))
    for vessel in fitted_vessels.values():
        f = vessel.forces(nu, phi=phi, delta=delta, nudot=nudot, thrust=1e5)
        mnu, mphi, mdelta = _mirror(nu, phi, delta)
        mdot = nudot * np.array([1, -1, -1, -1])
        g = vessel.forces(mnu, phi=mphi, delta=mdelta, nudot=mdot, thrust=1e5)
        scale = np.abs(f).max(axis=0) + 1.0
        assert np.allclose(g[:, 0], f[:, 0], atol=1e-9 * scale[0])
        assert np.allclose(g[:, 1:], -f[:, 1:], atol=1e-9 * scale[1:].max())


def test_zero_motion_gives_zero_force(fitted_vessels):
    lag = fitted_vessels["lagrangian"]
    assert lag.valid_at_low_speed
    assert np.all(lag.forces(np.zeros((1, 4))) == 0.0)
    assert not fitted_vessels["abkowitz"].valid_at_low_speed


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10**6))
def test_fitted_lagrangian_damping_dissipates(fitted_vessels, seed):
    """With no acceleration, heel, rudder or thrust, the power of the hydrodynamic force is −νᵀD(ν)ν ≤ 0
    (the Coriolis part does no work) everywhere in the validity envelope, and at low speed."""
    vessel = fitted_vessels["lagrangian"]
    env = vessel.envelope
    rng = np.random.default_rng(seed)
    n = 200
    U = rng.uniform(env["U"][0], env["U"][1], n)
    vp = rng.uniform(*env["v_prime"], n)
    rp = rng.uniform(*env["r_prime"], n)
    p = rng.uniform(*env["p"], n)
    L = vessel.particulars.L
    v = vp * U
    u = np.sqrt(np.clip(U**2 - v**2, 0.0, None))
    nu = np.column_stack([u, v, p, rp * U / L])
    # DP speeds, roll rates included: at U → 0 only the low-speed drag and the roll damping remain
    low = np.column_stack([rng.uniform(-0.3, 0.3, n), rng.uniform(-0.3, 0.3, n), rng.uniform(-0.3, 0.3, n),
                           rng.uniform(-0.002, 0.002, n)])
    for states in (nu, low):
        f = vessel.forces(states)
        power = np.einsum("ij,ij->i", states, f)
        assert np.all(power <= 1e-9 * np.abs(f).max())


def test_beam_and_astern_flow_give_physical_surge_loads(fitted_vessels):
    """DP current loads from the Lagrangian model: no surge force in a pure beam flow, and surge drag
    along the flow (opposing the hull's motion through the water) from ahead and from astern."""
    lag = fitted_vessels["lagrangian"]
    for speed in (0.25, 0.5, 1.0, 1.5):
        beam = lag.forces(np.array([0.0, speed, 0.0, 0.0]))
        assert abs(beam[0]) <= 1e-9 * abs(beam[1])
        for angle in np.radians([0.0, 30.0, 60.0, 120.0, 150.0, 180.0]):
            u = speed * np.cos(angle)
            x = lag.forces(np.array([u, speed * np.sin(angle), 0.0, 0.0]))[0]
            assert np.sign(x) == -np.sign(u)

"""The semi-submersible rig: its campaign (datasets/semisub_rig), the vessel file identified from it
(models/semisub_rig_lagrangian.vessel.json, what the AHP-K study reads) and the generator that made the
campaign (datasets/generate.py, ``SemiSubmersible``).

The identified model is held against the generator's coefficients: added masses, the linear damping at
rest and the quadratic drag at 1 m/s in surge, sway and yaw, and the free motion of the rig (velocity
decays and a moored offset decay) integrated with the vessel file and with the generator's equations.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from manoeuvre_helpers import generator  # the dataset generator, loaded once

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "datasets" / "semisub_rig"
BUNDLED = ROOT / "models" / "semisub_rig_lagrangian.vessel.json"




@pytest.fixture(scope="module")
def rig():
    return generator().SemiSubmersible()


@pytest.fixture(scope="module")
def campaign():
    from shipid.data import read_campaign

    return read_campaign(CAMPAIGN)


@pytest.fixture(scope="module")
def vessel():
    from shipid.vessel import load_vessel

    return load_vessel(BUNDLED)


@pytest.fixture(scope="module")
def plant(vessel):
    from shipid.simulate import Plant

    return Plant(vessel, source=BUNDLED)


# --- the campaign ------------------------------------------------------------------------------------
def test_campaign_reads_and_is_what_the_generator_makes(campaign, rig, tmp_path):
    gen = generator()
    assert campaign.dofs == ("X", "Y", "N")
    assert len(campaign.runs) == len(gen.semisub_test_matrix())
    assert {"resistance", "static_drift", "pure_sway", "pure_yaw", "rotating_arm", "other"} == set(campaign.runs["test_type"])
    part = campaign.particulars
    assert (part.L, part.B, part.T) == (104.5, 65.0, 17.75)          # COSL Pioneer
    assert part.mass == pytest.approx(rig.mass) and part.mass > 36.0e6  # "more than 36 000 t"
    assert part.Iz == pytest.approx(rig.Iz)
    # the bundled files are the generator's output, byte for byte
    vessel, runs, ts, _ = gen.semisub_campaign(seed=1)
    gen.write_campaign(tmp_path, gen.SEMISUB_NAME, vessel, runs, ts)
    for name in ("vessel.json", "runs.csv", "timeseries.csv"):
        assert (tmp_path / gen.SEMISUB_NAME / name).read_bytes() == (CAMPAIGN / name).read_bytes(), name


def test_bundled_vessel_file_is_the_fit_of_this_campaign(campaign, vessel):
    data = vessel.to_dict()
    assert data["provenance"]["campaign"]["content_hash"] == campaign.content_hash
    assert data["provenance"]["estimator"]["estimator"] == "nonlinear"
    assert vessel.valid_at_low_speed and data["model"]["options"]["low_speed"] == "fit"
    assert vessel.dofs == ("X", "Y", "N")
    for dof in ("X", "Y", "N"):
        assert data["fit"]["metrics"][dof]["r2"] > 0.99, dof


# --- coefficient recovery ------------------------------------------------------------------------------
def test_added_masses_within_one_percent(plant, rig):
    """Diagonal added masses within 1 % (the fit gives 0.002 %, 0.55 %, 0.24 %); the couplings the
    symmetric rig does not have stay below 0.2 % of the diagonal."""
    A = np.diag(plant.M_A)[[0, 1, 3]]
    np.testing.assert_allclose(A, rig.A, rtol=0.01)
    M = plant.horizontal_mass
    assert abs(M[1, 2]) < 2e-3 * np.sqrt(M[1, 1] * M[2, 2])
    assert np.linalg.eigvalsh(0.5 * (M + M.T)).min() > 0


def test_linear_damping_at_rest_within_three_percent(plant, rig):
    """D = −∂τ/∂ν at rest against the generator's D (from the MSS time constants): within 3 % in each DOF
    (the fit gives 0.03 %, 0.9 %, 0.07 %), no couplings."""
    D = plant.linear_damping()
    np.testing.assert_allclose(np.diag(D), np.diag(rig.D), rtol=0.03)
    assert np.abs(D - np.diag(np.diag(D))).max() <= 1e-9 * np.abs(D).max()


@pytest.mark.parametrize("dof", [0, 1, 2], ids=["surge", "sway", "yaw"])
def test_quadratic_drag_at_one_metre_per_second(vessel, plant, rig, dof):
    """The drag beyond the linear term at 1 m/s (surge, sway) and at the yaw rate that moves the pontoon
    ends at 1 m/s (r = 2/L), within 3 % (the fit gives 0.05 %, 0.4 %, 0.07 %); the total damping force
    within 2 % over the campaign's range of speeds."""
    D0 = np.diag(plant.linear_damping())
    ref = np.array([1.0, 1.0, 2.0 / rig.L])
    index4 = (0, 1, 3)

    def model_force(x):
        nu = np.zeros(4)
        nu[index4[dof]] = x
        return -float(vessel.forces(nu)[index4[dof]])

    quadratic = model_force(ref[dof]) - D0[dof] * ref[dof]
    assert quadratic == pytest.approx(rig.Dq[dof, dof] * ref[dof] ** 2, rel=0.03)
    for x in np.array([0.02, 0.1, 0.3, 0.6, 1.0, 1.5]) * ref[dof]:
        truth = rig.D[dof, dof] * x + rig.Dq[dof, dof] * x * abs(x)
        assert model_force(x) == pytest.approx(truth, rel=0.02), x
        assert model_force(-x) == pytest.approx(-truth, rel=0.02), -x


# --- free motion -----------------------------------------------------------------------------------------
def _rk4(f, x, dt, n):
    out = [x]
    for _ in range(n):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x)
    return np.array(out)


def _generator_rhs(rig, stiffness=None):
    """ẋ of the generator's rig, x = [u, v, r, x_n, y_n, ψ] (the Plant's 3-DOF state), with an optional
    linear spring (N/m, N/m, N m/rad) pulling it back to the origin in the earth frame."""

    def f(x):
        u, v, r, _, _, psi = x
        c, s = np.cos(psi), np.sin(psi)
        tau = None if stiffness is None else _spring(x, stiffness)[[0, 1, 3]][None, :]
        nudot = rig.accelerations(np.array([[u, v, r]]), tau)[0]
        return np.array([*nudot, u * c - v * s, u * s + v * c, r])

    return f


def _spring(x, stiffness):
    """Body-frame [X, Y, K, N] of a spring on the earth-frame offset (x_n, y_n, ψ)."""
    _, _, _, xn, yn, psi = x
    c, s = np.cos(psi), np.sin(psi)
    fx, fy = -stiffness[0] * xn, -stiffness[1] * yn
    return np.array([c * fx + s * fy, -s * fx + c * fy, 0.0, -stiffness[2] * psi])


def _plant_rhs(plant, stiffness=None):
    function = plant.function()

    def f(x):
        u = np.zeros(6)
        if stiffness is not None:
            u[:4] = _spring(x, stiffness)
        return np.asarray(function(x, u, np.zeros(2))).ravel()

    return f


def _e_folding_time(t, x):
    """First time (s) the decaying signal falls below 1/e of its start, interpolated."""
    ratio = x / x[0]
    i = int(np.argmax(ratio < np.exp(-1.0)))
    return float(np.interp(np.exp(-1.0), ratio[[i, i - 1]], t[[i, i - 1]]))


@pytest.mark.parametrize("dof", [0, 1, 2], ids=["surge", "sway", "yaw"])
def test_free_velocity_decay_time_constants(plant, rig, dof):
    """From an initial velocity the rig coasts to rest: the 1/e time with the vessel file is within 10 %
    of the generator's (it is within 1.3 %), small (the linear time constant) and large (quadratic drag
    shortens it), and at small amplitude it is the documented time constant (m + A)/D."""
    dt, n = 1.0, 700
    t = np.arange(n + 1) * dt
    for start in (0.005, 0.5):
        x0 = np.zeros(6)
        x0[dof] = start * (2.0 / rig.L if dof == 2 else 1.0)   # yaw: the pontoon ends move at `start` m/s
        identified = _rk4(_plant_rhs(plant), x0, dt, n)[:, dof]
        truth = _rk4(_generator_rhs(rig), x0, dt, n)[:, dof]
        tau_id, tau_true = _e_folding_time(t, identified), _e_folding_time(t, truth)
        assert tau_id == pytest.approx(tau_true, rel=0.10), (start, tau_id, tau_true)
        if start == 0.005:
            assert tau_true == pytest.approx(rig.time_constants[dof], rel=0.03)
        else:
            assert tau_true < 0.9 * rig.time_constants[dof]


def test_moored_offset_decay_matches_the_generator(plant, rig):
    """Released from an offset (10 m surge, 10 m sway, 5° yaw) on linear springs that give 120 s / 120 s /
    90 s natural periods (a mooring's horizontal stiffness): the vessel file's motion follows the
    generator's to within 2 % of the offset over 15 minutes, so periods and damping agree."""
    M = (rig.M_RB + rig.M_A).diagonal()
    stiffness = M * (2 * np.pi / np.array([120.0, 120.0, 90.0])) ** 2
    x0 = np.array([0.0, 0.0, 0.0, 10.0, 10.0, np.deg2rad(5.0)])
    dt, n = 0.5, 1800
    identified = _rk4(_plant_rhs(plant, stiffness), x0, dt, n)
    truth = _rk4(_generator_rhs(rig, stiffness), x0, dt, n)
    for j in (3, 4, 5):
        err = np.abs(identified[:, j] - truth[:, j]).max()
        assert err < 0.02 * abs(x0[j]), (j, err)
    assert np.abs(truth[-1, 3:]).max() < 0.5 * np.abs(x0[3:]).max()   # it has decayed: the damping was tested


# --- hull data for the environment -----------------------------------------------------------------------
def test_hull_data_drive_the_wind_and_current_models(vessel, rig):
    """The vessel file's hull data feed every wind and current model of shipid.environment; the
    drag-only current coefficients give the member drag of the generator, the model current its total
    damping (linear damping included) at the relative velocity."""
    from shipid.environment.current import CoefficientCurrent, DnvCurrent, ModelCurrent
    from shipid.environment.hull import resolve_hull
    from shipid.environment.wind import BuildingBlockWind, DnvWind

    hull = resolve_hull(vessel.particulars)
    blocks = BuildingBlockWind.from_hull(hull)
    assert 1.0e5 < blocks.fx_unit * 25.0**2 < 1.0e7 and 1.0e5 < blocks.fy_unit * 25.0**2 < 1.0e7   # N at 25 m/s
    assert np.all(np.isfinite(DnvWind.from_hull(hull).load(np.deg2rad([0.0, 45.0, 90.0]), 20.0)))
    assert np.all(np.isfinite(DnvCurrent.from_hull(hull).load(np.deg2rad([0.0, 90.0]), 0.5)))
    theta, speed = np.deg2rad([0.0, 30.0, 90.0, 150.0]), 0.44
    drag = CoefficientCurrent.from_hull(hull).load(theta, speed)
    rel = np.stack([speed * np.cos(theta), speed * np.sin(theta), 0.0 * theta], axis=-1)
    member_drag = -(np.abs(rel) * rel) @ rig.Dq.T
    np.testing.assert_allclose(drag[:, :2], member_drag[:, :2], rtol=1e-4, atol=1e-6 * np.abs(member_drag).max())
    model = ModelCurrent(vessel).load(theta, speed)
    truth = -rig.damping(rel) - rig.coriolis_added(rel)
    np.testing.assert_allclose(model[:, :2], truth[:, :2], rtol=0.02, atol=0.01 * np.abs(truth[:, :2]).max())
    np.testing.assert_allclose(model[:, 2], truth[:, 2], atol=0.02 * np.abs(truth[:, 2]).max())

"""Current loads from the identified model in models/ (current_model = "model"), checked against physics.

Hand check of the sign convention (body frame x forward, y to starboard, N bow to starboard): a current
coming FROM ahead (0°) is the hull moving ahead through still water, so the drag pushes the ship aft
(X < 0); a current coming FROM starboard (90°) is the hull moving to starboard through the water, so the
cross-flow drag pushes it to port (Y < 0).
"""
from pathlib import Path

import numpy as np
import pytest

from shipid.capability.loads import build_environment
from shipid.capability.sweep import CapabilityStudy, run_study
from shipid.environment import DnvCurrent, ModelCurrent
from shipid.environment.hull import resolve_hull
from shipid.errors import InputError
from shipid.vessel import load_vessel

from conftest import CONTAINER_THRUSTERS

@pytest.fixture(scope="module")
def vessel(fitted_container_vessels):
    return load_vessel(fitted_container_vessels["lagrangian"])


@pytest.fixture(scope="module")
def current(vessel, fitted_container_vessels):
    return ModelCurrent(vessel, source=fitted_container_vessels["lagrangian"])


def test_sign_convention_by_hand(current):
    ahead, stbd, astern, port = current.load(np.radians([0.0, 90.0, 180.0, 270.0]), np.ones(4))
    assert ahead[0] < 0 and abs(ahead[1]) < 1e-6 * abs(ahead[0])      # from ahead: pushed aft, no side force
    assert astern[0] > 0                                               # from astern: pushed ahead
    assert stbd[1] < 0 and port[1] > 0                                 # from starboard: pushed to port
    assert abs(stbd[1]) > 3 * abs(ahead[0])                            # a beam current loads far more than a head one


def test_port_starboard_mirror(current):
    theta = np.radians(np.arange(5.0, 180.0, 10.0))
    for vc in (0.3, 1.0):
        a = current.load(theta, np.full(theta.shape, vc))
        b = current.load(2 * np.pi - theta, np.full(theta.shape, vc))
        scale = np.abs(a).max(axis=0)
        np.testing.assert_allclose(b[:, 0], a[:, 0], atol=1e-9 * scale[0])       # X the same
        np.testing.assert_allclose(b[:, 1], -a[:, 1], atol=1e-9 * scale[1])      # Y opposite
        np.testing.assert_allclose(b[:, 2], -a[:, 2], atol=1e-9 * scale[2])      # N opposite


def test_zero_current_gives_zero_load(current):
    theta = np.radians(np.arange(0.0, 360.0, 15.0))
    assert np.abs(current.load(theta, np.zeros(theta.shape))).max() == 0.0


def test_sway_and_total_load_grow_with_current_speed(current):
    theta = np.radians(np.arange(15.0, 180.0, 15.0))
    speeds = np.linspace(0.0, 2.0, 21)
    loads = np.array([current.load(theta, np.full(theta.shape, v)) for v in speeds])     # (V, θ, 3)
    assert np.all(np.diff(np.abs(loads[:, :, 1]), axis=0) > 0)          # |Y| strictly increasing, every heading
    assert np.all(np.diff(np.linalg.norm(loads[:, :, :2], axis=2), axis=0) > 0)


def test_head_current_surge_load_grows_with_speed(current):
    """The low-speed drag is matched to the identified drag at 0.1·U0 (low_speed="match"), so the
    head-current surge load rises monotonically from zero and stays of the resistance's order."""
    speeds = np.linspace(0.1, 2.0, 20)
    x = current.load(np.zeros(speeds.shape), speeds)[:, 0]
    assert np.all(np.diff(-x) > 0)
    one = current.load(np.zeros(1), np.ones(1))[0, 0]
    assert -30e3 < one < -3e3  # DNV L1's empirical formula gives 7.8 kN for this hull at 1 m/s


def test_sway_magnitude_against_dnv_level1(vessel, current):
    """Beam current at 1 m/s: the model's sway load is within a factor 2 of DNV L1's empirical formula
    (0.6·½ρ·A_L·Vc², the bundled hull's A_L = 1460 m²): 342 kN from the model against 449 kN."""
    from shipid.thrusters import load_thrusters

    layout = load_thrusters(CONTAINER_THRUSTERS)
    hull = resolve_hull(vessel.particulars, layout.hull, layout.source)
    dnv = DnvCurrent.from_hull(hull)
    y_model = current.load(np.radians(90.0), 1.0)[1]
    y_dnv = dnv.load(np.radians(90.0), 1.0)[1]
    assert y_dnv == pytest.approx(-0.6 * 0.5 * 1026.0 * 1460.0, rel=1e-9)
    assert 0.5 < y_model / y_dnv < 2.0
    for deg in (30.0, 60.0, 120.0, 150.0):                  # same side and same order of magnitude off the beam
        ym, yd = current.load(np.radians(deg), 1.0)[1], dnv.load(np.radians(deg), 1.0)[1]
        assert 1 / 3 < ym / yd < 3


def test_more_current_no_more_wind_capability(vessel):
    from shipid.thrusters import load_thrusters

    layout = load_thrusters(CONTAINER_THRUSTERS)
    hull = resolve_hull(vessel.particulars, layout.hull, layout.source)
    env = build_environment(hull, vessel=vessel, current="model", waves="wind-sea", drift="paper")
    st = CapabilityStudy(layout, env, "cppp", (0.0, 0.5, 1.0), 15.0, False, 0.01, 60.0, float(hull.get("L")), False)
    cap = run_study(st, progress=False).capability
    table = cap.pivot(index="direction_deg", columns="current", values="max_wind")
    assert np.all(table[0.5] <= table[0.0] + 0.01) and np.all(table[1.0] <= table[0.5] + 0.01)
    assert (table[1.0] < table[0.0] - 0.5).sum() >= len(table) // 2          # and it does bite
    # collinear, symmetric loads, asymmetric layout only through x: port and starboard headings close
    assert table.loc[90.0, 1.0] > 0


def test_abkowitz_vessel_is_refused_with_a_pointer_to_dnv(fitted_container_vessels):
    ABKOWITZ = fitted_container_vessels["abkowitz"]
    vessel = load_vessel(ABKOWITZ)
    assert not vessel.valid_at_low_speed
    with pytest.raises(InputError) as info:
        ModelCurrent(vessel, source=ABKOWITZ)
    text = str(info.value)
    assert "DNV-ST-0111" in text and "--current-model dnv" in text and "abkowitz" in text
    assert info.value.column == "current_model" and Path(str(info.value.file)).name == ABKOWITZ.name


def test_cli_refuses_abkowitz_and_writes_nothing(tmp_path, fitted_container_vessels):
    from shipid.workflow.capability import run_capability

    ABKOWITZ = fitted_container_vessels["abkowitz"]
    out = tmp_path / "out"
    with pytest.raises(InputError, match="current-model dnv"):
        run_capability({"vessel": str(ABKOWITZ), "thrusters": str(CONTAINER_THRUSTERS), "current_model": "model"},
                       Path.cwd(), out, progress=False)
    assert not out.exists()


def test_failure_case_agrees_with_oracle_across_piece_hand_overs(vessel):
    """Regression: with group B failed, AZP's disc is split by the dead-flush notch into three pieces and
    the limit often lies on a hand-over between two of them (the union walk once stopped there: 7.1 m/s
    instead of 12.7 m/s at 20°)."""
    from shipid.capability.oracle import KNOT, incremental_limit
    from shipid.thrusters import load_thrusters
    from shipid.thrusters.attainable import AttainableSet
    from shipid.thrusters.cases import case_shapes, failure_cases

    layout = load_thrusters(CONTAINER_THRUSTERS)
    hull = resolve_hull(vessel.particulars, layout.hull, layout.source)
    env = build_environment(hull, vessel=vessel, current="model", waves="wind-sea", drift="paper")
    case = next(c for c in failure_cases(layout) if c.name == "fail group B")
    shapes = case_shapes(layout, case, "cppp", 128)
    aset = AttainableSet(shapes)
    assert len(aset.combos) > 1
    for deg in (20.0, 170.0, 230.0):
        th = np.array([np.radians(deg)])
        c, w, d = env.path(th, 1.0)
        s, _, _ = aset.limit(-c, -w, -d)
        oracle = incremental_limit(shapes, aset.combo_choice, lambda v: -env.loads_at(th, 1.0, np.array([v]))[0])
        assert oracle - 1e-6 <= np.sqrt(s[0]) < oracle + KNOT + 0.01, deg

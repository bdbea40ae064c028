"""DNV-ST-0111 3.11.5 skeg/gondola flushing: Tables 3-7/3-8 against worked values, mirror, use in the limits."""
import math

import numpy as np
import pytest

from shipid.capability.loads import build_environment
from shipid.capability.sweep import CapabilityStudy, run_study
from shipid.environment.hull import resolve_hull
from shipid.errors import ThrusterFileError
from shipid.thrusters import parse_thrusters
from shipid.thrusters.cases import Case, case_shapes
from shipid.thrusters.dnv import skeg_breakpoints, skeg_factor

from conftest import symmetric_layout_dict


def _dnv(deg):
    """DNV thrust angles (counter-clockwise, y to port) -> body thrust directions (clockwise, y to starboard)."""
    return np.mod(-np.radians(deg), 2 * math.pi)


def test_round_case_worked_values():
    # skeg end (−36, 0); open D = 10 thruster at DNV (−30, +6) = body y = −6 (port): s = 6, α_jet = 45°
    table = skeg_breakpoints(-30.0, -6.0, 10.0, False, -36.0, 0.0)
    got = skeg_factor(_dnv([0, 45, 90, 135, 180, 270]), [table])
    np.testing.assert_allclose(got, [1.0, 0.5, 0.0, 0.5, 1.0, 1.0], atol=1e-12)
    mirror = skeg_breakpoints(-30.0, 6.0, 10.0, False, -36.0, 0.0)        # starboard twin: dip at DNV 270°
    np.testing.assert_allclose(skeg_factor(_dnv([270, 315, 225, 90]), [mirror]), [0.0, 0.5, 0.5, 1.0], atol=1e-12)


def test_ducted_azimuth_worked_values():
    # AZ1 at DNV (−40, +5.5), ducted D = 3, skeg end (−36, 0): s = 6.80 m, α_jet = 14.83°, α_flush = 126.03°,
    # loss from 111.20° down to 0.565 at 140.85° and back to 1 at 180° (capped)
    table = skeg_breakpoints(-40.0, -5.5, 3.0, True, -36.0, 0.0)
    alpha = np.linspace(0.0, 360.0, 36001)
    f = skeg_factor(_dnv(alpha), [table])
    assert f.min() == pytest.approx(2 * 140.852 / 180 - 1, abs=2e-4)
    assert alpha[np.argmin(f)] == pytest.approx(140.85, abs=0.02)
    lossy = alpha[f < 1 - 1e-9]
    assert lossy.min() == pytest.approx(111.20, abs=0.02) and lossy.max() == pytest.approx(180.0, abs=0.02)


def test_rule_does_not_apply():
    assert skeg_breakpoints(-40.0, 0.0, 3.0, True, -36.0, 0.0) is None           # directly behind the skeg
    assert skeg_breakpoints(-40.0, 5.5, 0.8, True, -36.0, 0.0) is None           # 6.80 m ≥ 8 D ducted
    assert skeg_breakpoints(-40.0, 5.5, 0.8, False, -36.0, 0.0) is not None      # but < 15 D open


def _layout(skeg=True, **extra):
    data = symmetric_layout_dict()
    data["settings"]["interaction"] = "dnv"          # the same interaction rules with and without the skeg
    for t in data["thruster"]:
        if t["kind"] == "azimuth":
            t["ducted"] = True
    if skeg:
        data["skeg"] = [{"x": -55.0, "y": 0.0, **extra}]
    return parse_thrusters(data, file="skeg.toml")


def test_shapes_carry_the_loss_and_tunnels_are_exempt():
    layout = _layout()
    shapes = {sh.name: sh for sh in case_shapes(layout, Case("intact"), "cppp", 256)}
    port = next(t for t in layout.thrusters if t.name == "AZP")
    table = skeg_breakpoints(port.x, port.y, port.diameter, True, -55.0, 0.0)
    assert table is not None
    bottom = table[2]
    assert shapes["AZP"].radius(bottom) == pytest.approx(port.max_thrust * skeg_factor(bottom, [table]), rel=1e-9)
    assert shapes["AZP"].radius(bottom) < 0.9 * port.max_thrust
    assert shapes["BT1"].t_forward == pytest.approx(2.0e5)              # the tunnel keeps its thrust


def test_skeg_loss_lowers_capability_and_keeps_symmetry():
    base, skeg = _layout(skeg=False), _layout()
    hull = resolve_hull(None, base.hull)
    env = build_environment(hull, current="dnv", waves="wind-sea", drift="paper")
    res = {}
    for name, layout in (("base", base), ("skeg", skeg)):
        st = CapabilityStudy(layout, env, "cppp", (0.5,), 10.0, False, 0.01, 60.0, float(hull.get("L")), False)
        res[name] = run_study(st, progress=False).capability.set_index("direction_deg")["max_wind"]
    assert np.all(res["skeg"] <= res["base"] + 0.01)
    assert (res["skeg"] < res["base"] - 0.05).any()
    mirrored = res["skeg"].reindex((360.0 - res["skeg"].index) % 360.0).to_numpy()
    np.testing.assert_allclose(res["skeg"].to_numpy(), mirrored, atol=0.02)


def test_bad_skeg_entries_are_typed_errors():
    data = symmetric_layout_dict()
    data["skeg"] = [{"x": -55.0}]
    with pytest.raises(ThrusterFileError, match="'y'"):
        parse_thrusters(data, file="s.toml")
    data["skeg"] = [{"x": -55.0, "y": 0.0, "depth": 3.0}]
    with pytest.raises(ThrusterFileError, match="depth"):
        parse_thrusters(data, file="s.toml")

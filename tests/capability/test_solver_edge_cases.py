"""Limit solver edge cases: facet-parallel paths, degenerate sets (failure cases), enormous thrusts."""
import math

import numpy as np
import pytest

from shipid.workflow.capability import run_capability
from shipid.errors import ThrusterFileError
from shipid.thrusters.attainable import AttainableSet
from shipid.thrusters.regions import azimuth_shape, propeller_shape, tunnel_shape

HULL = """[hull]
L = 140.0
B = 22.0
T = 7.0
frontal_wind_area = 400.0
lateral_wind_area = 1800.0
x_lateral_wind = 0.0
lateral_underwater_area = 950.0
x_lateral_underwater = 0.0
Los = 142.0
x_Los = 0.0
bow_angle_deg = 20.0
aft_waterplane_area = 1300.0
[settings]
interaction = "none"
"""


def _thruster(name, kind, x, thrust, group, extra=""):
    return f'[[thruster]]\nname = "{name}"\nkind = "{kind}"\nx = {x}\ny = 0.0\nmax_thrust = {thrust}\ngroup = "{group}"\n{extra}'


def test_path_along_a_facet_is_not_an_early_limit():
    """Azimuth allowed only in [200°, 360°] (its facet through 0° lies along +X) plus a bow tunnel: +X loads
    run along that facet; the limit is the azimuth's full thrust, not an artefact of rounding."""
    shapes = [azimuth_shape("AZ", -70.0, 0.0, 4.0e5, [(0.0, math.radians(200.0))]), tunnel_shape("BT", 60.0, 0.0, 2e5, 2e5)]
    aset = AttainableSet(shapes)
    w = np.array([[1.0e3, 0.0, 0.0], [171.64, 0.0, 0.0]])
    s, _, _ = aset.limit(np.zeros((2, 3)), w, s_max=3600.0)
    np.testing.assert_allclose(s, [400.0, 4.0e5 / 171.64], rtol=1e-6)
    # and membership agrees just below / above
    for sk, wk in zip(s, w):
        assert aset.contains(wk[None, :] * sk * (1 - 1e-6))[0] and not aset.contains(wk[None, :] * sk * (1 + 1e-4))[0]


@pytest.mark.parametrize("shapes, loads, expect", [
    ([tunnel_shape("A", 60, 0, 2e5, 2e5), tunnel_shape("B", 50, 0, 2e5, 2e5)],
     [[1e3, 0, 0], [0, 1e3, 60e3], [0, 1e3, 0]], [0.0, 200.0, 200.0 / 6.0]),
    ([tunnel_shape("A", 60, 0, 2e5, 2e5)], [[0, 1e3, 60e3], [0, 1e3, 0]], [200.0, 0.0]),
    ([propeller_shape("P", -60, 0, 2e5, 1e5)], [[1e3, 0, 0], [-1e3, 0, 0], [0, 1e3, 0]], [200.0, 100.0, 0.0]),
])
def test_degenerate_sets_give_their_real_limit(shapes, loads, expect):
    aset = AttainableSet(shapes)
    s, _, _ = aset.limit(np.zeros((len(loads), 3)), np.asarray(loads, float), s_max=3600.0)
    np.testing.assert_allclose(s, expect, rtol=1e-6, atol=1e-9)
    assert not aset.contains(np.array([[0.0, 0.0, 1e3], [0.0, 1e5, 0.0]])).all()


def test_failure_leaving_only_tunnels_is_reported(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text(HULL + _thruster("AZ", "azimuth", -60.0, 4e5, "A") + _thruster("BT1", "tunnel", 60.0, 2e5, "B")
                    + _thruster("BT2", "tunnel", 50.0, 2e5, "B"))
    out = tmp_path / "out"
    run_capability({"thrusters": str(path), "current_model": "dnv", "currents": [0.0, 0.5], "step_deg": 45.0,
                    "failures": True}, tmp_path, out, progress=False)
    from shipid.capability.outputs import read_table

    cap = read_table(out / "capability.csv")
    grp = cap[cap["case"] == "fail group A"]
    assert len(grp) == 16
    head = grp[grp["direction_deg"] == 0.0].set_index("current")
    assert head.loc[0.0, "max_wind"] == 0.0                     # no thrust along X at all
    assert not head.loc[0.5, "holds_without_wind"]              # the current alone cannot be held
    assert (grp["max_wind"] < cap[cap["case"] == "intact"]["max_wind"].to_numpy() + 1e-9).all()


def test_enormous_thrust_is_a_typed_error(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text(HULL + _thruster("AZ", "azimuth", -60.0, 1e300, "A") + _thruster("BT1", "tunnel", 60.0, 2e5, "B"))
    out = tmp_path / "out"
    with pytest.raises(ThrusterFileError, match="max_thrust"):
        run_capability({"thrusters": str(path), "current_model": "dnv", "failures": True}, tmp_path, out, progress=False)
    assert not out.exists()


def test_a_failing_failure_case_is_listed_and_the_rest_is_written(tmp_path, monkeypatch):
    """A failure case that raises is recorded with its error in summary.json, the other cases are written,
    and ``.study/`` keeps the finished cases so that a rerun computes only the failed ones."""
    import json

    from shipid.capability import sweep

    path = tmp_path / "t.toml"
    path.write_text(HULL + _thruster("AZ", "azimuth", -60.0, 4e5, "A") + _thruster("BT1", "tunnel", 60.0, 2e5, "B"))
    real = sweep.run_case
    calls = []

    def flaky(task):
        calls.append(task["case"].name)
        if task["case"].name != "intact":
            raise ValueError("boom")
        return real(task)

    monkeypatch.setattr(sweep, "run_case", flaky)
    opts = {"thrusters": str(path), "current_model": "dnv", "failures": True, "step_deg": 90.0}
    out = tmp_path / "out"
    run_capability(opts, tmp_path, out, progress=False)
    summary = json.loads((out / "summary.json").read_text())
    failed = summary["task_failures"]
    assert len(failed) == 2 and all((f["error_type"], f["message"]) == ("ValueError", "boom") for f in failed)
    assert (out / ".study").is_dir()
    from shipid.capability.outputs import read_table

    assert set(read_table(out / "capability.csv")["case"]) == {"intact"}
    # the rerun with a working case function computes the two failed cases only
    calls.clear()
    monkeypatch.setattr(sweep, "run_case", lambda task: (calls.append(task["case"].name), real(task))[1])
    run_capability(opts, tmp_path, out, progress=False)
    assert sorted(calls) == sorted(f["task"]["case"] for f in failed) and "intact" not in calls
    assert "task_failures" not in json.loads((out / "summary.json").read_text())
    assert not (out / ".study").exists() and len(set(read_table(out / "capability.csv")["case"])) == 3


def test_a_failing_intact_case_leaves_no_dnv_output(tmp_path, monkeypatch):
    """DNV-ST-0111 reads its notation off the intact case: without it the run is an error and writes nothing."""
    from shipid.capability import sweep
    from shipid.execute import TaskError

    path = tmp_path / "t.toml"
    path.write_text(HULL + _thruster("AZ", "azimuth", -60.0, 4e5, "A") + _thruster("BT1", "tunnel", 60.0, 2e5, "B"))
    real = sweep.run_case

    def broken_intact(task):
        if task["case"].name == "intact":
            raise ValueError("boom")
        return real(task)

    monkeypatch.setattr(sweep, "run_case", broken_intact)
    out = tmp_path / "out"
    with pytest.raises(TaskError, match="intact"):
        run_capability({"thrusters": str(path), "method": "dnv-l1", "failures": True}, tmp_path, out, progress=False)
    assert not out.exists()


def test_facet_allocation_matches_the_lp(container_layout):
    """At points on the boundary the allocation read off the binding facet balances the load exactly and
    has the LP's peak utilisation (the gauge); where it cannot decide, it says so (None) and the LP is used."""
    from shipid.capability.limits import facet_allocation
    from shipid.thrusters.allocation import allocate
    from shipid.thrusters.cases import Case, case_shapes

    shapes = case_shapes(container_layout, Case("intact"), "cppp", 64)
    aset = AttainableSet(shapes)
    rng = np.random.default_rng(3)
    dirs = rng.normal(size=(40, 3)) * np.array([1.0, 1.0, 60.0])
    s, combo, _ = aset.limit(np.zeros_like(dirs), dirs, s_max=1e12)
    hits = 0
    for d, sk, j in zip(dirs, s, combo):
        tau = d * sk
        fast = facet_allocation(shapes, aset, int(j), tau)
        if fast is None:
            continue
        hits += 1
        forces, u = fast
        got = sum(np.array([f[0], f[1], sh.x * f[1] - sh.y * f[0]]) for sh, f in zip(shapes, forces))
        np.testing.assert_allclose(got, tau, rtol=1e-9, atol=1e-6 * np.abs(tau).max())
        _, u_lp = allocate(shapes, aset.combo_choice[int(j)], tau)
        assert u == pytest.approx(u_lp, abs=1e-6)
    assert hits >= 30

"""DNV-ST-0111 3.12 power sources: [[power]] tables, the part-load law P = P_B·r^1.5, the power limit in
cppp and Level 1 (checked against an independent cvxpy bisection), power-source failures."""
import copy

import numpy as np
import pytest

from shipid.workflow.capability import run_capability
from shipid.capability.power_check import power_can_bind
from shipid.errors import ThrusterFileError
from shipid.thrusters import load_thrusters, parse_thrusters
from shipid.thrusters.allocation import PowerProgram, UtilisationLP, allocate, circular_piece, combinations
from shipid.thrusters.cases import Case, case_shapes

from conftest import CONTAINER_THRUSTERS, symmetric_layout_dict

POWER = """
[[power]]
name = "SWBD-A"
capacity_kw = {a}
thrusters = ["BT1", "AZP"]

[[power]]
name = "SWBD-B"
capacity_kw = {b}
usable_fraction = 0.9
thrusters = ["BT2", "ST1", "AZS"]
"""


def _powered(tmp_path, a=3500.0, b=4500.0, name="p.toml"):
    path = tmp_path / name
    path.write_text(CONTAINER_THRUSTERS.read_text() + POWER.format(a=a, b=b))
    return path


def test_power_tables_are_read(tmp_path):
    layout = load_thrusters(_powered(tmp_path))
    a, b = layout.power
    assert (a.name, a.capacity_kw, a.usable_fraction, a.thrusters) == ("SWBD-A", 3500.0, 0.9, ("BT1", "AZP"))
    assert a.available_kw == pytest.approx(3150.0) and layout.source_of("ST1") is b and layout.source_of("X") is None
    assert power_can_bind(layout) and not power_can_bind(load_thrusters(_powered(tmp_path, 1e5, 1e5, "q.toml")))
    assert load_thrusters(CONTAINER_THRUSTERS).power == ()              # files without [[power]] stay valid


def _bad(mutate):
    data = copy.deepcopy(symmetric_layout_dict())
    for t in data["thruster"]:
        t["power_kw"] = 1000.0
    data["power"] = [{"name": "P", "capacity_kw": 1500.0, "thrusters": ["BT1", "AZP"]}]
    mutate(data)
    return data


@pytest.mark.parametrize("mutate, column, text", [
    (lambda d: d["power"][0].update(thrusters=["BT9"]), "thrusters", "unknown thruster 'BT9'"),
    (lambda d: d["power"].append({"name": "Q", "capacity_kw": 1.0, "thrusters": ["AZP"]}), "thrusters", "two power sources"),
    (lambda d: d["thruster"][0].pop("power_kw"), "thrusters", "no power_kw"),
    (lambda d: d["power"][0].update(usable_fraction=1.2), "usable_fraction", "out of range"),
    (lambda d: d["power"][0].update(capacity_kw=-1.0), "capacity_kw", "positive"),
    (lambda d: d["power"][0].pop("capacity_kw"), "capacity_kw", "missing"),
    (lambda d: d["power"][0].update(thrusters=[]), "thrusters", "non-empty"),
    (lambda d: d["power"][0].update(voltage=690), "voltage", "unknown key"),
    (lambda d: d["power"].append({"name": "P", "capacity_kw": 1.0, "thrusters": ["BT2"]}), "name", "duplicate"),
])
def test_bad_power_tables(mutate, column, text):
    with pytest.raises(ThrusterFileError, match=text) as err:
        parse_thrusters(_bad(mutate), file="p.toml")
    assert err.value.column == column and "p.toml" in str(err.value)


def _program_setup():
    layout = load_thrusters(CONTAINER_THRUSTERS)
    shapes = case_shapes(layout, Case("intact"), "cppp", 256)
    brake = np.array([t.power_kw for t in layout.thrusters])
    source = np.array([0, 1, 1, 0, 1])
    return shapes, brake, source, np.array([3150.0, 4050.0])


def test_power_program_against_cvxpy():
    """The least-power allocation of one piece combination, against cvxpy's power atom on the same polygons
    (the program represents the azimuths' circular pieces exactly: a hair larger than the polygons)."""
    import cvxpy as cp

    shapes, brake, source, avail = _program_setup()
    assert circular_piece(shapes[3].pieces[0]) is not None and circular_piece(shapes[0].pieces[0]) is None
    rng = np.random.default_rng(4)
    checked = 0
    for choice in combinations(shapes):
        prog, lp = PowerProgram(shapes, choice, brake, source, avail), UtilisationLP(shapes, choice)
        for tau in rng.normal(size=(3, 3)) * np.array([2e5, 2e5, 1.5e7]):
            u, _ = lp.solve(tau)
            if u > 1.0:
                assert not np.isfinite(prog.solve(tau).ratio) or u < 1.001
                continue
            ws, f3 = [], 0
            for sh, i in zip(shapes, choice):
                w = cp.Variable(len(sh.pieces[i]), nonneg=True)
                ws.append(w)
                f3 = f3 + (sh.pieces[i] @ sh.generalised().T).T @ w
            r = [cp.sum(w) for w in ws]
            rho = cp.Variable()
            cons = [cp.multiply(f3 - tau, np.array([1e-5, 1e-5, 1e-7])) == 0] + [x <= 1 for x in r]
            cons += [sum(brake[i] * cp.power(r[i], 1.5) for i in range(5) if source[i] == k) <= rho * avail[k] for k in (0, 1)]
            cp.Problem(cp.Minimize(rho), cons).solve(solver="CLARABEL")
            sol = prog.solve(tau)
            assert sol.ratio == pytest.approx(float(rho.value), rel=2e-3, abs=1e-4)
            got = sum(np.array([f[0], f[1], sh.x * f[1] - sh.y * f[0]]) for sh, f in zip(shapes, sol.forces))
            np.testing.assert_allclose(got, tau, rtol=1e-5, atol=1e-3 * np.abs(tau).max())
            draws = [sum(brake[i] * sol.utilisation[i] ** 1.5 for i in range(5) if source[i] == k) for k in (0, 1)]
            np.testing.assert_allclose(sol.draws_kw, draws)
            checked += 1
    assert checked >= 6


def test_utilisation_lp_matches_linprog():
    shapes, *_ = _program_setup()
    rng = np.random.default_rng(5)
    for choice in combinations(shapes):
        lp = UtilisationLP(shapes, choice)
        for tau in rng.normal(size=(4, 3)) * np.array([2e5, 2e5, 1.5e7]):
            beta = rng.uniform(0.6, 1.0, size=5)
            assert lp.solve(tau, beta)[0] == pytest.approx(allocate(shapes, choice, tau, beta)[1], rel=1e-7, abs=1e-9)


def _opts(path, method="cppp", **kw):
    return {"thrusters": str(path), "current_model": "dnv", "method": method, "step_deg": 45.0, "currents": [0.5],
            "failures": False, **kw}


def _reference_limit(layout, study, theta, current, v_hi, tol=0.005):
    """Largest V with a power-feasible allocation, by bisection over cvxpy feasibility problems."""
    import cvxpy as cp

    shapes = case_shapes(layout, Case("intact"), "cppp", 256)
    brake = np.array([t.power_kw for t in layout.thrusters])
    source = np.array([0, 1, 1, 0, 1])
    avail = np.array([p.available_kw for p in layout.power])

    def feasible(v):
        tau = -study.environment.loads_at(np.radians([theta]), current, np.array([v]))[0]
        for choice in combinations(shapes):
            ws, f3 = [], 0
            for sh, i in zip(shapes, choice):
                w = cp.Variable(len(sh.pieces[i]), nonneg=True)
                ws.append(w)
                f3 = f3 + (sh.pieces[i] @ sh.generalised().T).T @ w
            r = [cp.sum(w) for w in ws]
            cons = [cp.multiply(f3 - tau, np.array([1e-5, 1e-5, 1e-7])) == 0] + [x <= 1.0 + 1e-4 for x in r]
            cons += [sum(brake[i] * cp.power(r[i], 1.5) for i in range(5) if source[i] == k) <= avail[k] for k in (0, 1)]
            prob = cp.Problem(cp.Minimize(0), cons)
            prob.solve(solver="CLARABEL")
            if prob.status in ("optimal", "optimal_inaccurate"):
                return True
        return False

    lo, hi = 0.0, v_hi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feasible(mid) else (lo, mid)
    return lo


def test_cppp_power_limit_against_a_bisection(tmp_path):
    from shipid.capability.options import validate_options
    from shipid.capability.pipeline import build_study as _study, load_inputs as _load_inputs

    path = _powered(tmp_path)
    summary = run_capability(_opts(path), tmp_path, tmp_path / "out", progress=False)
    from shipid.capability.outputs import read_table

    cap = read_table(tmp_path / "out" / "capability.csv")
    assert {"max_wind_thrust", "power_limited", "power_ratio", "power_source"} <= set(cap.columns)
    assert (cap["max_wind"] <= cap["max_wind_thrust"] + 1e-9).all()
    limited = cap[cap["power_limited"]]
    assert len(limited) >= 4 and (limited["limiting_dof"] == "power").all()
    assert (limited["power_ratio"] > 0.98).all() and (limited["power_ratio"] <= 1.0 + 1e-6).all()
    assert summary["checks"]["power_limited_rows"] == len(limited) and summary["checks"]["seconds"] > 0
    opts, _ = validate_options(_opts(path))
    layout, vessel, hull, _ = _load_inputs(opts, tmp_path)
    study = _study(opts, "cppp", layout, vessel, hull)
    for _, row in limited.head(2).iterrows():
        ref = _reference_limit(layout, study, row["direction_deg"], 0.5, row["max_wind_thrust"])
        assert row["max_wind"] == pytest.approx(ref, abs=0.02), row["direction_deg"]
    alloc = read_table(tmp_path / "out" / "allocation.csv")
    assert {"power_source", "power_kw"} <= set(alloc.columns)
    row = limited.iloc[0]
    at = alloc[(alloc["direction_deg"] == row["direction_deg"]) & (alloc["case"] == "intact")]
    assert len(at) == 5 and at["max_wind"].iloc[0] == pytest.approx(row["max_wind"])
    src = at[at["power_source"] == row["power_source"]]
    assert src["power_kw"].sum() == pytest.approx(row["power_ratio"] * {"SWBD-A": 3150.0, "SWBD-B": 4050.0}[row["power_source"]],
                                                   rel=1e-3)


def test_ample_power_costs_nothing_and_changes_nothing(tmp_path):
    base = run_capability(_opts(CONTAINER_THRUSTERS), tmp_path, tmp_path / "a", progress=False)
    ample = run_capability(_opts(_powered(tmp_path, 1e5, 1e5)), tmp_path, tmp_path / "b", progress=False)
    assert ample["checks"]["program_solves"] == 0 and ample["checks"]["lp_solves"] == 0
    assert ample["cases"][0]["min_max_wind"] == base["cases"][0]["min_max_wind"]


def test_level1_respects_the_power_and_power_failures(tmp_path):
    from shipid.capability.outputs import read_table

    base = run_capability(_opts(CONTAINER_THRUSTERS, "dnv-l1"), tmp_path, tmp_path / "a", progress=False)
    path = _powered(tmp_path, 1200.0, 1800.0)
    short = run_capability(_opts(path, "dnv-l1", failures="power"), tmp_path, tmp_path / "b", progress=False)
    a = read_table(tmp_path / "a" / "capability.csv").set_index(["case", "direction_deg"])
    b = read_table(tmp_path / "b" / "capability.csv").set_index(["case", "direction_deg"])
    assert (b.loc["intact", "dp_number"] <= a.loc["intact", "dp_number"]).all()
    assert (b.loc["intact", "dp_number"] < a.loc["intact", "dp_number"]).any()
    assert short["notation_abcd"][1] <= base["notation_abcd"][1]
    names = [c["case"] for c in short["cases"]]
    # each source feeds exactly one redundancy group here, but only power failures were asked for
    assert names == ["intact", "fail power SWBD-A", "fail power SWBD-B"]
    assert short["notation_abcd"][2] is not None                      # C, D from the power-source failures
    assert set(b.reset_index()["kind"]) == {"intact", "power"}

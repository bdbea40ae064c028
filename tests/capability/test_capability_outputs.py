"""The capability CSVs: units in every numeric header, the Table 2-1 wind of each DP number beside the exact
limit, u at the Table rows tried, the wind-sea cap at 32.6 m/s, the surrogate capped at its training range."""
import json

import numpy as np
import pandas as pd
import pytest

from shipid.capability import dnv_l1
from shipid.capability.outputs import read_table, unit_of
from shipid.workflow.capability import run_capability
from shipid.capability.surrogate import train_surrogate
from shipid.cli.main import main

from conftest import CONTAINER_THRUSTERS


@pytest.fixture(scope="module")
def level1(tmp_path_factory):
    out = tmp_path_factory.mktemp("l1")
    summary = run_capability({"thrusters": str(CONTAINER_THRUSTERS), "current_model": "dnv", "method": "dnv-l1",
                              "step_deg": 30.0, "failures": "groups"}, out, out / "out", progress=False)
    return out / "out", summary


def _check_units(path):
    raw = pd.read_csv(path)
    plain = read_table(path)
    for header, name in zip(raw.columns, plain.columns):
        if plain[name].dtype.kind in "iuf":
            assert header == f"{name} [{unit_of(name)}]", header          # every numeric column has its unit
        else:
            assert "[" not in header
    return raw, plain


def test_every_numeric_header_has_its_unit(level1, tmp_path):
    out, _ = level1
    for name in ("capability.csv", "allocation.csv", "loads.csv"):
        _check_units(out / name)
    raw = pd.read_csv(out / "capability.csv")
    assert {"max_wind [m/s]", "dp_wind [m/s]", "dp_number [-]", "direction_deg [deg]", "u_BF1 [-]"} <= set(raw.columns)
    assert "N_total [N·m]" in pd.read_csv(out / "loads.csv").columns
    assert "fx [N]" in pd.read_csv(out / "allocation.csv").columns


def test_dp_wind_and_u_at_the_rows_tried(level1):
    out, summary = level1
    cap = read_table(out / "capability.csv")
    cols = list(cap.columns)
    assert cols.index("dp_wind") == cols.index("dp_number") + 1 == cols.index("max_wind") + 2
    winds = dnv_l1.TABLE_2_1[:, 1]
    for _, r in cap.iterrows():
        n = int(r["dp_number"])
        assert r["dp_wind"] == winds[n] and r["dp_wind"] <= r["max_wind"] + 0.011
        for k in range(1, 12):
            u = r[f"u_BF{k}"]
            if k <= n:
                assert u <= 1.0 + 1e-3, (k, n, u)                       # the rows that hold
            elif k == n + 1:
                assert u > 1.0 - 1e-3                                  # the first that fails: tried, reported
            else:
                assert np.isnan(u)                                     # not tried
    assert "u_BFn" in summary["table_rows_note"]


def test_u_at_the_rows_matches_the_utilisation_lp(level1, container_layout, container_hull):
    """u from the sweep's gauges against the least-peak-utilisation LP over every piece combination."""
    from shipid.capability.power_check import _Checker
    from shipid.capability.sweep import CapabilityStudy
    from shipid.environment.assemble import build_environment
    from shipid.thrusters.cases import Case

    out, _ = level1
    cap = read_table(out / "capability.csv")
    env = build_environment(container_hull, current="dnv", wind="dnv", drift="dnv", dynamic_factor=1.25)
    st = CapabilityStudy(container_layout, env, "dnv-l1", (), 30.0, False, 0.01, 60.0, float(container_hull.get("L")))
    ck = _Checker(st, Case("intact"))
    intact = cap[cap["case"] == "intact"]
    n = 0
    for _, r in intact.iterrows():
        for k in range(1, 12):
            u = r[f"u_BF{k}"]
            if np.isnan(u):
                continue
            tau, beta = ck.demand_row(r["direction_deg"], dnv_l1.TABLE_2_1[k])
            u_lp = ck.utilisation(tau, beta)[0]
            # the LP's polygons (256 segments) are inner sets: its u is larger by up to 1/cos(π/256) − 1
            assert u - 1e-4 <= u_lp <= u * (1.0 + 1e-4) + 1e-4, (r["direction_deg"], k, u, u_lp)
            n += 1
    assert n >= 24


def test_wind_sea_limits_are_capped_at_beaufort_11(tmp_path, container_layout):
    scaled = tmp_path / "strong.toml"
    import re

    scaled.write_text(re.sub(r"power_kw = ([0-9.]+)", lambda m: f"power_kw = {100 * float(m.group(1))}",
                             CONTAINER_THRUSTERS.read_text()))                     # thrust × 100^(2/3) ≈ 21.5
    summary = run_capability({"thrusters": str(scaled), "current_model": "dnv", "step_deg": 30.0, "currents": [0.0]},
                             tmp_path, tmp_path / "out", progress=False)
    cap = read_table(tmp_path / "out" / "capability.csv")
    assert "beyond_range" not in cap
    capped = cap[cap["capped"]]
    assert len(capped) and (capped["max_wind"] == dnv_l1.TABLE_WIND_MAX).all()
    assert (capped["max_wind_extrapolated"] > dnv_l1.TABLE_WIND_MAX).all()
    assert (cap["max_wind"] <= dnv_l1.TABLE_WIND_MAX).all() and cap.loc[~cap["capped"], "max_wind_extrapolated"].isna().all()
    assert "capped = true" in summary["capped_note"]
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["cases"][0]["min_max_wind"]["0.0"] <= 32.6


def _table():
    rows = [{"hs": hs, "current": vc, "direction_deg": float(th),
             "max_wind": min(60.0, 70.0 - 40.0 * abs(np.sin(np.radians(th))) - 3.0 * hs - 4.0 * vc)}
            for hs in (0.0, 2.0, 4.0) for vc in (0.0, 1.0) for th in range(0, 360, 20)]
    return pd.DataFrame(rows)


def test_surrogate_is_capped_and_says_so(tmp_path):
    model, _ = train_surrogate(_table(), hidden=(8,), seed=0, max_iter=300, v_max=60.0)
    assert model.meta["y_range"] == [pytest.approx(_table()["max_wind"].min()), 60.0] and model.meta["v_max"] == 60.0
    raw = model.raw(0.0, 0.0, 0.0)
    head = model.answer(0.0, 0.0, 0.0)
    assert head["max_wind"] <= 60.0 and head.get("at_search_ceiling") and "at least" in head["note"]
    assert head["capped"] == bool(raw > 60.0)
    beam = model.answer(4.0, 1.0, 90.0)
    assert beam["max_wind"] >= model.meta["y_range"][0] and "training_range" in beam
    path = model.save(tmp_path / "s.json")
    assert main(["capability", "--surrogate", str(path), "--query", "0,0,0"]) == 0


def test_cli_query_prints_the_flags(tmp_path, capsys):
    model, _ = train_surrogate(_table(), hidden=(8,), seed=0, max_iter=300, v_max=60.0)
    path = model.save(tmp_path / "s.json")
    assert main(["capability", "--surrogate", str(path), "--query", "0,0,0"]) == 0
    answer = json.loads(capsys.readouterr().out)
    assert answer["max_wind"] <= 60.0 and answer["at_search_ceiling"] is True and "capped" in answer


def test_fast_csv_writer_matches_pandas():
    import numpy as np
    import pandas as pd

    from shipid.capability.outputs import csv_text

    rng = np.random.default_rng(3)
    n = 300
    x = rng.normal(size=n) * 10.0 ** rng.integers(-9, 9, size=n)
    x[rng.random(n) < 0.1] = np.nan
    frame = pd.DataFrame({"case [-]": rng.choice(["intact", "fail A,B", 'say "x"', ""], size=n), "x [m/s]": x,
                          "y [N]": rng.normal(size=n), "k [-]": rng.integers(-5, 5, size=n),
                          "flag": rng.random(n) < 0.5, "text": rng.choice(["a", None, "b"], size=n)})
    assert csv_text(frame) == frame.to_csv(index=False, float_format="%.6g")

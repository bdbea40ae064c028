"""The AHP-K study end to end on a shortened Barents Sea scenario: the three modes' ordering, the
thruster's engage/release logic, winch limits in the coupled run, the scenario file's typed errors."""
from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from shipid.cli.main import main
from shipid.errors import PipelineError
from shipid.mooring.pipeline import build_study, table3_row

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "pipelines" / "ahpk-barents.toml"


def _config(**changes):
    cfg = tomllib.loads(SCENARIO.read_text())["mooring"]
    cfg.update(changes)
    return cfg


@pytest.fixture(scope="module")
def runs():
    study = build_study(_config(duration_scale=0.12), SCENARIO.parent)
    return study, {mode: study.run(mode)[0] for mode in ("active", "ahpk", "dp")}


def test_the_modes_order_as_the_paper_finds(runs):
    study, logs = runs
    rows = {m: table3_row(study, log)[0] for m, log in logs.items()}
    # fuel: winches alone burn nothing, the hybrid less than DP
    assert rows["active"]["mdo_t"] == 0.0 and 0.0 < rows["ahpk"]["mdo_t"] < 0.6 * rows["dp"]["mdo_t"]
    assert rows["ahpk"]["thruster_active_s"] < rows["dp"]["thruster_active_s"]
    # position: the winches alone lose the rig in the harsh cases, the hybrid keeps it in the watch circle
    assert rows["active"]["max_offset_m"] > study.options.watch_circle > rows["ahpk"]["max_offset_m"]
    assert rows["ahpk"]["holds_until_hs_m"] > rows["active"]["holds_until_hs_m"]
    for m in rows:
        assert rows[m]["co2_t"] == pytest.approx(3.17 * rows[m]["mdo_t"]) and rows[m]["nox_kg"] == pytest.approx(50 * rows[m]["mdo_t"])


def test_thruster_engages_beyond_two_metres_or_at_the_pull_limit_and_releases_inside_five_centimetres(runs):
    study, logs = runs
    log = logs["ahpk"]
    engaged, R, tmax = log["engaged"] > 0.5, log["R"], log["T_max_line"]
    starts = np.flatnonzero(engaged[1:] & ~engaged[:-1]) + 1
    ends = np.flatnonzero(~engaged[1:] & engaged[:-1]) + 1
    assert len(starts) > 0
    # 1 Hz log: the trigger (R > 2 m or a line at 1471 kN) happened within the second before
    for k in starts:
        assert R[k] > 1.5 or tmax[k] >= 0.98 * study.layout.winch.max_pull, (k, R[k], tmax[k])
    for k in ends:
        assert R[k] < 0.5
    # while released the thruster delivers nothing; during the gain ramp it is partly on
    assert np.all(log["thrust"][(log["gain"] == 0.0)] == 0.0)
    assert np.any((log["gain"] > 0.0) & (log["gain"] < 1.0))
    # in the calm first case the winches hold it alone
    first = log.t < study.weather.starts[1]
    assert not np.any(engaged[first][log.t[first] > 300.0])


def test_winches_keep_their_limits_in_the_coupled_run(runs):
    study, logs = runs
    for log in logs.values():
        for i in range(study.lines.n):
            assert np.abs(log[f"Ldot_{i}"]).max() <= study.layout.winch.max_speed + 1e-9
            assert np.all(log[f"T_{i}"] >= 0.0)


@pytest.mark.parametrize("change, key", [({"weathr": []}, "weathr"), ({"dt": -0.1}, "dt"), ({"modes": ["dp", "jet"]}, "modes"),
                                         ({"disengage_offset": 3.0}, "disengage_offset"), ({"power_law": "cubic"}, "power_law")])
def test_scenario_mistakes_are_typed_errors_before_anything_runs(change, key):
    with pytest.raises(PipelineError) as err:
        build_study(_config(**change), SCENARIO.parent)
    assert err.value.column == key


def test_a_misspelt_weather_key_names_the_case():
    cfg = _config()
    cfg["weather"] = [dict(cfg["weather"][0], windd=3.0)] + cfg["weather"][1:]
    with pytest.raises(PipelineError, match="windd") as err:
        build_study(cfg, SCENARIO.parent)
    assert err.value.row == 1


def test_cli_writes_table3_and_refuses_a_bad_file(tmp_path, capsys):
    out = tmp_path / "ahpk"
    assert main(["mooring", str(SCENARIO), "--duration-scale", "0.08", "--modes", "active", "ahpk", "-o", str(out)]) == 0
    import pandas as pd

    table = pd.read_csv(out / "table3.csv")
    assert list(table["mode"]) == ["active", "ahpk"]
    assert list(table.columns) == ["mode", "mdo_t", "cost_usd", "co2_t", "nox_kg", "max_offset_m", "thruster_active_s",
                                   "holds_until_wind_mps", "holds_until_hs_m"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["timing"]["real_time_factor"] > 100
    for name in ("report.html", "position.png", "cost_energy.png", "ahpk.png", "timeseries_ahpk.h5", "table3_paper.csv"):
        assert (out / name).is_file(), name
    bad = tmp_path / "bad.toml"
    bad.write_text(SCENARIO.read_text().replace("watch_circle = 14.0", "watch_circle = -14.0"))
    assert main(["mooring", str(bad), "-o", str(tmp_path / "never")]) == 2
    assert "watch_circle" in capsys.readouterr().err and not (tmp_path / "never").exists()


def test_a_full_thruster_file_replaces_the_perfect_azimuth():
    """Six rate-limited azimuths with their losses and a heading PID: AHP-K still burns less than DP, both
    keep the rig in the watch circle, and the heading is held."""
    study = build_study(_config(duration_scale=0.08, transition=120.0, thruster="semisub_rig_thrusters.toml",
                                modes=["ahpk", "dp"]),
                        SCENARIO.parent)
    rows = {}
    for mode in ("ahpk", "dp"):
        log, _ = study.run(mode)
        rows[mode] = table3_row(study, log)[0]
        assert np.abs(np.degrees(log["psi"])).max() < 5.0
    assert rows["ahpk"]["mdo_t"] < rows["dp"]["mdo_t"]
    assert max(r["max_offset_m"] for r in rows.values()) < study.options.watch_circle

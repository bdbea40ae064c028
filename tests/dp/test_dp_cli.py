"""``shipid dp-sim`` and the ``[dp]`` pipeline section end to end, and their handling of bad input."""
from __future__ import annotations

import json
from pathlib import Path

import h5py
import pytest

from shipid.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
VESSEL = str(ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json")
ABKOWITZ = str(ROOT / "models" / "container_son_nomoto_abkowitz.vessel.json")
THRUSTERS = str(ROOT / "pipelines" / "container_thrusters.toml")
REQUIRED = ("mean_R", "sigma_R", "max_R", "sigma_psi_deg", "drift_off", "mean_utilisation", "fuel_kg")


def test_dp_sim_writes_statistics_time_series_figures_and_report(tmp_path, capsys):
    out = tmp_path / "dp"
    code = main(["dp-sim", VESSEL, "--thrusters", THRUSTERS, "--wind", "10", "--wind-dir", "20", "--current", "0.4",
                 "--current-dir", "20", "--hs", "2", "--tp", "8", "--wave-dir", "20", "--duration", "900", "--seed", "3",
                 "--fail", "AZS@600", "-o", str(out)])
    assert code == 0
    stats = json.loads((out / "stats.json").read_text())
    for key in REQUIRED:
        assert key in stats
    assert isinstance(stats["drift_off"], bool) and stats["sigma_R"] > 0 and stats["fuel_kg"] > 0
    assert stats["settings"]["scenario"]["failures"][0]["name"] == "AZS"
    with h5py.File(out / "timeseries.h5") as h5:
        assert h5["t"].shape == (9000,) and h5["signals/R"].attrs["units"] == "m"
    from shipid.simulate import read_result_hdf5

    frame = read_result_hdf5(out / "timeseries.h5").to_pandas()
    assert {"t", "x", "y", "psi_deg", "R", "T_AZS", "power"} <= set(frame.columns) and len(frame) == 9000
    assert (frame.loc[frame.t >= 600.0, "T_AZS"] == 0.0).all()
    assert (out / "timeseries.csv").read_text().startswith("# units: s,")
    for name in ("offset_heading.png", "offset_heading.svg", "thrust.png", "report.html", "gains.csv"):
        assert (out / name).is_file(), name
    assert not list(out.glob(".*tmp"))
    assert "σ(R)" in capsys.readouterr().out


def test_decay_and_heading_sweep_outputs(tmp_path):
    out = tmp_path / "studies"
    code = main(["dp-sim", VESSEL, "--thrusters", THRUSTERS, "--wind", "12", "--hs", "2.5", "--decay", "all",
                 "--sweep", "0:20:10", "--sweep-duration", "600", "--no-station-keeping", "-o", str(out)])
    assert code == 0
    stats = json.loads((out / "stats.json").read_text())
    assert set(stats["decay"]) == {"surge", "sway", "yaw"}
    assert stats["sweep"]["headings_deg"] == [0.0, 10.0, 20.0] and len(stats["sweep"]["stats"]) == 3
    for name in ("decay.png", "decay.csv", "sweep_polar.png", "sweep.csv", "report.html"):
        assert (out / name).is_file(), name
    assert "sigma_R" not in stats          # no station-keeping run asked


@pytest.mark.parametrize("args, needle", [
    (["--fail", "NOPE@100"], "NOPE"),
    (["--fail", "AZP"], "THRUSTER@TIME"),
    (["--wind", "-3"], "wind"),
    (["--duration", "0"], "duration"),
    (["--hs", "3", "--tp", "0.5"], "tp"),
])
def test_bad_options_exit_2_and_write_nothing(tmp_path, capsys, args, needle):
    out = tmp_path / "bad"
    code = main(["dp-sim", VESSEL, "--thrusters", THRUSTERS, "--duration", "60", *args, "-o", str(out)]
                if "--duration" not in args else ["dp-sim", VESSEL, "--thrusters", THRUSTERS, *args, "-o", str(out)])
    assert code == 2
    assert needle in capsys.readouterr().err
    assert not out.exists()


def test_a_model_not_valid_at_low_speed_is_refused_unless_forced(tmp_path, capsys):
    out = tmp_path / "abk"
    assert main(["dp-sim", ABKOWITZ, "--thrusters", THRUSTERS, "--duration", "60", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "not valid at low speed" in err and "--force" in err
    assert not out.exists()


def test_missing_files_are_named(tmp_path, capsys):
    assert main(["dp-sim", str(tmp_path / "none.vessel.json"), "--thrusters", THRUSTERS, "-o", str(tmp_path / "o")]) == 2
    assert "none.vessel.json" in capsys.readouterr().err
    assert main(["dp-sim", VESSEL, "--thrusters", str(tmp_path / "none.toml"), "-o", str(tmp_path / "o")]) == 2
    assert "none.toml" in capsys.readouterr().err


def test_pipeline_section(tmp_path):
    pipeline = tmp_path / "dp.toml"
    pipeline.write_text(f'[dp]\nvessel = "{VESSEL}"\nthrusters = "{THRUSTERS}"\nwind = 8.0\nhs = 1.5\nduration = 600.0\n'
                        'decay = ["sway"]\n')
    assert main(["run", str(pipeline), "-o", str(tmp_path / "out")]) == 0
    stats = json.loads((tmp_path / "out" / "stats.json").read_text())
    assert "sway" in stats["decay"] and stats["sigma_R"] is not None
    pipeline.write_text(f'[dp]\nvessel = "{VESSEL}"\nthrusters = "{THRUSTERS}"\nwnd = 8.0\n')
    assert main(["run", str(pipeline), "-o", str(tmp_path / "out2")]) == 2

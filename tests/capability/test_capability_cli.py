"""``shipid capability`` end to end: the output folder, and user errors that leave no output."""
import argparse

import pandas as pd
import pytest

from shipid.cli import capability as cli
from shipid.capability.outputs import read_table
from shipid.errors import InputError, ThrusterFileError

from conftest import CONTAINER_THRUSTERS


def _parser():
    ap = argparse.ArgumentParser(prog="shipid")
    cli.register(ap.add_subparsers())
    return ap


def test_cli_end_to_end(tmp_path):
    out = tmp_path / "out"
    args = _parser().parse_args(["capability", "--thrusters", str(CONTAINER_THRUSTERS), "--method", "cppp",
                                 "--current", "0,1.0", "--step", "30", "--failures", "-o", str(out)])
    assert args.func(args) == 0
    for name in ("capability.csv", "allocation.csv", "loads.csv", "summary.json", "polar.png", "polar.svg", "report.html"):
        assert (out / name).exists(), name
    cap = read_table(out / "capability.csv")
    assert {"case", "current", "direction_deg", "max_wind"} <= set(cap.columns)
    assert set(cap["current"]) == {0.0, 1.0} and cap["direction_deg"].nunique() == 12
    from shipid.execute import read_study

    # every case finished: the per-case store is consolidated into study.h5, one entry per thruster case
    assert not (out / ".study").exists()
    stored = {e["task"]["case"] for e in read_study(out / "study.h5")["cases"].values()
              if e["task"]["stage"] == "capability sweep"}
    assert stored == set(cap["case"])
    assert "max_wind [m/s]" in pd.read_csv(out / "capability.csv").columns


def test_cli_user_errors_leave_no_output(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[thruster]]\nname = "A"\nkind = "azimuth"\nx = 0.0\ny = 0.0\nmax_thrust = 1e5\n')
    out = tmp_path / "out"
    args = _parser().parse_args(["capability", "--thrusters", str(bad), "-o", str(out)])
    with pytest.raises(ThrusterFileError):
        args.func(args)
    assert not out.exists()
    args = _parser().parse_args(["capability", "--thrusters", str(CONTAINER_THRUSTERS), "--current", "a,b", "-o", str(out)])
    with pytest.raises(InputError):
        args.func(args)
    args = _parser().parse_args(["capability", "--thrusters", str(CONTAINER_THRUSTERS), "--step", "7", "-o", str(out)])
    with pytest.raises(InputError, match="divide"):
        args.func(args)
    assert not out.exists()
    sub = argparse.ArgumentParser(prog="shipid").add_subparsers()
    text = cli.register(sub).format_help()
    assert "examples:" in text and "--surrogate" in text and "FROM, clockwise from the bow" in text


def test_rerun_with_overwrite_computes_only_the_failed_cases(tmp_path, monkeypatch):
    """A run whose failure cases raised exits 0 with them listed and keeps their store; the rerun (refused
    without --overwrite) computes those cases only and ends with the full tables."""
    from shipid.capability import sweep

    real = sweep.run_case
    calls, broken = [], [True]

    def flaky(task):
        calls.append(task["case"].name)
        if task["case"].name != "intact" and broken[0]:
            raise ValueError("boom")
        return real(task)

    monkeypatch.setattr(sweep, "run_case", flaky)
    out = tmp_path / "out"
    argv = ["capability", "--thrusters", str(CONTAINER_THRUSTERS), "--method", "cppp", "--current", "0",
            "--step", "90", "--failures", "single", "-o", str(out)]
    args = _parser().parse_args(argv)
    assert args.func(args) == 0
    failed = {c for c in calls if c != "intact"}
    assert failed and (out / ".study").is_dir() and set(read_table(out / "capability.csv")["case"]) == {"intact"}
    calls.clear()
    broken[0] = False
    args = _parser().parse_args(argv)
    with pytest.raises(InputError, match="--overwrite"):
        args.func(args)
    args = _parser().parse_args(argv + ["--overwrite"])
    assert args.func(args) == 0
    assert set(calls) == failed and not (out / ".study").exists()
    assert set(read_table(out / "capability.csv")["case"]) == failed | {"intact"}

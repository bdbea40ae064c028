"""Surrogate (portable JSON, fast queries), the sweep executor (cache/resume) and the command line."""
import argparse
import json
import time

import numpy as np
import pandas as pd
import pytest

from shipid.capability import cli
from shipid.capability.surrogate import Surrogate, train_surrogate
from shipid.errors import InputError, ThrusterFileError
from shipid.execute import run_tasks

from conftest import CONTAINER_THRUSTERS


def _synthetic_table():
    rows = []
    for hs in (0.0, 1.0, 2.0, 3.0):
        for vc in (0.0, 0.5, 1.0):
            for th in range(0, 360, 10):
                v = 30.0 - 12.0 * abs(np.sin(np.radians(th))) - 2.0 * hs - 4.0 * vc
                rows.append({"hs": hs, "current": vc, "direction_deg": float(th), "max_wind": v})
    return pd.DataFrame(rows)


def test_surrogate_learns_saves_and_answers_fast(tmp_path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")                   # no ConvergenceWarning may reach the user
        model, metrics = train_surrogate(_synthetic_table(), hidden=(33, 33), seed=1, max_iter=50)
    assert metrics["n_iter"] == 50 and metrics["converged"] is False
    model, metrics = train_surrogate(_synthetic_table(), hidden=(33, 33), seed=1)
    assert metrics["r2"] > 0.99 and metrics["max_error"] < 1.0
    path = model.save(tmp_path / "s.json")
    text = path.read_text()
    assert json.loads(text)["schema"] == "shipid.capability-surrogate/1"
    back = Surrogate.load(path)
    q = (2.0, 0.5, 45.0)
    assert float(back.predict(*q)) == pytest.approx(float(model.predict(*q)), rel=1e-12)
    t0 = time.perf_counter()
    for _ in range(100):
        back.predict(*q)
    assert (time.perf_counter() - t0) / 100 < 1e-3


def _square(x):
    return {"x": x, "y": x * x}


def test_run_tasks_resumes_from_cache(tmp_path):
    keys = [f"k{i}" for i in range(4)]
    first = run_tasks(_square, range(4), cache_dir=tmp_path, keys=keys, progress=False)
    assert [r["y"] for r in first] == [0, 1, 4, 9]
    (tmp_path / "k2.json").unlink()                      # as if interrupted before case 2 finished
    calls = []

    def counting(x):
        calls.append(x)
        return _square(x)

    again = run_tasks(counting, range(4), cache_dir=tmp_path, keys=keys, progress=False)
    assert calls == [2] and again == first
    pooled = run_tasks(_square, range(4), scheduler="processes:2", progress=False)
    assert pooled == first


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
    cap = pd.read_csv(out / "capability.csv")
    assert {"case", "current", "direction_deg", "max_wind"} <= set(cap.columns)
    assert set(cap["current"]) == {0.0, 1.0} and cap["direction_deg"].nunique() == 12
    assert len(list((out / ".cases").glob("*.json"))) == cap["case"].nunique()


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

"""End-to-end command line: fit, predict, compare; bad input exits 2 and writes nothing."""
from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest

from shipid.cli import main
from shipid.data import write_campaign_csv, write_campaign_hdf5
from shipid.vessel import load_vessel

from helpers import make_synthetic


@pytest.fixture(scope="module")
def campaign_folder(tmp_path_factory):
    campaign, model, _ = make_synthetic("lagrangian", noise=0.01, seed=3, rate=5.0)
    folder = tmp_path_factory.mktemp("cli") / "campaign"
    part = campaign.particulars.to_dict()
    runs = campaign.runs.reset_index()
    samples = campaign.samples.drop(columns=["udot", "vdot", "pdot", "rdot"])
    write_campaign_csv(folder, part, runs, samples)
    return folder


def test_fit_predict_round_trip(campaign_folder, tmp_path, capsys):
    out = tmp_path / "m.vessel.json"
    assert main(["fit", str(campaign_folder), "--model", "lagrangian", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "R² =" in text and "wrote" in text
    vessel = load_vessel(out)
    assert vessel.model_kind == "lagrangian" and vessel.dofs == ("X", "Y", "K", "N")
    pred = tmp_path / "p.csv"
    assert main(["predict", str(out), str(campaign_folder), "-o", str(pred)]) == 0
    frame = pd.read_csv(pred)
    assert list(frame.columns) == ["run", "t", "X", "Y", "K", "N"]
    measured = pd.read_csv(campaign_folder / "timeseries.csv")
    assert len(frame) == len(measured)
    r2 = 1 - ((frame.Y - measured.Y) ** 2).sum() / ((measured.Y - measured.Y.mean()) ** 2).sum()
    assert r2 > 0.99


@pytest.mark.parametrize("estimator", ["ridge", "constrained"])
def test_fit_with_other_estimators_and_hdf5(campaign_folder, tmp_path, estimator):
    from shipid.data import read_campaign

    c = read_campaign(campaign_folder)
    h5 = write_campaign_hdf5(tmp_path / "c.h5", c.particulars.to_dict(), c.runs.reset_index(),
                             pd.read_csv(campaign_folder / "timeseries.csv", dtype={"run": str}))
    out = tmp_path / "m.vessel.json"
    assert main(["fit", str(h5), "--model", "abkowitz", "--estimator", estimator, "-o", str(out), "--json"]) == 0
    assert load_vessel(out).provenance["estimator"]["estimator"] == estimator


def test_compare_writes_report_and_metrics(campaign_folder, tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["compare", str(campaign_folder), "--models", "lagrangian", "abkowitz", "--holdout", "runs=R031,R036,R040", "-o", str(out)]) == 0
    assert (out / "report.html").is_file() and (out / "metrics.json").is_file()
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics["models"]) == {"lagrangian", "abkowitz"}
    assert metrics["models"]["lagrangian"]["heldout"]["Y"]["r2"] > 0.95
    html = (out / "report.html").read_text()
    for section in ("Summary", "Held-out runs", "Parity", "Coefficients", "Fitted equations", "Validity envelope", "Classic PMM analysis"):
        assert section in html
    assert "data:image/png;base64" in html
    assert list(out.glob("timeseries_*.svg")) and (out / "parity.png").is_file()
    assert (out / "coefficients_lagrangian.csv").is_file()


def test_kfold_compare(campaign_folder, tmp_path):
    out = tmp_path / "kfold"
    assert main(["compare", str(campaign_folder), "--models", "lagrangian", "--folds", "3", "-o", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert len(metrics["splits"]) == 3
    assert sorted(r for s in metrics["splits"] for r in s) == sorted(pd.read_csv(campaign_folder / "runs.csv").run)


def test_bad_input_exits_2_and_writes_nothing(campaign_folder, tmp_path, capsys):
    bad = tmp_path / "bad"
    bad.mkdir()
    for name in ("vessel.json", "runs.csv"):
        (bad / name).write_bytes((campaign_folder / name).read_bytes())
    frame = pd.read_csv(campaign_folder / "timeseries.csv")
    frame["Y"] = frame["Y"].astype(object)
    frame.loc[10, "Y"] = "oops"
    frame.to_csv(bad / "timeseries.csv", index=False)
    out = tmp_path / "never.vessel.json"
    assert main(["fit", str(bad), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "timeseries.csv" in err and "row 12" in err and "'Y'" in err and "Traceback" not in err
    assert not out.exists()
    report = tmp_path / "never_report"
    assert main(["compare", str(bad), "-o", str(report)]) == 2
    assert not report.exists()
    assert main(["compare", str(campaign_folder), "--holdout", "test_type=zigzag", "-o", str(report)]) == 2
    assert not report.exists()
    assert main(["fit", str(campaign_folder), "--fix", "Xnothing=1", "-o", str(out)]) == 2
    assert main(["predict", str(tmp_path / "missing.vessel.json"), str(campaign_folder), "-o", str(tmp_path / "p.csv")]) == 2
    assert not (tmp_path / "p.csv").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_console_script_help_has_examples():
    for command in ("fit", "predict", "compare", "demo", "run"):
        result = subprocess.run([sys.executable, "-m", "shipid.cli.main", command, "--help"], capture_output=True, text=True)
        assert result.returncode == 0
        assert "example" in result.stdout
    result = subprocess.run([sys.executable, "-m", "shipid.cli.main", "fit"], capture_output=True, text=True)
    assert result.returncode == 2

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
    # the design's columns (run, t, X, Y, K, N), then the measurements; the units in p.units.json
    assert list(frame.columns) == ["run", "t", "X", "Y", "K", "N", "X_measured", "Y_measured", "K_measured", "N_measured"]
    units = json.loads((tmp_path / "p.units.json").read_text())
    assert units["system"] == "SI" and units["units"]["Y"] == "N" and units["units"]["N_measured"] == "N m"
    assert set(units["units"]) == set(frame.columns)
    measured = pd.read_csv(campaign_folder / "timeseries.csv")
    assert len(frame) == len(measured)
    assert (frame["run"].astype(str) == measured.run.astype(str)).all()
    assert frame["Y_measured"].to_numpy() == pytest.approx(measured.Y.to_numpy(), rel=1e-9, abs=1e-9)
    r2 = 1 - ((frame["Y"] - measured.Y) ** 2).sum() / ((measured.Y - measured.Y.mean()) ** 2).sum()
    assert r2 > 0.99 and units["r2"]["Y"] == pytest.approx(r2, rel=1e-6)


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
    # the metrics-only run gives the same numbers as the full report
    fast = tmp_path / "fast"
    assert main(["compare", str(campaign_folder), "--models", "lagrangian", "abkowitz", "--holdout", "runs=R031,R036,R040",
                 "--no-report", "-o", str(fast)]) == 0
    assert json.loads((fast / "metrics.json").read_text())["models"] == metrics["models"]
    assert not list(fast.glob("*.html")) and not list(fast.glob("*.png")) and not list(fast.glob("*.svg"))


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


def test_compare_no_report_writes_metrics_only(campaign_folder, tmp_path, capsys):
    out = tmp_path / "metrics_only"
    assert main(["compare", str(campaign_folder), "--holdout", "abs(beta_deg) >= 10 or test_type=pure_yaw", "--no-report",
                 "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "held out" in text and "R2 held-out" in text
    written = sorted(p.name for p in out.iterdir())
    assert written == ["coefficients_abkowitz.csv", "coefficients_lagrangian.csv", "metrics.json", "summary.csv"]
    metrics = json.loads((out / "metrics.json").read_text())
    runs = pd.read_csv(campaign_folder / "runs.csv")
    expected = runs.run[(runs.beta_deg.abs() >= 10) | (runs.test_type == "pure_yaw")]
    assert sorted(metrics["splits"][0]) == sorted(expected) and 0 < len(expected) < len(runs)
    assert set(metrics["models"]["lagrangian"]["heldout"]) == {"X", "Y", "K", "N"}
    summary = pd.read_csv(out / "summary.csv")
    assert set(summary.model) == {"lagrangian", "abkowitz"}


def test_fix_per_model_and_units(campaign_folder, tmp_path, capsys):
    from shipid.data import read_campaign
    from shipid.models import model_for_campaign

    out = tmp_path / "fixed"
    # a bare name both models have, in different units: refused, nothing written
    assert main(["compare", str(campaign_folder), "--fix", "Yvdot=-2322", "--no-report", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "option '--fix'" in err and "lagrangian.Yvdot" in err and "abkowitz.Yvdot" in err and "kg" in err
    assert not out.exists()
    # qualified: each model gets its own value, in its own units
    assert main(["compare", str(campaign_folder), "--fix", "lagrangian.Yvdot=-2.5e4", "--fix", "abkowitz.Yvdot=-0.007",
                 "--holdout", "test_type=pure_yaw", "--no-report", "-o", str(out), "--json"]) == 0
    metrics = json.loads(capsys.readouterr().out)
    assert metrics["fixed"] == {"lagrangian": {"Yvdot": {"value": -2.5e4, "unit": "kg"}},
                                "abkowitz": {"Yvdot": {"value": -0.007, "unit": "- (prime)"}}}
    tables = {k: pd.read_csv(out / f"coefficients_{k}.csv").set_index("name") for k in ("lagrangian", "abkowitz")}
    assert tables["lagrangian"].loc["Yvdot", "value"] == pytest.approx(-2.5e4)
    assert tables["abkowitz"].loc["Yvdot", "value"] == pytest.approx(-0.007)
    # a bare name only one model has goes to that model
    campaign = read_campaign(campaign_folder)
    only_lagrangian = next(n for n in model_for_campaign("lagrangian", campaign).names
                           if n not in model_for_campaign("abkowitz", campaign).names and n.startswith("Y"))
    assert main(["compare", str(campaign_folder), "--fix", f"{only_lagrangian}=0", "--holdout", "runs=R031",
                 "--no-report", "-o", str(tmp_path / "one")]) == 0
    assert pd.read_csv(tmp_path / "one" / "coefficients_lagrangian.csv").set_index("name").loc[only_lagrangian, "status"] == "fixed"


def _fitted(campaign_folder, tmp_path, kind, name):
    out = tmp_path / f"free_{kind}.vessel.json"
    assert main(["fit", str(campaign_folder), "--model", kind, "-o", str(out), "--json"]) == 0
    vessel = load_vessel(out)
    return dict(zip(vessel.model.names, vessel.values))[name]


def test_fit_prints_units_of_fixed_values(campaign_folder, tmp_path, capsys):
    out = tmp_path / "m.vessel.json"
    # values near the campaign's own (a fixed added mass must keep M_RB + M_A positive definite)
    si = float(round(1.1 * _fitted(campaign_folder, tmp_path, "lagrangian", "Yvdot"), -1))
    prime = float(f"{1.1 * _fitted(campaign_folder, tmp_path, 'abkowitz', 'Yvdot'):.3g}")
    capsys.readouterr()
    assert main(["fit", str(campaign_folder), "--model", "lagrangian", "--fix", f"Yvdot={si!r}", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    line = next(l for l in text.splitlines() if l.strip().startswith(f"Yvdot = {si:.6g}"))
    assert "kg (SI" in line and "prime" in line
    assert dict(zip(load_vessel(out).model.names, load_vessel(out).values))["Yvdot"] == si
    assert main(["fit", str(campaign_folder), "--model", "abkowitz", "--fix", f"abkowitz.Yvdot={prime!r}", "-o", str(out)]) == 0
    line = next(l for l in capsys.readouterr().out.splitlines() if l.strip().startswith(f"Yvdot = {prime:.6g}"))
    assert "prime" in line and "kg in SI" in line
    # the SI equivalent printed is the prime value times rho L^3 / 2
    from shipid.data import read_campaign

    part = read_campaign(campaign_folder).particulars
    assert float(line.split("= ")[2].split(" kg")[0]) == pytest.approx(prime * 0.5 * part.rho * part.L**3, rel=1e-3)
    assert load_vessel(out).model_kind == "abkowitz"


@pytest.mark.parametrize("argv, option, words", [
    (["fit", "--fix", "Yvdto=-1"], "--fix", ["Yvdot"]),                       # close names listed
    (["fit", "--fix", "abkowitz.Yvdot=-1"], "--fix", ["lagrangian"]),         # a model not being fitted
    (["fit", "--fix", "lagrangain.Yvdot=-1"], "--fix", ["lagrangian"]),       # a misspelt qualifier
    (["fit", "--fix", "Yvdot=minus one"], "--fix", ["NAME=NUMBER"]),
    (["fit", "--fix", "Yvdot=nan"], "--fix", ["NAME=NUMBER"]),
    (["fit", "--link", "Yvdot=2*Yrdto"], "--link", ["Yrdot"]),
    (["fit", "--fix", "Yvdot=-1", "--fix", "Yvdot=-2"], "--fix", ["twice"]),
    (["fit", "--estimator", "ols", "--solver", "SCS"], "--solver", ["auto, constrained"]),
    (["fit", "--solver", "nosuch"], "--solver", ["CLARABEL"]),
    (["compare", "--holdout", "U >= "], "--holdout", ["at the end", "a number"]),
    (["compare", "--holdout", "U >> 1"], "--holdout", ["at position 4"]),
    (["compare", "--holdout", "speed > 1"], "--holdout", ["unknown column", "beta_deg"]),
    (["compare", "--holdout", "test_type = pure_yawn"], "--holdout", ["pure_yaw"]),
    (["compare", "--holdout", "U > 1000"], "--holdout", ["selects no run"]),
    (["compare", "--holdout", "U > 0"], "--holdout", ["nothing is left"]),
    (["compare", "--holdout", "__import__('os').system('touch x')"], "--holdout", ["position 17"]),
    (["compare", "--holdout", "__import__('os')"], "--holdout", ["unknown function"]),
])
def test_option_errors_name_the_option_and_write_nothing(campaign_folder, tmp_path, capsys, argv, option, words):
    out = tmp_path / ("never.vessel.json" if argv[0] == "fit" else "never")
    assert main([argv[0], str(campaign_folder), *argv[1:], "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"option '{option}'" in err and "Traceback" not in err
    for word in words:
        assert word in err
    assert not out.exists() and not list(tmp_path.iterdir())


def test_estimator_choices_are_the_library_s():
    from shipid.cli.common import DEFAULT_ESTIMATOR, ESTIMATOR_CHOICES
    from shipid.identify import estimators

    assert tuple(ESTIMATOR_CHOICES) == tuple(estimators.ESTIMATOR_NAMES)
    assert DEFAULT_ESTIMATOR == estimators.DEFAULT_ESTIMATOR


def test_compare_help_documents_the_holdout_language():
    result = subprocess.run([sys.executable, "-m", "shipid.cli.main", "compare", "--help"], capture_output=True, text=True)
    assert result.returncode == 0
    for text in ("abs(beta_deg) >= 20", "test_type=pure_yaw", "runs=R010,R011", "and  or  not", "--no-report",
                 "lagrangian.Yvdot", "abkowitz.Yvdot", "prime"):
        assert text in result.stdout, text


def test_implausible_fix_is_said_once_on_stderr(campaign_folder, tmp_path, capsys):
    """A prime value given to the SI model: the library's plausibility warning reaches the user once,
    as a plain line, although every fold of the cross-validation raises it."""
    out = tmp_path / "w"
    assert main(["compare", str(campaign_folder), "--models", "lagrangian", "--folds", "3", "--fix",
                 "lagrangian.Yvdot=-0.007", "--no-report", "-o", str(out)]) == 0
    lines = [l for l in capsys.readouterr().err.splitlines() if "warning" in l and "Yvdot" in l]
    assert len(lines) == 1 and lines[0].startswith("shipid compare: warning: ") and "prime" in lines[0]


def test_warning_printer_formats_shipid_warnings_and_dedupes():
    import io

    from shipid.cli.main import _warning_printer
    from shipid.errors import CampaignWarning

    others = []
    show = _warning_printer("fit", lambda *a: others.append(a))
    buffer = io.StringIO()
    for _ in range(3):
        show(CampaignWarning("r looks like deg/s"), CampaignWarning, "/somewhere/x.py", 1, buffer)
    show(RuntimeWarning("overflow"), RuntimeWarning, "/site-packages/numpy/x.py", 1, buffer)
    assert buffer.getvalue() == "shipid fit: warning: r looks like deg/s\n"
    assert len(others) == 1

"""`shipid show VESSEL` and `shipid check CAMPAIGN`: what a person reads before fitting or using a model."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from shipid.cli.main import main

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def mariner_vessel(tmp_path_factory):
    out = tmp_path_factory.mktemp("show") / "mariner.vessel.json"
    assert main(["fit", str(ROOT / "datasets" / "mariner"), "--model", "abkowitz", "-o", str(out)]) == 0
    return out


def test_show_lists_every_coefficient_with_unit_status_and_interval(mariner_vessel, capsys):
    assert main(["show", str(mariner_vessel), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    saved = json.loads(mariner_vessel.read_text())
    assert [r["name"] for r in info["coefficients"]] == list(saved["coefficients"])
    fitted = [r for r in info["coefficients"] if r["status"] == "fitted"]
    assert fitted and all(r["ci95"][0] < r["value"] < r["ci95"][1] for r in fitted)
    # the interval is the fit's t interval: half-width / stderr is the Student t of the residual dof (≈ 1.96)
    r = fitted[0]
    assert 1.95 < (r["ci95"][1] - r["value"]) / r["stderr"] < 1.98
    assert sum(info["status_counts"].values()) == len(saved["coefficients"])
    assert info["envelope"]["U"] == saved["envelope"]["U"]
    assert info["provenance"]["campaign"]["content_hash"] == saved["provenance"]["campaign"]["content_hash"]


def test_show_filters_and_prints_text(mariner_vessel, capsys):
    assert main(["show", str(mariner_vessel), "--group", "rudder"]) == 0
    text = capsys.readouterr().out
    assert "validity envelope" in text and "provenance" in text
    rows = [line.split()[0] for line in text.splitlines() if line.startswith("  N") or line.startswith("  Y")]
    assert rows and all(name.startswith(("Y", "N")) and "d" in name for name in rows)


def test_show_refuses_a_broken_file_with_status_2(tmp_path, capsys):
    bad = tmp_path / "bad.vessel.json"
    bad.write_text('{"schema": "shipid.vessel/1", "model": {"kind": "nope"}}')
    assert main(["show", str(bad)]) == 2
    assert "bad.vessel.json" in capsys.readouterr().err


def test_check_summarises_the_test_matrix(capsys):
    assert main(["check", str(ROOT / "datasets" / "mariner"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    runs = __import__("pandas").read_csv(ROOT / "datasets" / "mariner" / "runs.csv")
    assert info["runs"] == len(runs)
    assert sum(n for row in info["test_matrix"].values() for n in row.values()) == len(runs)
    assert info["dofs"] == ["X", "Y", "N"]
    assert info["ranges"]["beta_deg"][1] == pytest.approx(runs["beta_deg"].abs().max(), abs=0.5)


def test_check_names_the_file_of_a_bad_campaign(tmp_path, capsys):
    folder = tmp_path / "c"
    shutil.copytree(ROOT / "datasets" / "mariner", folder, ignore=shutil.ignore_patterns("timeseries.csv"))
    assert main(["check", str(folder)]) == 2
    assert "timeseries.csv" in capsys.readouterr().err


def test_demo_outside_the_repository_says_where_the_data_is(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)                       # no pipelines/ nor datasets/ here
    out = tmp_path / "demo"
    assert main(["demo", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--pipeline" in err and "datasets" in err and "clone of the repository" in err and not out.exists()


def test_demo_pipeline_without_its_campaigns_fails_before_running(tmp_path, capsys):
    """The demo's pipeline copied away from the sample data: every missing campaign is named, nothing runs."""
    (tmp_path / "pipelines").mkdir()
    for name in ("demo.toml", "capability_container.toml", "dp_container.toml", "ahpk-barents.toml"):
        shutil.copy(ROOT / "pipelines" / name, tmp_path / "pipelines" / name)
    out = tmp_path / "demo"
    assert main(["demo", "--pipeline", str(tmp_path / "pipelines" / "demo.toml"), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "container_son_nomoto" in err and not out.exists()

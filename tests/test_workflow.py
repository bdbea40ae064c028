"""The workflow layer (shipid.workflow): each stage computes its result, the report only renders it."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "datasets" / "container_son_nomoto"
VESSEL = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"


@pytest.fixture(scope="module")
def analysis():
    from shipid.data import read_campaign
    from shipid.models import model_for_campaign
    from shipid.workflow.compare import analyse_comparison, compare_stage
    from shipid.workflow.fit import harmonic_analysis

    campaign = read_campaign(CAMPAIGN)
    comparison = compare_stage(campaign, {"lagrangian": model_for_campaign("lagrangian", campaign)}, folds=2)
    return analyse_comparison(comparison, *harmonic_analysis(campaign))


def test_the_compare_stage_analyses_what_the_report_shows(analysis):
    # the container campaign has a rudder and harmonic runs: a zigzag and the PMM table are computed here
    assert set(analysis.zigzag.results) == {"lagrangian"} and not analysis.zigzag.not_in_yaw
    row = analysis.zigzag.rows[0]
    assert row["model"] == "lagrangian" and not row["diverged"] and 0 < row["1st overshoot (deg)"] < 90
    assert {"PMM harmonic", "lagrangian (harmonic)", "lagrangian (linear)"} <= set(analysis.harmonic_table.columns)
    assert len(analysis.worst_runs) and (analysis.worst_runs["worst"] >= 0).all()


def test_the_report_renders_the_analysis_without_computing(analysis, tmp_path, monkeypatch):
    """With the simulator and the harmonic analysis unusable, the report still writes every section."""
    import shipid.identify.harmonic as harmonic
    import shipid.simulate as simulate
    from shipid.report.compare import render_comparison_report

    def refuse(*args, **kwargs):
        raise AssertionError("the report computed instead of rendering")

    for module, name in ((simulate, "zigzag"), (simulate, "imo_criteria"), (harmonic, "harmonic_derivatives"),
                         (harmonic, "summarise_harmonic")):
        monkeypatch.setattr(module, name, refuse)
    html = render_comparison_report(analysis, tmp_path / "report").read_text()
    assert "Zigzag 10/10 with the fitted models" in html and "Classic PMM analysis" in html
    assert (tmp_path / "report" / "zigzag.png").exists() and (tmp_path / "report" / "harmonic_derivatives.csv").exists()
    metrics = json.loads((tmp_path / "report" / "metrics.json").read_text())
    assert metrics["zigzag"][0]["1st overshoot (deg)"] == pytest.approx(analysis.zigzag.rows[0]["1st overshoot (deg)"])


def test_the_manoeuvre_cli_writes_what_the_stage_computes(tmp_path, capsys):
    from shipid.cli.main import main
    from shipid.vessel import load_vessel
    from shipid.workflow.manoeuvre import simulate_manoeuvre

    run = simulate_manoeuvre(load_vessel(VESSEL), zigzag=(10.0, 10.0))
    assert run.label == "zigzag 10/10, starboard first" and run.result.kind == "zigzag"
    assert any(c["criterion"] == "10°/10° zigzag: first overshoot" for c in run.checks)
    assert main(["manoeuvre", str(VESSEL), "--zigzag", "10/10", "-o", str(tmp_path / "zz")]) == 0
    written = json.loads((tmp_path / "zz" / "manoeuvre.json").read_text())
    assert written["metrics"]["overshoot_1_deg"] == pytest.approx(run.result.metrics["overshoot_1_deg"], rel=1e-12)
    assert [c["status"] for c in written["imo"]] == [c["status"] for c in run.checks]

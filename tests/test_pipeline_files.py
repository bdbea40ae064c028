"""Pipelines as files (``shipid run``): the whole file is checked before anything runs, stages run in order
and read what earlier stages wrote only where they say so, and the output folder is never mixed."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from shipid.errors import PipelineError
from shipid.workflow.pipeline import load_pipeline

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "datasets" / "container_son_nomoto"
THRUSTERS = ROOT / "pipelines" / "container_thrusters.toml"

SMALL = f"""
[pipeline]
title = "container: fit, manoeuvre, capability"

[[stage]]
name = "fit"
kind = "fit"
campaign = "{CAMPAIGN.as_posix()}"
export = "exported/container.vessel.json"

[[stage]]
name = "zigzag"
kind = "manoeuvre"
vessel = {{ from = "fit" }}
zigzag = "10/10"

[[stage]]
name = "l1"
kind = "capability"
vessel = {{ from = "fit" }}
thrusters = "{THRUSTERS.as_posix()}"
method = "dnv-l1"
"""


def _write(tmp_path, text, name="p.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _main(argv) -> int:
    from shipid.cli.main import main

    return main(argv)


def test_the_demo_pipeline_checks_and_uses_every_stage_kind():
    from shipid.workflow.stages import KINDS

    pipeline = load_pipeline(ROOT / "pipelines" / "demo.toml")
    assert {s.kind for s in pipeline.stages} == set(KINDS)
    # what the later stages read comes from the demo's own fits, never from the bundled models/
    fits = {s.name for s in pipeline.stages if s.kind == "fit"}
    for stage in pipeline.stages:
        for key, ref in stage.needs().items():
            assert ref in fits
        for key in ("vessel", "rig"):
            assert not isinstance(stage.options.get(key), str), (stage.name, key)
    dp = next(s for s in pipeline.stages if s.kind == "dp")
    assert dp.options["sweep"] and Path(dp.options["thrusters"]).is_file()     # included from dp_container.toml


def test_every_bundled_pipeline_file_checks():
    for path in sorted((ROOT / "pipelines").glob("*.toml")):
        if "thrusters" in path.stem:
            with pytest.raises(PipelineError, match="thruster layout"):
                load_pipeline(path)
        else:
            assert load_pipeline(path).stages, path


@pytest.mark.parametrize("change, key, message", [
    (('zigzag = "10/10"', 'zigzag = "10/10"\nrudder_rat = 3.0'), "rudder_rat", "unknown key"),
    (('method = "dnv-l1"', 'method = "dnv-l1"\nstep_degs = 10'), "step_degs", "unknown"),
    (('kind = "manoeuvre"', 'kind = "manoeuver"'), "kind", "unknown kind"),
    (('vessel = { from = "fit" }\nzigzag', 'vessel = { from = "l1" }\nzigzag'), "vessel", "runs after it"),
    (('vessel = { from = "fit" }\nzigzag', 'vessel = { from = "fitt" }\nzigzag'), "vessel", "no such stage"),
    ((f'campaign = "{CAMPAIGN.as_posix()}"', 'campaign = "no/such/campaign"'), "campaign", "does not exist"),
    (('name = "zigzag"', 'name = "fit"'), "name", "two stages"),
])
def test_a_mistake_anywhere_is_found_before_anything_runs(tmp_path, capsys, change, key, message):
    text = SMALL.replace(*change)
    assert text != SMALL
    path = _write(tmp_path, text)
    with pytest.raises(PipelineError, match=message) as err:
        load_pipeline(path)
    assert err.value.column == key and str(path) in str(err.value)
    assert _main(["run", str(path), "-o", str(tmp_path / "out")]) == 2
    assert not (tmp_path / "out").exists()
    assert "error" in capsys.readouterr().err


def test_a_stage_may_only_read_an_earlier_fit(tmp_path):
    text = SMALL + '\n[[stage]]\nname = "zz2"\nkind = "manoeuvre"\nvessel = { from = "zigzag" }\nturn = 35.0\n'
    with pytest.raises(PipelineError, match="writes no vessel file"):
        load_pipeline(_write(tmp_path, text))


def test_include_takes_a_study_file_and_the_stage_keys_win(tmp_path):
    study = _write(tmp_path, f'[capability]\nthrusters = "{THRUSTERS.as_posix()}"\nmethod = "cppp"\nstep_deg = 30.0\n', "study.toml")
    text = SMALL + f'\n[[stage]]\nname = "cppp"\nkind = "capability"\ninclude = "{study.name}"\nvessel = {{ from = "fit" }}\nstep_deg = 45.0\n'
    stage = load_pipeline(_write(tmp_path, text)).stages[-1]
    assert stage.options["method"] == "cppp" and stage.options["step_deg"] == 45.0 and "include" not in stage.options


def test_stages_run_in_order_and_read_the_earlier_fit(tmp_path, capsys):
    path = _write(tmp_path, SMALL)
    out = tmp_path / "out"
    assert _main(["run", str(path), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    vessel = out / "fit" / "fit.vessel.json"
    assert vessel.is_file() and (out / "fit" / "fit.json").is_file()
    assert not (tmp_path / "exported").exists()                  # export only with --export
    manoeuvre = json.loads((out / "zigzag" / "manoeuvre.json").read_text())
    assert Path(manoeuvre["vessel"]["file"]).resolve() == vessel.resolve()
    assert json.loads((out / "l1" / "summary.json").read_text())["notation"].startswith("DP capability-L1(")
    report = (out / "report.html").read_text()
    for name in ("fit", "zigzag", "l1"):
        assert f"{name} (" in report
    assert "report: " in printed and str((out / "report.html").resolve()) in printed

    # a second run into the same folder is refused; --overwrite replaces it whole
    (out / "stray.txt").write_text("an earlier run's file")
    assert _main(["run", str(path), "-o", str(out)]) == 2
    assert "--overwrite" in capsys.readouterr().err and (out / "stray.txt").exists()
    assert _main(["run", str(path), "-o", str(out), "--overwrite", "--stages", "fit", "--export"]) == 0
    assert not (out / "stray.txt").exists() and not (out / "zigzag").exists()
    exported = tmp_path / "exported" / "container.vessel.json"
    assert json.loads(exported.read_text())["coefficients"] == json.loads((out / "fit" / "fit.vessel.json").read_text())["coefficients"]


def test_a_selected_stage_needs_the_fit_it_reads(tmp_path, capsys):
    path = _write(tmp_path, SMALL)
    assert _main(["run", str(path), "--stages", "zigzag", "-o", str(tmp_path / "o")]) == 2
    assert "not selected" in capsys.readouterr().err
    assert _main(["run", str(path), "--check"]) == 0
    assert "3 stage(s), checked" in capsys.readouterr().out


def test_a_one_study_file_writes_straight_into_the_output_folder(tmp_path):
    vessel = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"
    path = _write(tmp_path, f'[capability]\nvessel = "{vessel.as_posix()}"\nthrusters = "{THRUSTERS.as_posix()}"\n'
                            'method = "dnv-l1"\n')
    out = tmp_path / "out"
    assert _main(["run", str(path), "-o", str(out)]) == 0
    assert (out / "summary.json").is_file() and not (out / "report.html").read_text() == ""


def test_the_demo_outside_the_repository_says_where_its_data_is(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert _main(["demo"]) == 2
    err = capsys.readouterr().err
    assert "clone of the repository" in err and not (tmp_path / "out").exists()

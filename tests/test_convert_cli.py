"""`shipid convert`: a campaign folder to one HDF5 file and back, read back to the same campaign."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from shipid.cli.main import main
from shipid.data import read_campaign
from shipid.data.write import campaign_differences

ROOT = Path(__file__).resolve().parents[1]
DATASETS = ROOT / "datasets"


def _assert_same_campaign(a, b):
    """Every column of every run equal (exactly; NaN where NaN), the run table and the particulars equal."""
    assert a.particulars == b.particulars
    assert list(a.runs.index) == list(b.runs.index)
    assert a.dofs == b.dofs
    assert sorted(a.runs.columns) == sorted(b.runs.columns)
    for column in a.runs.columns:
        x, y = a.runs[column], b.runs[column]
        if pd.api.types.is_numeric_dtype(x) and pd.api.types.is_numeric_dtype(y):
            assert np.array_equal(x.to_numpy(float), y.to_numpy(float), equal_nan=True), column
        else:   # an empty note is NaN from a CSV file and "" from HDF5: the same empty text
            assert x.fillna("").astype(str).tolist() == y.fillna("").astype(str).tolist(), column
    assert sorted(a.samples.columns) == sorted(b.samples.columns)
    for run in a.runs.index:
        sa = a.samples[a.samples["run"] == run].reset_index(drop=True)
        sb = b.samples[b.samples["run"] == run].reset_index(drop=True)
        assert len(sa) == len(sb), run
        for column in sa.columns:
            if column != "run":
                assert np.array_equal(sa[column].to_numpy(float), sb[column].to_numpy(float), equal_nan=True), (run, column)
    assert a.acceleration_source == b.acceleration_source
    assert campaign_differences(a, b) == []


@pytest.mark.parametrize("name", ["container_son_nomoto", "kvlcc2_static"])
def test_folder_to_hdf5_and_back_reads_the_same_campaign(name, tmp_path, capsys):
    source = DATASETS / name
    original = read_campaign(source)
    h5 = tmp_path / f"{name}.h5"
    assert main(["convert", str(source), "-o", str(h5)]) == 0
    assert "read back and identical" in capsys.readouterr().out
    assert h5.is_file()
    from_h5 = read_campaign(h5)
    _assert_same_campaign(original, from_h5)
    folder = tmp_path / f"{name}_again"
    assert main(["convert", str(h5), "--to", "folder", "-o", str(folder), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["form"] == "folder" and summary["runs"] == len(original.runs) and summary["verified"]
    _assert_same_campaign(original, read_campaign(folder))
    # the vessel attributes are the vessel.json's content
    assert json.loads((folder / "vessel.json").read_text()) == json.loads((source / "vessel.json").read_text())
    expected_files = {"vessel.json", "static.csv"} if name == "kvlcc2_static" else {"vessel.json", "runs.csv", "timeseries.csv"}
    assert {p.name for p in folder.iterdir()} == expected_files


def test_existing_output_is_refused_unless_overwrite(tmp_path, capsys):
    source = DATASETS / "kvlcc2_static"
    h5 = tmp_path / "k.h5"
    h5.write_bytes(b"not yet a campaign")
    assert main(["convert", str(source), "-o", str(h5)]) == 2
    err = capsys.readouterr().err
    assert "exists" in err and "--overwrite" in err and "Traceback" not in err
    assert h5.read_bytes() == b"not yet a campaign"                          # untouched
    assert main(["convert", str(source), "-o", str(h5), "--overwrite"]) == 0
    _assert_same_campaign(read_campaign(source), read_campaign(h5))
    # a folder campaign replaced as a whole: no file of the old form stays behind
    folder = tmp_path / "folder"
    shutil.copytree(DATASETS / "mariner", folder)                              # a time-series campaign
    assert main(["convert", str(h5), "-o", str(folder)]) == 2
    assert main(["convert", str(h5), "-o", str(folder), "--overwrite"]) == 0
    assert {p.name for p in folder.iterdir()} == {"vessel.json", "static.csv"}
    _assert_same_campaign(read_campaign(source), read_campaign(folder))
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]       # no staging left over


def test_overwrite_never_replaces_a_folder_with_other_files(tmp_path, capsys):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "thesis.tex").write_text("precious")
    assert main(["convert", str(DATASETS / "kvlcc2_static"), "-o", str(folder), "--overwrite"]) == 2
    assert "thesis.tex" in capsys.readouterr().err
    assert (folder / "thesis.tex").read_text() == "precious"


@pytest.mark.parametrize("problem", ["missing", "bad_vessel", "form_mismatch", "not_campaign"])
def test_bad_input_exits_2_with_a_message_and_writes_nothing(problem, tmp_path, capsys):
    out = tmp_path / "out.h5"
    args = ["convert", str(tmp_path / "nothing_here"), "-o", str(out)]
    if problem == "bad_vessel":
        bad = tmp_path / "bad"
        shutil.copytree(DATASETS / "kvlcc2_static", bad)
        meta = json.loads((bad / "vessel.json").read_text())
        meta["L"] = -7.0
        (bad / "vessel.json").write_text(json.dumps(meta))
        args = ["convert", str(bad), "-o", str(out)]
    elif problem == "form_mismatch":
        args = ["convert", str(DATASETS / "kvlcc2_static"), "--to", "folder", "-o", str(out)]
    elif problem == "not_campaign":
        text = tmp_path / "notes.txt"
        text.write_text("hello")
        args = ["convert", str(text), "-o", str(out)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("shipid convert: error:") and "Traceback" not in err
    if problem == "bad_vessel":
        assert "vessel.json" in err and "'L'" in err
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_help_has_an_example(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["convert", "--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert "examples:" in text and "shipid convert datasets/container_son_nomoto -o" in text and "--overwrite" in text

"""The output-folder rule (shipid.workflow.output): a run never mixes its files with an earlier run's."""
from __future__ import annotations

import os

import pytest

from shipid.workflow.output import OutputExistsError, claim_output, output_state


def test_states(tmp_path):
    assert output_state(tmp_path / "new") == "absent"
    (tmp_path / "empty").mkdir()
    assert output_state(tmp_path / "empty") == "empty"
    study = tmp_path / "unfinished" / "cppp" / ".study"
    study.mkdir(parents=True)
    (study / "abc.h5").write_bytes(b"x")
    assert output_state(tmp_path / "unfinished") == "resumable"
    (tmp_path / "unfinished" / "cppp" / "report.html").write_text("done")
    assert output_state(tmp_path / "unfinished") == "used"


def test_a_used_folder_is_refused_and_kept(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.csv").write_text("1")
    with pytest.raises(OutputExistsError, match="--overwrite") as err:
        with claim_output(out):
            raise AssertionError("must not run")
    assert err.value.column == "--output" and (out / "old.csv").read_text() == "1"


def test_overwrite_replaces_the_folder_whole_only_when_the_run_succeeds(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.csv").write_text("1")
    with pytest.raises(RuntimeError):
        with claim_output(out, overwrite=True):
            assert not out.exists()
            out.mkdir()
            (out / "half.csv").write_text("partial")
            raise RuntimeError("the run failed")
    assert sorted(p.name for p in out.iterdir()) == ["old.csv"]          # the earlier run, as it was
    with claim_output(out, overwrite=True):
        out.mkdir()
        (out / "new.csv").write_text("2")
    assert sorted(p.name for p in out.iterdir()) == ["new.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]            # nothing left aside


def test_an_unfinished_study_is_resumed_not_refused(tmp_path):
    out = tmp_path / "out"
    (out / ".study").mkdir(parents=True)
    (out / ".study" / "k.h5").write_bytes(b"x")
    with claim_output(out) as folder:
        assert (folder / ".study" / "k.h5").exists()


def test_a_file_in_the_way_is_refused(tmp_path):
    (tmp_path / "out").write_text("not a folder")
    with pytest.raises(OutputExistsError, match="not a folder"):
        with claim_output(tmp_path / "out", overwrite=True):
            pass


def test_overwrite_carries_the_case_stores_of_a_partly_failed_study(tmp_path):
    """A study some of whose cases failed keeps its ``.study/`` beside its outputs; rerunning it with
    --overwrite must not throw the finished cases away (they are keyed on their inputs)."""
    out = tmp_path / "out"
    (out / "cppp" / ".study").mkdir(parents=True)
    (out / "cppp" / ".study" / "k.h5").write_bytes(b"case")
    (out / "cppp" / "report.html").write_text("old")
    with pytest.raises(RuntimeError):
        with claim_output(out, overwrite=True) as folder:
            assert (folder / "cppp" / ".study" / "k.h5").read_bytes() == b"case"
            assert not (folder / "cppp" / "report.html").exists()
            raise RuntimeError("the run failed")
    assert (out / "cppp" / "report.html").read_text() == "old" and (out / "cppp" / ".study" / "k.h5").exists()
    with claim_output(out, overwrite=True) as folder:
        (folder / "cppp" / "report.html").write_text("new")
    assert (out / "cppp" / "report.html").read_text() == "new" and (out / "cppp" / ".study" / "k.h5").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_an_interrupted_overwrite_keeps_the_cases_it_finished(tmp_path):
    out = tmp_path / "out"
    (out / ".study").mkdir(parents=True)
    (out / ".study" / "old.h5").write_bytes(b"old case")
    (out / "report.html").write_text("old")
    with pytest.raises(KeyboardInterrupt):
        with claim_output(out, overwrite=True) as folder:
            (folder / ".study" / "new.h5").write_bytes(b"finished before the interruption")
            (folder / "partial.csv").write_text("half")
            raise KeyboardInterrupt
    assert (out / "report.html").read_text() == "old" and not (out / "partial.csv").exists()
    assert sorted(p.name for p in (out / ".study").iterdir()) == ["new.h5", "old.h5"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_killed_write_leftover_does_not_make_a_folder_used(tmp_path):
    study = tmp_path / "out" / ".study"
    study.mkdir(parents=True)
    (study / "k.h5").write_bytes(b"x")
    (tmp_path / "out" / ".study.h5.abc123.tmp").write_bytes(b"half-written")
    assert output_state(tmp_path / "out") == "resumable"


def test_two_runs_cannot_write_into_one_folder_at_once(tmp_path):
    from shipid.workflow.output import OutputBusyError

    out = tmp_path / "out"
    with claim_output(out) as folder:
        folder.mkdir()
        with pytest.raises(OutputBusyError, match=str(os.getpid())):
            with claim_output(out, overwrite=True):
                raise AssertionError("must not run")
        with claim_output(tmp_path / "other"):          # another folder beside it is free
            pass
    with claim_output(out, overwrite=True):             # free again once the first run ended
        pass
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_failed_run_leaves_no_folder_it_made_for_its_output(tmp_path):
    with pytest.raises(RuntimeError):
        with claim_output(tmp_path / "new" / "deeper" / "out"):
            raise RuntimeError("the run failed before writing")
    assert list(tmp_path.iterdir()) == []

"""Interrupt and resume: a capability study run in a subprocess is killed (SIGKILL) after some cases are in
OUT/.study/; the rerun computes only the cases that had not finished, and its tables and study.h5 equal those
of an uninterrupted run.  An in-process KeyboardInterrupt leaves the finished cases in place too."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from execute_helpers import same_frames

HERE = Path(__file__).resolve().parent

_SCRIPT = """
import sys, time, os
from pathlib import Path
sys.path.insert(0, {here!r})
from execute_helpers import capability_study
import shipid.capability.sweep as sweep

CALLS = Path(sys.argv[2])
_real = sweep.run_case

def counting(task):
    (CALLS / f"{{task['case'].name}}-{{os.getpid()}}-{{time.monotonic_ns()}}").touch()
    out = _real(task)
    time.sleep(float(sys.argv[3]))            # a slower case: time to interrupt between cases
    return out

sweep.run_case = counting
from shipid.capability.pipeline import run_cleanly
target = Path(sys.argv[1])
run_cleanly(capability_study(failures="single"), None, target, False, target, jobs=int(sys.argv[4]))
print("done", flush=True)
"""


def _run(target, calls, pause, jobs, wait=True):
    calls.mkdir(exist_ok=True)
    cmd = [sys.executable, "-c", _SCRIPT.format(here=str(HERE)), str(target), str(calls), str(pause), str(jobs)]
    if wait:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-3000:]
        return None
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _called(calls):
    return sorted(p.name.split("-")[0] for p in calls.iterdir())


@pytest.mark.parametrize("jobs", [1, 2])
def test_killed_study_resumes_without_redoing_finished_cases(tmp_path, jobs):
    from shipid.execute import read_study

    from execute_helpers import capability_study

    n_cases = len(capability_study(failures="single").cases())
    out, calls = tmp_path / "out", tmp_path / "calls1"
    proc = _run(out, calls, 0.6, jobs, wait=False)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list((out / ".study").glob("*.h5"))) < 2:
        assert proc.poll() is None, proc.stderr.read()[-3000:]
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(10)
    finished = {p.stem for p in (out / ".study").glob("*.h5")}
    assert 2 <= len(finished) < n_cases and not (out / "study.h5").exists()
    # the rerun: only what had not finished is computed
    calls2 = tmp_path / "calls2"
    _run(out, calls2, 0.0, jobs)
    assert len(_called(calls2)) == n_cases - len(finished)
    assert not (out / ".study").exists()
    # the same as a run that was never interrupted
    ref, calls3 = tmp_path / "ref", tmp_path / "calls3"
    _run(ref, calls3, 0.0, 1)
    assert len(_called(calls3)) == n_cases
    a, b = read_study(out / "study.h5"), read_study(ref / "study.h5")
    assert set(a["cases"]) == set(b["cases"]) and len(a["cases"]) == n_cases and a["failures"] == b["failures"] == []
    for key in a["cases"]:
        assert repr(a["cases"][key]) == repr(b["cases"][key])


def test_keyboard_interrupt_keeps_finished_cases(tmp_path):
    import shipid.capability.sweep as sweep
    from execute_helpers import capability_study
    from shipid.capability.pipeline import run_cleanly

    study = capability_study(failures="single")
    real, seen = sweep.run_case, []

    def interrupted(task):
        if len(seen) == 2:
            raise KeyboardInterrupt
        seen.append(task["case"].name)
        return real(task)

    out = tmp_path / "out"
    sweep.run_case = interrupted
    try:
        with pytest.raises(KeyboardInterrupt):
            run_cleanly(study, None, out, False, out)
    finally:
        sweep.run_case = real
    assert len(list((out / ".study").glob("*.h5"))) == 2 and not (out / "study.h5").exists()
    resumed = run_cleanly(study, None, out, False, out)
    assert not (out / ".study").exists() and (out / "study.h5").exists()
    assert same_frames(resumed, run_cleanly(study, None, tmp_path / "ref", False, tmp_path / "ref"))


_DP_SCRIPT = """
import sys, time, os
from pathlib import Path
sys.path.insert(0, {here!r})
from execute_helpers import dp_options
import shipid.dp.studies as studies

CALLS = Path(sys.argv[2])
_real = studies.heading_task

def counting(task):
    (CALLS / f"{{task['heading']}}-{{os.getpid()}}-{{time.monotonic_ns()}}").touch()
    out = _real(task)
    time.sleep(float(sys.argv[3]))
    return out

studies.heading_task = counting
from shipid.workflow.dp import run_dp
opts = dp_options(headings=(0.0, 10.0, 20.0, 30.0, 40.0), duration=60.0)
run_dp(opts, "/", Path(sys.argv[1]), progress=False, jobs=2)
"""


def test_killed_dp_sweep_resumes_without_rerunning_finished_headings(tmp_path):
    import json

    out, calls = tmp_path / "out", tmp_path / "calls1"
    calls.mkdir()
    script = _DP_SCRIPT.format(here=str(HERE))
    proc = subprocess.Popen([sys.executable, "-c", script, str(out), str(calls), "0.8"], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list((out / ".study").glob("*.h5"))) < 2:
        assert proc.poll() is None, proc.stderr.read()[-3000:]
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(10)
    finished = len(list((out / ".study").glob("*.h5")))
    assert 2 <= finished < 5 and not (out / "stats.json").exists()
    calls2 = tmp_path / "calls2"
    calls2.mkdir()
    done = subprocess.run([sys.executable, "-c", script, str(out), str(calls2), "0"], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    assert len(list(calls2.iterdir())) == 5 - finished and not (out / ".study").exists()
    ref, calls3 = tmp_path / "ref", tmp_path / "calls3"
    calls3.mkdir()
    done = subprocess.run([sys.executable, "-c", script, str(ref), str(calls3), "0"], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    a, b = (json.loads((p / "stats.json").read_text())["sweep"] for p in (out, ref))
    assert a["headings_deg"] == b["headings_deg"] == [0.0, 10.0, 20.0, 30.0, 40.0] and a["stats"] == b["stats"]

"""The local process pool of shipid.execute: same results as in-process, a killed worker is retried, a task
that keeps killing its worker is recorded as failed without charging the others."""
import os
import signal
from pathlib import Path

import numpy as np

from shipid.execute import TaskFailure, run_tasks


def _work(task):
    rng = np.random.default_rng(task["seed"])             # the seed comes from the task, not the process
    return {"seed": task["seed"], "pid": os.getpid(), "values": rng.normal(size=50)}


def _die_once(task):
    """Kills its own worker process on the first attempt at task 2 (a marker file says it was tried)."""
    marker = Path(task["dir"]) / f"tried-{task['i']}"
    if task["i"] == task.get("victim", 2) and (task.get("always") or not marker.exists()):
        marker.touch()
        os.kill(os.getpid(), signal.SIGKILL)
    return {"i": task["i"], "square": task["i"] ** 2}


def test_pool_gives_the_in_process_bits():
    tasks = [{"seed": s} for s in range(6)]
    inline = run_tasks(_work, tasks, progress=False)
    pooled = run_tasks(_work, tasks, jobs=2, progress=False)
    legacy = run_tasks(_work, tasks, scheduler="processes:2", progress=False)
    for a, b, c in zip(inline, pooled, legacy):
        assert a["values"].tobytes() == b["values"].tobytes() == c["values"].tobytes()
    assert len({r["pid"] for r in pooled} - {os.getpid()}) >= 1 and inline[0]["pid"] == os.getpid()


def test_killed_worker_is_retried(tmp_path):
    tasks = [{"i": i, "dir": str(tmp_path)} for i in range(5)]
    res = run_tasks(_die_once, tasks, jobs=2, progress=False)
    assert [r["square"] for r in res] == [0, 1, 4, 9, 16]
    assert (tmp_path / "tried-2").exists()                # it did die once


def test_task_that_always_kills_its_worker_fails_alone(tmp_path, caplog):
    tasks = [{"i": i, "dir": str(tmp_path), "victim": 1, "always": True} for i in range(4)]
    with caplog.at_level("WARNING", logger="shipid.execute"):
        res = run_tasks(_die_once, tasks, jobs=2, retries=1, keys=[f"k{i}" for i in range(4)], progress=False)
    assert isinstance(res[1], TaskFailure) and res[1].error_type == "WorkerDied" and res[1].attempts == 2
    assert "exit code -9" in res[1].message and "k1" in caplog.text
    assert [res[i]["square"] for i in (0, 2, 3)] == [0, 4, 9]


def test_where_tasks_run_comes_from_the_arguments_then_the_environment(monkeypatch):
    from shipid.execute import resolve_backend

    monkeypatch.setenv("SHIPID_SCHEDULER", "processes:2")
    assert resolve_backend() == ("pool", 2)
    assert resolve_backend(jobs=1) == ("inline", None)                 # an explicit --jobs wins over the variable
    assert resolve_backend("tcp://10.0.0.5:8786", jobs=4) == ("dask", "tcp://10.0.0.5:8786")
    assert resolve_backend("inline") == ("inline", None) and resolve_backend("10.0.0.5:8786")[0] == "dask"
    pids = {r["pid"] for r in run_tasks(_work, [{"seed": s} for s in range(4)], progress=False)}
    assert os.getpid() not in pids
    monkeypatch.delenv("SHIPID_SCHEDULER")
    assert resolve_backend() == ("inline", None) and resolve_backend(jobs=3) == ("pool", 3)


def test_a_task_pickle_cannot_carry_fails_alone(caplog):
    """A task holding a local function cannot reach a worker process: that task is a failure naming the
    cause, the others run (before, the pool's protocol broke with a traceback)."""
    tasks = [{"seed": 0}, {"seed": 1, "bad": lambda: None}, {"seed": 2}]
    results = run_tasks(_work, tasks, jobs=2, progress=False)
    assert [r["seed"] for r in results if not isinstance(r, TaskFailure)] == [0, 2]
    fail = results[1]
    assert isinstance(fail, TaskFailure) and fail.error_type == "NotTransferable" and "jobs=1" in fail.message
    only_bad = run_tasks(_work, [tasks[1], tasks[1]], jobs=2, progress=False)
    assert all(isinstance(r, TaskFailure) for r in only_bad)

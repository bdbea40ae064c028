"""shipid.execute on a real Dask LocalCluster (scheduler and 2 workers as separate processes on 127.0.0.1):
a small capability sweep and a small DP heading sweep give the in-process bits, a worker killed mid-task is
retried by the scheduler, a task's error is recorded as its failure."""
import os
import signal
import sys
from pathlib import Path

import pytest

pytest.importorskip("dask.distributed")

from execute_helpers import capability_study, dp_options, same_frames  # noqa: E402

from shipid.execute import TaskFailure, run_tasks  # noqa: E402


_CLUSTER = """
import sys, time
from dask.distributed import LocalCluster
if __name__ == "__main__":
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None)
    print(cluster.scheduler_address, flush=True)
    sys.stdin.read()                  # until the test closes the pipe
    cluster.close()
"""


@pytest.fixture(scope="module")
def scheduler():
    """The address of a LocalCluster run in its own process (its scheduler, its two worker processes and its
    nannies are all outside the test process, which only holds a client while a test runs)."""
    import subprocess

    # as on a real cluster, the scheduler and workers import the task functions: this module's folder is on
    # their path (Dask pickles importable functions by reference)
    here = str(Path(__file__).resolve().parent)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH")) if p)}
    proc = subprocess.Popen([sys.executable, "-c", _CLUSTER], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                            env=env)
    try:
        address = proc.stdout.readline().strip()
        assert address.startswith("tcp://127.0.0.1:"), address
        yield address
    finally:
        proc.stdin.close()
        try:
            proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)


def test_capability_sweep_on_the_cluster_gives_the_local_bits(scheduler):
    from shipid.capability.sweep import run_study
    from shipid.capability.verify import verify_result

    study = capability_study()
    assert len(study.cases()) >= 3
    local = verify_result(study, run_study(study, progress=False))
    remote = verify_result(study, run_study(study, scheduler=scheduler, progress=False), scheduler)
    assert same_frames(local, remote) and local.summary == remote.summary


def test_dp_heading_sweep_on_the_cluster_gives_the_local_bits(scheduler):
    import json

    from shipid.dp.studies import heading_sweep_tasks

    opts = dp_options(headings=(0.0, 20.0, 40.0))
    local = heading_sweep_tasks(opts, "/", opts["sweep"], 60.0)
    remote = heading_sweep_tasks(opts, "/", opts["sweep"], 60.0, scheduler=scheduler)
    assert list(local.headings_deg) == list(remote.headings_deg) == [0.0, 20.0, 40.0]
    assert json.dumps(local.stats, sort_keys=True) == json.dumps(remote.stats, sort_keys=True)


def _die_once(task):
    """Kills its own Dask worker process on the first attempt at task 1 (a marker file tells the attempt)."""
    marker = Path(task["dir"]) / f"tried-{task['i']}"
    if task["i"] == 1 and not marker.exists():
        marker.touch()
        os.kill(os.getpid(), signal.SIGKILL)
    return {"i": task["i"], "cube": task["i"] ** 3, "pid": os.getpid()}


def _raises(x):
    if x == 1:
        raise RuntimeError("no convergence")
    return x


def test_killed_worker_is_retried_and_errors_are_recorded(scheduler, tmp_path):
    tasks = [{"i": i, "dir": str(tmp_path)} for i in range(4)]
    res = run_tasks(_die_once, tasks, scheduler=scheduler, progress=False)
    assert [r["cube"] for r in res] == [0, 1, 8, 27] and (tmp_path / "tried-1").exists()
    assert os.getpid() not in {r["pid"] for r in res}
    out = run_tasks(_raises, range(3), scheduler=scheduler, keys=["a", "b", "c"], progress=False)
    assert out[0] == 0 and out[2] == 2 and isinstance(out[1], TaskFailure)
    assert out[1].error == "RuntimeError: no convergence" and out[1].key == "b"

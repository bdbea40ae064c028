"""Running sweeps: in-process (default), a local process pool (``jobs=N``), or a Dask distributed cluster.

``run_tasks(fn, tasks)`` calls ``fn(task)`` for every task and returns the results in task order.  Tasks are
plain data and ``fn`` a plain importable function, so results are identical whichever way they run (seeds
come from the task, never from the process).

- where (:func:`~shipid.execute.runner.resolve_backend`): ``jobs=N`` (N > 1) a pool of N local processes,
  ``jobs=1`` in-process; ``scheduler="processes:N"`` the same pool; ``scheduler="tcp://HOST:8786"`` (or the
  ``SHIPID_SCHEDULER`` environment variable) a Dask cluster (:mod:`shipid.execute.cluster`; Dask is the
  optional extra ``shipid[scale]``, imported only then).
- nothing lost (:mod:`shipid.execute.store`): with a :class:`StudyStore` each finished case is written as it
  finishes (``STUDY_DIR/.study/<key>.h5``, atomically), a rerun loads those instead of recomputing them, and
  :meth:`StudyStore.finish` consolidates the study into ``STUDY_DIR/study.h5``.
- failures: a worker that dies mid-task is retried (``retries``, default 2; on Dask the scheduler's
  allowed-failures); a task that raises gives a :class:`TaskFailure` in its slot, the others go on, and the
  failures are logged at WARNING on the ``shipid.execute`` logger.
"""
from shipid.execute.codec import decode_result, encode_result
from shipid.execute.runner import TaskError, resolve_backend, run_tasks, single_threaded_blas, task_key
from shipid.execute.store import StudyStore, TaskFailure, read_study

__all__ = ["run_tasks", "task_key", "single_threaded_blas", "encode_result", "decode_result", "StudyStore",
           "TaskFailure", "TaskError", "read_study", "resolve_backend", "failures_of"]


def failures_of(results) -> list:
    """The :class:`TaskFailure` entries of a ``run_tasks`` result list, as plain dicts for a summary."""
    return [{k: v for k, v in r.to_dict().items() if k != "traceback"} for r in results if isinstance(r, TaskFailure)]

"""``run_tasks``: one function over many tasks, in task order, wherever it runs (see :mod:`shipid.execute`)."""
from __future__ import annotations

import hashlib
import json
import logging
import os
import sys
from pathlib import Path
from typing import Callable, Iterable

from shipid.errors import InputError, ShipIdError
from shipid.execute.store import StudyStore, TaskFailure

__all__ = ["run_tasks", "task_key", "single_threaded_blas", "TaskError", "resolve_backend"]

_log = logging.getLogger("shipid.execute")


class TaskError(ShipIdError, RuntimeError):
    """Tasks failed and the caller asked for ``on_error="raise"`` (or nothing was left to report):
    ``failures`` lists them (:class:`TaskFailure`)."""

    def __init__(self, message: str, failures=()):
        super().__init__(message)
        self.failures = list(failures)


def single_threaded_blas():
    """Context manager: BLAS/OpenMP pools limited to one thread (no-op without threadpoolctl).

    The capability kernels multiply matrices of a few thousand rows by 3–5 columns and the surrogate is a
    33×33 network: there the thread hand-offs of a multi-threaded BLAS cost more than they save (measured
    on 2 cores: the DNV L1 membership tests 8× slower, the MLP training 6–10× slower), and sweeps already
    run one case per worker.  Tasks use it so their bits do not depend on the BLAS threads of the process
    they run in.
    """
    import contextlib

    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl comes with scikit-learn
        return contextlib.nullcontext()
    return threadpool_limits(1)


def task_key(payload) -> str:
    """A stable short hash of a JSON-able description of a task (what it computes, not how)."""
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:20]


def resolve_backend(scheduler: str | None = None, jobs: int | None = None) -> tuple[str, object]:
    """("inline", None) | ("pool", N) | ("dask", address) from the arguments and ``SHIPID_SCHEDULER``.

    An explicit ``scheduler`` wins, then ``jobs``, then the environment variable; ``scheduler`` may be
    ``"inline"`` / ``"in-process"``, ``"processes"`` (one worker per core), ``"processes:N"`` or a Dask
    address (``tcp://HOST:8786``)."""
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise InputError(f"jobs = {jobs!r}", column="jobs", expected="a whole number ≥ 1 (1: in-process)")
    text = (scheduler or "").strip()
    if not text and jobs is None:
        text = os.environ.get("SHIPID_SCHEDULER", "").strip()
    if not text:
        return ("pool", jobs) if jobs and jobs > 1 else ("inline", None)
    if text in ("inline", "in-process", "none"):
        return "inline", None
    if text == "processes" or text.startswith("processes:"):
        n = text.split(":", 1)[1] if ":" in text else ""
        if n and not n.isdigit() or n == "0":
            raise InputError(f"scheduler '{text}'", column="--scheduler", expected="processes:N with N a whole number ≥ 1")
        n = int(n) if n else (os.cpu_count() or 1)
        return ("pool", n) if n > 1 else ("inline", None)
    from shipid.execute.cluster import is_dask_address

    if is_dask_address(text):
        return "dask", text
    raise InputError(f"cannot read scheduler '{text}'", column="--scheduler",
                     expected="tcp://HOST:8786 (a Dask scheduler), processes[:N], or inline")


def _progress(total: int, enabled: bool, desc: str):
    if not enabled or not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency, but never fail a sweep over a bar
        return None
    return tqdm(total=total, desc=desc, file=sys.stderr)


def _default_label(task, i):
    try:
        json.dumps(task, allow_nan=True)
        return task
    except (TypeError, ValueError):
        return {"index": i}


def run_tasks(fn: Callable, tasks: Iterable, scheduler: str | None = None, progress: bool = True,
              cache_dir: str | os.PathLike | None = None, keys: list[str] | None = None, desc: str = "cases", *,
              jobs: int | None = None, store: StudyStore | None = None, retries: int = 2, on_error: str = "record",
              labels: list | None = None) -> list:
    """Run ``fn`` over ``tasks`` and return the results in task order.

    - where: ``scheduler`` / ``jobs`` / ``SHIPID_SCHEDULER`` (:func:`resolve_backend`); in-process by default.
    - ``store`` (a :class:`StudyStore`) or ``cache_dir`` (a folder of case files) with one ``key`` per task:
      finished cases are loaded instead of recomputed, and each case is written as it finishes.
    - a task that raises, or whose worker died more than ``retries`` times, gives a :class:`TaskFailure` in
      its slot (logged at WARNING on ``shipid.execute``; saved as ``<key>.error.json`` and retried on the next
      run); ``on_error="raise"`` raises :class:`TaskError` instead once the others have finished.
    - ``labels``: one JSON-able description per task for the store (default: the task when it is JSON-able).
    """
    if on_error not in ("record", "raise"):
        raise InputError(f"on_error = {on_error!r}", column="on_error", expected="record | raise")
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise InputError(f"retries = {retries!r}", column="retries", expected="a whole number ≥ 0")
    tasks = list(tasks)
    kind, arg = resolve_backend(scheduler, jobs)
    if store is None and cache_dir is not None:
        store = StudyStore.in_folder(Path(cache_dir))
    if store is not None and (keys is None or len(keys) != len(tasks)):
        raise InputError("run_tasks: a store needs one key per task", column="keys",
                         expected=f"{len(tasks)} keys")
    if labels is not None and len(labels) != len(tasks):
        raise InputError("run_tasks: one label per task", column="labels", expected=f"{len(tasks)} labels")
    labels = labels if labels is not None else [_default_label(t, i) for i, t in enumerate(tasks)]
    results: list = [None] * len(tasks)
    todo = []
    for i in range(len(tasks)):
        if store is not None:
            store.note(keys[i], labels[i])
            ok, value = store.load(keys[i])
            if ok:
                results[i] = value
                continue
        todo.append(i)
    failures: list[TaskFailure] = []
    bar = _progress(len(tasks), progress, desc)
    if bar is not None:
        bar.update(len(tasks) - len(todo))

    def deliver(i, outcome, attempts):
        if outcome[0] == "ok":
            results[i] = outcome[1]
            if store is not None:
                try:
                    store.save(keys[i], labels[i], outcome[1])
                except Exception as exc:  # noqa: BLE001 - a result the store cannot hold fails its case, not the study
                    import traceback

                    outcome = ("error", "ResultNotStorable", f"the result cannot be written to the study store: "
                               f"{type(exc).__name__}: {exc}", traceback.format_exc())
        if outcome[0] != "ok":
            _, etype, message, tb = outcome
            fail = TaskFailure(keys[i] if keys is not None else None, labels[i], etype, message, tb, attempts, i)
            results[i] = fail
            failures.append(fail)
            _log.warning("%s %s failed after %d attempt(s): %s", desc, keys[i] if keys else f"#{i}", attempts, fail.error)
            if store is not None:
                try:
                    store.save_failure(fail)
                except Exception as exc:  # noqa: BLE001 - the failure stays in the result list and the log
                    _log.warning("%s %s: its failure record could not be written either: %s: %s", desc,
                                 keys[i] if keys else f"#{i}", type(exc).__name__, exc)
        if bar is not None:
            bar.update(1)

    items = [(i, tasks[i]) for i in todo]
    try:
        if not items:
            pass
        elif kind == "inline":
            from shipid.execute.local import run_inline

            run_inline(fn, items, deliver)
        elif kind == "pool":
            from shipid.execute.local import run_pool

            run_pool(fn, items, arg, retries, deliver)
        else:
            from shipid.execute.cluster import run_dask

            run_dask(fn, items, arg, retries, deliver)
    finally:
        if bar is not None:
            bar.close()
    if failures:
        _log.warning("%d of %d %s failed: %s", len(failures), len(tasks), desc,
                     "; ".join(f"{f.key or f'#{f.index}'} ({f.error})" for f in failures))
        if on_error == "raise":
            first = failures[0]
            raise TaskError(f"{len(failures)} of {len(tasks)} {desc} failed; first: {first.error}\n{first.traceback}",
                            failures)
    return results

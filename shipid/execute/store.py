"""The study store: every finished case on disk as it finishes, one HDF5 file for the finished study.

While a study runs, each finished case is one small file ``STUDY_DIR/.study/<key>.h5``, written under a
temporary name and renamed (a kill can lose at most the case being written, never corrupt a finished one:
no case ever shares a file with another).  A case that failed is ``<key>.error.json`` (error type, message,
traceback text, attempts) and is retried on the next run.  :meth:`StudyStore.finish` consolidates the cases
of the study into ``STUDY_DIR/study.h5`` (atomically) and removes ``.study/`` when every case succeeded;
with failures ``.study/`` stays, so a rerun retries only those.

Layout of a case (the root of ``<key>.h5``, or the group ``/cases/<key>`` of ``study.h5``):

- attributes ``key``, ``task`` (JSON text: what the case computes), ``result`` (JSON text of the result's
  structure, arrays referred to by name, see :mod:`shipid.execute.codec`);
- one dataset per array (numbers and booleans as they are, text as UTF-8 strings with the numpy dtype in
  the dataset's ``numpy_dtype`` attribute).

``study.h5`` has the root attributes ``schema`` (``"shipid.study/1"``), ``n_cases``, ``n_failures`` and a
group ``failures`` holding one column each (``key``, ``task``, ``error_type``, ``message``, ``traceback``,
``attempts``).  No pickle and no object arrays anywhere.
"""
from __future__ import annotations

import json
import logging
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shipid.atomic import atomic_path, atomic_write_json
from shipid.execute.codec import join, split

__all__ = ["StudyStore", "TaskFailure", "read_study", "CASE_SCHEMA", "STUDY_SCHEMA"]

CASE_SCHEMA = "shipid.study-case/1"
STUDY_SCHEMA = "shipid.study/1"
_log = logging.getLogger("shipid.execute")


@dataclass
class TaskFailure:
    """A task that did not give a result: its key, its description (``task``, JSON-able), the error's type,
    message and traceback text, and how many times it was attempted (a worker that died counts)."""

    key: str | None
    task: object
    error_type: str
    message: str
    traceback: str = ""
    attempts: int = 1
    index: int | None = None

    @property
    def error(self) -> str:
        return f"{self.error_type}: {self.message}"

    def to_dict(self) -> dict:
        return {"key": self.key, "task": self.task, "error_type": self.error_type, "message": self.message,
                "traceback": self.traceback, "attempts": self.attempts}

    def __bool__(self) -> bool:          # a failure in a result slot tests false, like a missing result
        return False


def _h5py():
    try:
        import h5py
    except ImportError as exc:  # pragma: no cover - h5py is a dependency
        from shipid.errors import InputError

        raise InputError("the study store needs h5py", column="h5py", expected="pip install h5py") from exc
    return h5py


def _write_entry(group, key: str, task_text: str, value) -> None:
    h5py = _h5py()
    meta, arrays = split(value)
    group.attrs["key"] = key
    group.attrs["task"] = task_text
    group.attrs["result"] = meta
    for name, arr in arrays.items():
        if arr.dtype.kind == "U":
            # h5py writes variable-length UTF-8 from Python str objects; the file holds plain strings
            ds = group.create_dataset(name, data=arr.astype(object), dtype=h5py.string_dtype("utf-8"))
            ds.attrs["numpy_dtype"] = arr.dtype.str
        else:
            group.create_dataset(name, data=arr)


def _read_entry(group) -> tuple[str, str, object]:
    """(key, task JSON text, result) of a case group."""
    arrays = {}
    for name, ds in group.items():
        if "numpy_dtype" in ds.attrs:
            raw = ds.asstr()[()]
            # reshaped: an empty text array of shape (0, 3) reads back as [] and would lose its shape
            arrays[name] = np.array(raw if isinstance(raw, str) else raw.tolist(),
                                    dtype=ds.attrs["numpy_dtype"]).reshape(ds.shape)
        else:
            arrays[name] = np.asarray(ds[()])
    return str(group.attrs["key"]), str(group.attrs["task"]), join(str(group.attrs["result"]), arrays)


def _task_text(task) -> str:
    try:
        return json.dumps(task, sort_keys=True, allow_nan=True)
    except (TypeError, ValueError):
        return json.dumps(repr(task))


@dataclass
class StudyStore:
    """The store of one study in ``study_dir`` (see the module docstring).  ``cases_dir`` defaults to
    ``study_dir/.study``; ``seen`` and ``failures`` collect what the runs of this process asked for, in
    order, for :meth:`finish`."""

    study_dir: Path
    cases_dir: Path | None = None
    seen: dict = field(default_factory=dict)          # key -> task description
    failures: dict = field(default_factory=dict)      # key -> TaskFailure

    def __post_init__(self):
        self.study_dir = Path(self.study_dir)
        self.cases_dir = Path(self.cases_dir) if self.cases_dir is not None else self.study_dir / ".study"
        self._final = None

    @classmethod
    def in_folder(cls, cases_dir) -> "StudyStore":
        """A store whose case files live directly in ``cases_dir`` (``run_tasks(cache_dir=...)``)."""
        cases_dir = Path(cases_dir)
        return cls(cases_dir.parent, cases_dir)

    @property
    def path(self) -> Path:
        """The consolidated file, ``study_dir/study.h5``."""
        return self.study_dir / "study.h5"

    def case_path(self, key: str) -> Path:
        return self.cases_dir / f"{key}.h5"

    def error_path(self, key: str) -> Path:
        return self.cases_dir / f"{key}.error.json"

    # --- while the study runs -------------------------------------------------------------------
    def load(self, key: str):
        """(True, result) of a finished case (from ``.study/`` or a previous ``study.h5``), else (False, None).
        A damaged case file counts as not finished (it is recomputed)."""
        h5py = _h5py()
        path = self.case_path(key)
        if path.exists():
            try:
                with h5py.File(path, "r") as f:
                    return True, _read_entry(f)[2]
            except (OSError, ValueError, KeyError) as exc:
                _log.warning("damaged case file %s (%s): recomputing it", path, exc)
        if self.path.exists():
            try:
                if self._final is None:
                    with h5py.File(self.path, "r") as f:
                        self._final = set(f["cases"]) if "cases" in f else set()
                if key in self._final:
                    with h5py.File(self.path, "r") as f:
                        return True, _read_entry(f["cases"][key])[2]
            except (OSError, ValueError, KeyError) as exc:
                _log.warning("unreadable study file %s (%s): its cases are recomputed", self.path, exc)
                self._final = set()
        return False, None

    def note(self, key: str, task) -> None:
        """Remember that this study has the case ``key`` (described by ``task``)."""
        self.seen[key] = task

    def save(self, key: str, task, value) -> None:
        """Write a finished case (atomically) and clear an earlier failure of it."""
        h5py = _h5py()
        self.seen[key] = task
        self.failures.pop(key, None)
        with atomic_path(self.case_path(key), suffix=".h5") as tmp:
            with h5py.File(tmp, "w") as f:
                f.attrs["schema"] = CASE_SCHEMA
                _write_entry(f, key, _task_text(task), value)
        err = self.error_path(key)
        if err.exists():
            err.unlink(missing_ok=True)

    def save_failure(self, failure: TaskFailure) -> None:
        self.seen[failure.key] = failure.task
        self.failures[failure.key] = failure
        atomic_write_json(self.error_path(failure.key), _plain_json(failure.to_dict()))

    # --- at the end -----------------------------------------------------------------------------
    def finish(self) -> Path:
        """Consolidate the cases this process saw into ``study.h5`` (atomically); remove ``.study/`` when
        none failed.  Returns the path of ``study.h5``."""
        h5py = _h5py()
        entries = []
        for key, task in self.seen.items():
            if key in self.failures:
                continue
            ok, value = self.load(key)
            if not ok:            # finished in an earlier process but lost since: count it as failed
                self.failures[key] = TaskFailure(key, task, "MissingCase", f"case file {self.case_path(key)} is gone")
                continue
            entries.append((key, task, value))
        with atomic_path(self.path, suffix=".h5") as tmp:
            with h5py.File(tmp, "w") as f:
                f.attrs["schema"] = STUDY_SCHEMA
                f.attrs["n_cases"] = len(entries)
                f.attrs["n_failures"] = len(self.failures)
                cases = f.create_group("cases")
                for key, task, value in entries:
                    _write_entry(cases.create_group(key), key, _task_text(task), value)
                fail = f.create_group("failures")
                rows = [x.to_dict() for x in self.failures.values()]
                text = h5py.string_dtype("utf-8")
                for col in ("key", "task", "error_type", "message", "traceback"):
                    vals = [_task_text(r[col]) if col == "task" else str(r[col]) for r in rows]
                    fail.create_dataset(col, data=np.array(vals, dtype=object) if vals else np.zeros(0, dtype=object),
                                        dtype=text)
                fail.create_dataset("attempts", data=np.array([int(r["attempts"]) for r in rows], dtype=np.int64))
        self._final = None
        if not self.failures and self.cases_dir.exists():
            shutil.rmtree(self.cases_dir, ignore_errors=True)
        return self.path

    def discard(self) -> None:
        """Remove ``.study/`` (a run that failed before its results are worth keeping)."""
        shutil.rmtree(self.cases_dir, ignore_errors=True)


def _plain_json(obj):
    from shipid.atomic import plain

    return plain(obj)


def read_study(path) -> dict:
    """``study.h5`` as plain data: ``{"schema", "cases": {key: {"task": ..., "result": ...}}, "failures": [...]}``."""
    h5py = _h5py()
    out = {"cases": {}, "failures": []}
    with h5py.File(Path(path), "r") as f:
        out["schema"] = str(f.attrs.get("schema", ""))
        for key in f["cases"]:
            k, task, value = _read_entry(f["cases"][key])
            out["cases"][k] = {"task": json.loads(task), "result": value}
        fail = f["failures"]
        cols = {c: (fail[c].asstr()[()].tolist() if c != "attempts" else fail[c][()].tolist()) for c in fail}
        for i in range(len(cols.get("key", []))):
            row = {c: cols[c][i] for c in cols}
            row["task"] = json.loads(row["task"])
            out["failures"].append(row)
    return out


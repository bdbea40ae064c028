"""Running sweeps: in-process (default), a local process pool, or a Dask distributed cluster.

``run_tasks(fn, tasks)`` calls ``fn(task)`` for every task and returns the results in task order.
Results are identical whichever way they run: tasks carry everything they need and ``fn`` is pure.
With ``cache_dir`` each finished task is written as it finishes (``cache_dir/<key>.npz``, atomically),
and a rerun of an interrupted sweep loads those instead of recomputing them.  Results must be
JSON-serialisable for the cache: the structure goes into the file as JSON text, and every long list of
one type (numbers, strings, booleans) as a numpy array beside it (no pickle; about 15× faster to write
than the JSON of the same result, and exact: the decoded value equals the result).

The scheduler address comes from ``scheduler`` or the ``SHIPID_SCHEDULER`` environment variable, e.g.
``tcp://10.0.0.5:8786``; ``"processes"`` or ``"processes:N"`` asks for a local pool of N workers.
Dask is an optional extra (``pip install 'shipid[scale]'``) imported only when a cluster is asked for.
"""
from __future__ import annotations

import hashlib
import io
import json
import os
import sys
import zipfile
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from shipid.atomic import atomic_write_bytes

__all__ = ["run_tasks", "task_key", "single_threaded_blas"]


def single_threaded_blas():
    """Context manager: BLAS/OpenMP pools limited to one thread (no-op without threadpoolctl).

    The capability kernels multiply matrices of a few thousand rows by 3–5 columns and the surrogate is a
    33×33 network: there the thread hand-offs of a multi-threaded BLAS cost more than they save (measured
    on 2 cores: the DNV L1 membership tests 8× slower, the MLP training 6–10× slower), and sweeps already
    run one case per worker.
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


_ARRAY_MIN = 16      # shorter lists stay in the JSON text


def _list_kind(items: list):
    """The array kind of a list that holds one type only ("f", "fz": floats with None, "i", "b", "s"), else None."""
    kinds = {type(x) for x in items}
    if kinds == {float}:
        return "f"
    if kinds == {int}:
        return "i"
    if kinds == {bool}:
        return "b"
    if kinds == {str}:
        return "s"
    if kinds == {float, type(None)} and not any(x != x for x in items if x is not None):
        return "fz"                           # None ↔ NaN, so there must be no NaN of its own
    return None


def encode_result(value) -> bytes:
    """A JSON-able value (numpy arrays allowed: they come back as arrays) as the bytes of an ``.npz`` file:
    JSON text for the structure, arrays for numpy arrays and long lists."""
    arrays = {}

    def walk(obj):
        if isinstance(obj, dict):
            return {k: walk(v) for k, v in obj.items()}
        if isinstance(obj, np.ndarray):
            if obj.dtype.kind in "fiubU":
                name = f"a{len(arrays)}"
                arrays[name] = obj
                return {"__array__": name, "kind": "nd"}
            obj = obj.tolist()
        if isinstance(obj, (list, tuple)):
            kind = _list_kind(obj) if len(obj) >= _ARRAY_MIN else None
            if kind is None:
                return [walk(v) for v in obj]
            name = f"a{len(arrays)}"
            if kind == "fz":
                arrays[name] = np.array([np.nan if x is None else x for x in obj], dtype=np.float64)
            else:
                arrays[name] = np.array(obj, dtype={"f": np.float64, "i": np.int64, "b": np.bool_, "s": np.str_}[kind])
            return {"__array__": name, "kind": kind}
        return obj

    meta = json.dumps(walk(value), allow_nan=True)
    buf = io.BytesIO()
    np.savez(buf, __meta__=np.frombuffer(meta.encode("utf-8"), dtype=np.uint8), **arrays)
    return buf.getvalue()


def decode_result(data) -> object:
    """The inverse of :func:`encode_result` (``data``: bytes or a path); never unpickles."""
    with np.load(io.BytesIO(data) if isinstance(data, bytes) else data, allow_pickle=False) as npz:
        meta = json.loads(npz["__meta__"].tobytes().decode("utf-8"))
        arrays = {k: npz[k] for k in npz.files if k != "__meta__"}

    def walk(obj):
        if isinstance(obj, dict):
            if set(obj) == {"__array__", "kind"} and obj["__array__"] in arrays:
                a = arrays[obj["__array__"]]
                if obj["kind"] == "nd":
                    return a
                if obj["kind"] == "fz":
                    out = a.tolist()
                    return [None if x != x else x for x in out]
                return a.tolist()
            return {k: walk(v) for k, v in obj.items()}
        if isinstance(obj, list):
            return [walk(v) for v in obj]
        return obj

    return walk(meta)


def _progress(total: int, enabled: bool, desc: str):
    if not enabled or not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency, but never fail a sweep over a bar
        return None
    return tqdm(total=total, desc=desc, file=sys.stderr)


def run_tasks(fn: Callable, tasks: Iterable, scheduler: str | None = None, progress: bool = True,
              cache_dir: str | os.PathLike | None = None, keys: list[str] | None = None, desc: str = "cases") -> list:
    """Run ``fn`` over ``tasks``; see the module docstring.  ``keys`` (one per task) name cache entries."""
    tasks = list(tasks)
    results: list = [None] * len(tasks)
    cache = Path(cache_dir) if cache_dir is not None else None
    if cache is not None and keys is None:
        raise ValueError("run_tasks: cache_dir needs one key per task")
    todo = []
    for i in range(len(tasks)):
        if cache is not None:
            path = cache / f"{keys[i]}.npz"
            if path.exists():
                try:
                    results[i] = decode_result(path)
                    continue
                except (OSError, ValueError, KeyError, zipfile.BadZipFile):
                    pass          # a damaged entry is recomputed
        todo.append(i)
    bar = _progress(len(tasks), progress, desc)
    if bar is not None:
        bar.update(len(tasks) - len(todo))

    def done(i, value):
        results[i] = value
        if cache is not None:
            atomic_write_bytes(cache / f"{keys[i]}.npz", encode_result(value))
        if bar is not None:
            bar.update(1)

    scheduler = scheduler or os.environ.get("SHIPID_SCHEDULER") or None
    try:
        if not todo:
            pass
        elif scheduler is None or scheduler in ("inline", "in-process"):
            for i in todo:
                done(i, fn(tasks[i]))
        elif scheduler.startswith("processes"):
            from concurrent.futures import ProcessPoolExecutor, as_completed

            workers = int(scheduler.split(":", 1)[1]) if ":" in scheduler else None
            with ProcessPoolExecutor(max_workers=workers) as pool:
                futures = {pool.submit(fn, tasks[i]): i for i in todo}
                for fut in as_completed(futures):
                    done(futures[fut], fut.result())
        else:
            try:
                from dask.distributed import Client, as_completed as dask_completed
            except ImportError as exc:
                from shipid.errors import InputError

                raise InputError("a Dask scheduler was given but dask.distributed is not installed",
                                 column="scheduler", expected="pip install 'shipid[scale]' (dask[distributed]), or no --scheduler") from exc
            with Client(scheduler) as client:
                futures = client.map(fn, [tasks[i] for i in todo], pure=False)
                index = {f.key: i for f, i in zip(futures, todo)}
                for fut in dask_completed(futures):
                    done(index[fut.key], fut.result())
    finally:
        if bar is not None:
            bar.close()
    return results

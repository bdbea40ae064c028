"""Running tasks on this machine: in-process, or on a pool of local worker processes that survives the
death of a worker.

The pool is a few processes each fed one task at a time over its own pipe, so when a worker dies (killed,
out of memory, a crash in compiled code) the parent knows exactly which task it was running: that task is
resubmitted to a fresh worker, at most ``retries`` times, then recorded as failed; the other tasks are not
charged.  (``concurrent.futures.ProcessPoolExecutor`` breaks as a whole on a worker death and cannot say
whose task killed it.)

Workers are forked when the parent has no other threads (start-up in milliseconds, the parent's imports
and compiled casadi functions shared), else started by a fork server (a clean single-threaded parent:
forking a multi-threaded process can deadlock).  ``SHIPID_START_METHOD`` (fork | forkserver | spawn)
overrides the choice.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import signal
import sys
import threading
import traceback
from collections import deque
from multiprocessing.connection import wait

__all__ = ["call_guarded", "run_inline", "run_pool", "start_method"]


def call_guarded(fn, task):
    """``("ok", fn(task))``, or ``("error", type name, message, traceback text)`` when it raises an Exception
    (an interruption, KeyboardInterrupt or SystemExit, is not caught)."""
    try:
        return ("ok", fn(task))
    except Exception as exc:  # noqa: BLE001 - any error of a task is recorded, and the study goes on
        return ("error", type(exc).__name__, str(exc), traceback.format_exc())


def run_inline(fn, items, deliver) -> None:
    """Run ``fn`` over ``items`` ([(index, task)]) in this process; ``deliver(index, outcome, attempts)``."""
    for i, task in items:
        deliver(i, call_guarded(fn, task), 1)


def start_method() -> str:
    forced = os.environ.get("SHIPID_START_METHOD", "").strip().lower()
    if forced:
        if forced not in mp.get_all_start_methods():
            from shipid.errors import InputError

            raise InputError(f"unknown process start method '{forced}'", column="SHIPID_START_METHOD",
                             expected=" | ".join(mp.get_all_start_methods()))
        return forced
    if "fork" in mp.get_all_start_methods() and threading.active_count() == 1:
        return "fork"
    return "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"


def _die_with_parent() -> None:
    """On Linux, have the kernel send SIGTERM to this worker when its parent dies (a parent killed with SIGKILL
    mid-sweep must not leave a worker computing an hour-long task for nobody)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGTERM), 0, 0, 0)     # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):  # pragma: no cover - no prctl: the closed pipe still stops the worker
        pass


def _worker_main(conn) -> None:
    """A worker: receive (index), then (fn, task); answer (index, outcome); stop on None or a closed pipe."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # the parent decides what an interruption stops
    _die_with_parent()
    while True:
        try:
            index = conn.recv()
        except (EOFError, OSError):
            return
        if index is None:
            return
        try:
            fn, task = conn.recv()
        except (EOFError, OSError):
            return
        except Exception as exc:  # noqa: BLE001 - e.g. the function cannot be imported here
            outcome = ("error", type(exc).__name__, f"the task could not be received by the worker: {exc}",
                       traceback.format_exc())
        else:
            outcome = call_guarded(fn, task)
        try:
            conn.send((index, outcome))
        except (EOFError, OSError, BrokenPipeError):
            return
        except Exception as exc:  # noqa: BLE001 - a result that cannot be sent back
            conn.send((index, ("error", type(exc).__name__, f"the result could not be sent back: {exc}",
                               traceback.format_exc())))


class NotTransferable(Exception):
    """A task or its function that pickle cannot carry to a worker process."""


class _Worker:
    def __init__(self):
        ctx = mp.get_context(start_method())
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child,), daemon=True, name="shipid-worker")
        self.proc.start()
        child.close()
        self.index = None                 # the task it runs, or None when idle

    def send(self, index, fn, task) -> None:
        """Hand task ``index`` to this worker; :class:`NotTransferable` (the worker stays idle) when the
        function or task cannot be pickled."""
        from multiprocessing.reduction import ForkingPickler

        try:
            data = bytes(ForkingPickler.dumps((fn, task)))      # before anything is sent: the protocol stays whole
        except Exception as exc:  # noqa: BLE001 - pickle raises TypeError, AttributeError, PicklingError, ...
            raise NotTransferable(f"{type(exc).__name__}: {exc}") from exc
        self.index = index
        self.conn.send(index)
        self.conn.send_bytes(data)

    def stop(self, now: bool) -> None:
        if not now:
            try:
                self.conn.send(None)
            except (OSError, BrokenPipeError):
                pass
            self.proc.join(5.0)
        if self.proc.is_alive():
            self.proc.terminate()
            self.proc.join(2.0)
        if self.proc.is_alive():                          # pragma: no cover - a worker stuck in C code
            self.proc.kill()
            self.proc.join(1.0)
        self.conn.close()


def run_pool(fn, items, jobs: int, retries: int, deliver) -> None:
    """Run ``fn`` over ``items`` ([(index, task)]) on ``jobs`` worker processes; ``deliver(index, outcome,
    attempts)`` in the parent as each finishes.  A task whose worker died is resubmitted up to ``retries``
    times, then delivered as ``("died", "WorkerDied", message, "")``."""
    tasks = dict(items)
    pending = deque(i for i, _ in items)
    attempts = {i: 0 for i in tasks}
    workers = []
    clean = False
    try:
        workers = [_Worker() for _ in range(min(jobs, len(pending)))]
        while pending or any(w.index is not None for w in workers):
            for w in workers:
                while w.index is None and pending:       # a task that cannot be sent leaves the worker idle
                    i = pending.popleft()
                    attempts[i] += 1
                    try:
                        w.send(i, fn, tasks[i])
                    except NotTransferable as exc:
                        deliver(i, ("error", "NotTransferable", "the task cannot be sent to a worker process "
                                    f"(run it in-process, jobs=1): {exc}", ""), attempts[i])
                        continue
                    except (OSError, BrokenPipeError):
                        pass                          # the worker is gone: noticed below through its sentinel
            busy = [w for w in workers if w.index is not None]
            if not busy:
                continue                              # nothing running (every task left could not be sent)
            ready = set(wait([w.conn for w in busy] + [w.proc.sentinel for w in busy]))
            for k, w in enumerate(workers):
                if w.index is None or (w.conn not in ready and w.proc.sentinel not in ready):
                    continue
                got = None
                if w.conn in ready or w.conn.poll():
                    try:
                        got = w.conn.recv()
                    except (EOFError, OSError):
                        got = None
                if got is not None:
                    i, outcome = got
                    w.index = None
                    deliver(i, outcome, attempts[i])
                    continue
                # the worker died while running task i
                i = w.index
                w.proc.join(1.0)
                code = w.proc.exitcode
                w.index = None
                w.stop(now=True)
                workers[k] = _Worker()
                if attempts[i] <= retries:
                    pending.appendleft(i)
                else:
                    deliver(i, ("died", "WorkerDied", f"the worker process running it died (exit code {code}) "
                                f"on each of {attempts[i]} attempts", ""), attempts[i])
        clean = True
    finally:
        for w in workers:
            w.stop(now=not clean)

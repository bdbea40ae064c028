"""Running tasks on a Dask distributed cluster (``--scheduler tcp://HOST:8786`` or ``SHIPID_SCHEDULER``).

The same guarded call as the local pool runs on the workers, so a task's error comes back as data (type,
message, traceback) and the study goes on.  A worker that dies mid-task is the scheduler's to handle: it
reruns the task elsewhere up to its ``distributed.scheduler.allowed-failures`` (default 3), then the task
raises ``KilledWorker``, which is recorded as the task's failure.  ``retries`` is handed to
``client.map`` for the errors that escape the guard (a result that cannot be deserialised, a worker
that cannot import the function).
"""
from __future__ import annotations

import functools
import uuid

from shipid.errors import InputError
from shipid.execute.local import call_guarded

__all__ = ["run_dask", "is_dask_address"]


def is_dask_address(text: str) -> bool:
    """True for ``tcp://…``, ``tls://…``, ``ucx://…``, ``inproc://…`` and a bare ``HOST:PORT``."""
    if "://" in text:
        return text.split("://", 1)[0] in ("tcp", "tls", "ucx", "inproc", "ws", "wss")
    host, _, port = text.rpartition(":")
    return bool(host) and port.isdigit()


def run_dask(fn, items, address: str, retries: int, deliver, timeout: float = 20.0) -> None:
    """Run ``fn`` over ``items`` ([(index, task)]) through the scheduler at ``address``; ``deliver(index,
    outcome, attempts)`` as each finishes (in the order they finish)."""
    try:
        from dask.distributed import Client, as_completed
        from distributed.scheduler import KilledWorker
    except ImportError as exc:
        raise InputError("a Dask scheduler was given but dask.distributed is not installed", column="--scheduler",
                         expected="pip install 'shipid[scale]' (dask[distributed]), or no --scheduler") from exc
    try:
        client = Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {address}: {exc}", column="--scheduler",
                         expected="the address of a running dask scheduler, e.g. tcp://HOST:8786") from exc
    run_id = uuid.uuid4().hex[:8]
    with client:
        indices = [i for i, _ in items]
        futures = client.map(functools.partial(call_guarded, fn), [t for _, t in items], pure=False,
                             key=[f"shipid-task-{run_id}-{i}" for i in indices], retries=retries)
        index = {f.key: i for f, i in zip(futures, indices)}
        try:
            for fut in as_completed(futures, loop=client.loop):
                i = index[fut.key]
                try:
                    outcome, attempts = fut.result(), 1
                except KilledWorker as exc:
                    attempts = int(getattr(exc, "allowed_failures", 0)) + 1
                    outcome = ("died", "KilledWorker", f"the workers running it died on each of {attempts} attempts "
                               f"(last: {getattr(exc, 'last_worker', None)})", "")
                except Exception as exc:  # noqa: BLE001 - an error that escaped the guard: recorded as the task's
                    import traceback

                    outcome, attempts = ("error", type(exc).__name__, str(exc), traceback.format_exc()), 1 + retries
                deliver(i, outcome, attempts)
                fut.release()
        except BaseException:
            client.cancel(futures)                # an interruption: leave nothing running on the cluster
            raise

"""Whose output folder is it: a run never mixes its files with an earlier run's.

:func:`claim_output` is the one rule every command that writes a folder follows:

- an absent or empty folder is taken;
- a folder that holds only an unfinished study's case store (``.study/`` folders, written case by case by
  :mod:`shipid.execute` and removed when the study finished) is taken too: the same command resumes it;
- any other non-empty folder is refused (:class:`OutputExistsError`, exit status 2) unless ``overwrite``:
  then the old folder is moved aside, the run writes a new one, and the old one is deleted only when the run
  succeeded (a failed run puts it back as it was).  The old folder's case stores (``.study/``, kept by a
  study some of whose cases failed) are copied into the new one: their entries are keyed on the inputs and
  settings of each case, so the rerun loads the finished cases and computes only the rest.  When the new run
  is interrupted or fails, the cases it finished are carried back into the old folder the same way.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from shipid.errors import InputError

__all__ = ["OutputExistsError", "OutputBusyError", "claim_output", "check_output", "output_state", "RESUMABLE"]

RESUMABLE = (".study", ".cases")
"""Folders of an unfinished study's finished cases (``.cases``: the store of shipid ≤ 0.1's capability sweep)."""


class OutputExistsError(InputError):
    """The output folder holds an earlier run's files."""


def output_state(folder: str | os.PathLike) -> str:
    """"absent", "empty", "resumable" (only unfinished studies' stores) or "used" (anything else)."""
    folder = Path(folder)
    if not folder.exists():
        return "absent"
    if not folder.is_dir():
        return "used"
    # a temporary file of a write that was killed (shipid.atomic: ".NAME.XXXX.tmp") is no earlier run's output
    files = [p for p in folder.rglob("*") if not p.is_dir() and not _leftover(p)]
    if not files:
        return "empty"
    if all(any(part in RESUMABLE for part in p.relative_to(folder).parts[:-1]) for p in files):
        return "resumable"
    return "used"


def _leftover(path: Path) -> bool:
    return path.name.startswith(".") and path.name.endswith(".tmp")


def check_output(folder: str | os.PathLike, overwrite: bool = False, option: str = "--output") -> str:
    """Raise :class:`OutputExistsError` now if :func:`claim_output` would refuse ``folder``; returns its state.
    (A command checks before its long work, and claims when it writes.)"""
    folder = Path(folder)
    state = output_state(folder)
    if state == "used" and not folder.is_dir():
        raise OutputExistsError(f"{folder} exists and is not a folder", column=option, expected="a folder path (or a new name)")
    if state == "used" and not overwrite:
        raise OutputExistsError(f"the output folder {folder} already holds the files of an earlier run", column=option,
                                expected="a new or empty folder, or --overwrite to replace that one whole")
    return state


class OutputBusyError(InputError):
    """Another run is writing into the output folder."""


@contextlib.contextmanager
def _exclusive(folder: Path, option: str):
    """One run at a time per output folder: an advisory lock on ``.NAME.lock`` beside it (the folder itself
    is moved and replaced), removed when the run ends.  Two runs on one folder would delete each other's
    case stores and outputs."""
    try:
        import fcntl
    except ImportError:                          # pragma: no cover - not POSIX: no lock
        yield
        return
    made = [d for d in (folder.parent, *folder.parent.parents) if not d.exists()]
    folder.parent.mkdir(parents=True, exist_ok=True)
    lock = folder.parent / f".{folder.name}.lock"
    with open(lock, "a+") as handle:
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.seek(0)
            who = handle.read().strip() or "?"
            raise OutputBusyError(f"another shipid run (process {who}) is writing into {folder}", column=option,
                                  expected="another output folder, or wait for that run to end") from None
        handle.seek(0)
        handle.truncate()
        handle.write(str(os.getpid()))
        handle.flush()
        try:
            yield
        finally:
            lock.unlink(missing_ok=True)       # still held: a run waiting for it sees it free only after this
            for d in made:                     # a failed run leaves no folder it made only for its output
                with contextlib.suppress(OSError):
                    d.rmdir()


@contextlib.contextmanager
def claim_output(folder: str | os.PathLike, overwrite: bool = False, option: str = "--output"):
    """Hold ``folder`` for one run (see the module docstring and :func:`_exclusive`); yields its path."""
    folder = Path(folder)
    with _exclusive(folder, option):
        with _claimed(folder, overwrite, option) as claimed:
            yield claimed


@contextlib.contextmanager
def _claimed(folder: Path, overwrite: bool, option: str):
    state = check_output(folder, overwrite, option)
    aside = None
    if state == "used":
        folder.parent.mkdir(parents=True, exist_ok=True)
        aside = Path(tempfile.mkdtemp(prefix=f".{folder.name}.old.", dir=folder.parent))
        os.replace(folder, aside / folder.name)
        _carry_case_stores(aside / folder.name, folder)
    try:
        yield folder
    except BaseException:
        if aside is not None:
            # the earlier run's folder comes back whole, without this run's partial files but with the cases
            # this run finished (an interrupted study keeps its .study/: the rerun resumes from them)
            if folder.is_dir():
                _carry_case_stores(folder, aside / folder.name)
            shutil.rmtree(folder, ignore_errors=True)
            os.replace(aside / folder.name, folder)
            shutil.rmtree(aside, ignore_errors=True)
        raise
    if aside is not None:
        shutil.rmtree(aside, ignore_errors=True)


def _carry_case_stores(old: Path, new: Path) -> None:
    """Copy every case-store folder (:data:`RESUMABLE`) of ``old`` to the same place under ``new``."""
    for store in sorted(p for p in old.rglob("*") if p.is_dir() and p.name in RESUMABLE):
        if any(part in RESUMABLE for part in store.relative_to(old).parts[:-1]):
            continue                              # inside a store already copied
        shutil.copytree(store, new / store.relative_to(old), dirs_exist_ok=True)

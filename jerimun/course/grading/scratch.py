"""The grader's scratch folders: made private and locked, swept when a killed run left one.

A grading run (the grader, or a dask worker's task) writes the spliced notebooks and their hidden
checks (``*.secret.json``, until the pytest plugin deletes them) into a folder of its own under
the temporary directory. The run holds an ``flock`` on ``<folder>/.lock`` for as long as it
lives; the kernel drops it when the run dies, however it dies (SIGKILL included). The next run
on that machine removes every such folder of this user that nobody holds: hidden checks never
outlive a killed worker by more than one run.

>>> folder, lock = make_scratch()
>>> sweep_scratch() >= 0 and folder.is_dir()  # held: never swept
True
>>> lock.close(); sweep_scratch(folder.parent) >= 1 and not folder.exists()
True
"""

from __future__ import annotations

import fcntl
import os
import shutil
import tempfile
from pathlib import Path
from typing import IO

__all__ = ["PREFIX", "make_scratch", "sweep_scratch"]

PREFIX = "jerimun-grade-"
_LOCK = ".lock"


def make_scratch(base: str | Path | None = None) -> tuple[Path, IO[bytes]]:
    """A new private scratch folder and the open, locked file that marks it in use (close it
    after removing the folder)."""
    folder = Path(tempfile.mkdtemp(prefix=f"{PREFIX}{os.getpid()}-", dir=base)).resolve()
    lock = open(folder / _LOCK, "wb")  # noqa: SIM115 (held for the run's life)
    fcntl.flock(lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    return folder, lock


def sweep_scratch(base: str | Path | None = None) -> int:
    """Remove this user's scratch folders in ``base`` (default: the temporary directory) that no
    living run holds; how many were removed."""
    top = Path(base or tempfile.gettempdir())
    removed = 0
    try:
        entries = list(os.scandir(top))
    except OSError:
        return 0
    for entry in entries:
        if not entry.name.startswith(PREFIX):
            continue
        try:
            st = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        if not entry.is_dir(follow_symlinks=False) or st.st_uid != os.geteuid():
            continue
        try:  # a folder without a lock file is not one of ours: never touched
            fd = os.open(os.path.join(entry.path, _LOCK), os.O_RDONLY | os.O_NOFOLLOW)
        except OSError:
            continue
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                continue  # a living run holds it
            shutil.rmtree(entry.path, ignore_errors=True)
            removed += not os.path.exists(entry.path)
        finally:
            os.close(fd)
    return removed

"""Reading one submitted file defensively: a student's file can refuse to be read, never hang or
flood the grader.

A submission is read only if it is a regular file reached without a symbolic link from the
submissions root (every part of its path is checked with ``lstat``), whose real path is inside
that root; it is opened non-blocking (a FIFO never waits for a writer), checked again on the open
descriptor (the same file, still regular) and read once, up to a size cap. A UTF-8 byte-order
mark is accepted; JSON nested past what the parser can follow is refused, not a crash. Every
refusal is an :class:`Unreadable` whose message says what was refused and why.

>>> import tempfile, os
>>> root = Path(tempfile.mkdtemp())
>>> _ = (root / "ann.ipynb").write_bytes(b'\\xef\\xbb\\xbf{"cells": []}')
>>> load_notebook(root / "ann.ipynb", root)
{'cells': []}
>>> os.symlink("/dev/zero", root / "bob.ipynb")
>>> try:
...     load_notebook(root / "bob.ipynb", root)
... except Unreadable as exc:
...     print(exc)
refused: bob.ipynb is a symbolic link (to /dev/zero), not followed
>>> _ = (root / "deep.ipynb").write_text("[" * 100_000)
>>> try:
...     load_notebook(root / "deep.ipynb", root)
... except Unreadable as exc:
...     print(exc)
not a readable notebook: nested too deeply to be a notebook
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path
from typing import Any

__all__ = ["MAX_BYTES", "Unreadable", "file_kind", "load_notebook", "read_capped"]

#: the largest submission file read, bytes
MAX_BYTES = 50_000_000


class Unreadable(Exception):
    """A submission that is not a notebook, or was refused; its row's status is ``corrupt``."""


def file_kind(mode: int) -> str:
    """What a non-regular file is, in words.

    >>> file_kind(stat.S_IFIFO), file_kind(stat.S_IFCHR)
    ('a FIFO (named pipe)', 'a device')
    """
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a regular file" if stat.S_ISREG(mode) else "not a regular file"


def _link_text(path: str) -> str:
    try:
        target = os.readlink(path)
    except OSError:
        return ""
    target = "".join(c if c.isprintable() else "?" for c in target)
    return f" (to {target[:120]})"


def _check_path(path: Path, root: Path | None) -> os.stat_result:
    """``lstat`` of ``path`` once every part of it below ``root`` is a real folder (no link)."""
    full = Path(os.path.abspath(path))
    parts: list[Path] = [full]
    top = Path(os.path.abspath(root)) if root is not None else None  # (a relative root: cwd's)
    if top is not None:
        if top != full and top not in full.parents:
            raise Unreadable(f"refused: {path} is outside the submissions folder")
        parts = [full, *[p for p in full.parents if p == top or top in p.parents]]
        parts = [p for p in parts if p != top]
    for part in reversed(parts):  # from the root down
        shown = part.relative_to(top).as_posix() if top is not None else part.name
        try:
            st = os.lstat(part)
        except OSError as exc:
            raise Unreadable(f"not a readable notebook: {shown}: {exc.strerror}") from None
        if stat.S_ISLNK(st.st_mode):
            raise Unreadable(f"refused: {shown} is a symbolic link{_link_text(str(part))}, "
                             "not followed")
        if part != full and not stat.S_ISDIR(st.st_mode):
            raise Unreadable(f"refused: {shown} is {file_kind(st.st_mode)}, not a folder")
    if not stat.S_ISREG(st.st_mode):
        raise Unreadable(f"refused: {full.name} is {file_kind(st.st_mode)}, not a regular file")
    if root is not None:
        real, top_real = os.path.realpath(full), os.path.realpath(root)
        if os.path.commonpath([real, top_real]) != top_real:
            raise Unreadable(f"refused: {full.name} is outside the submissions folder")
    return st


def read_capped(path: str | Path, root: str | Path | None = None, limit: int = MAX_BYTES
                ) -> bytes:
    """The bytes of submission ``path`` (see the module's rules), at most ``limit`` of them."""
    st = _check_path(Path(path), Path(root) if root is not None else None)
    if st.st_size > limit:
        raise Unreadable(f"not graded: the file is over {limit // 1_000_000 or limit} "
                         f"{'MB' if limit >= 1_000_000 else 'bytes'} ({st.st_size} bytes)")
    flags = os.O_RDONLY | os.O_NONBLOCK | os.O_NOFOLLOW | os.O_NOCTTY | os.O_CLOEXEC
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise Unreadable(f"not a readable notebook: {exc.strerror}") from None
    try:
        now = os.fstat(fd)
        if not stat.S_ISREG(now.st_mode) or (now.st_dev, now.st_ino) != (st.st_dev, st.st_ino):
            raise Unreadable("refused: the file changed while it was opened")
        chunks, got = [], 0
        while got <= limit:  # one read for any file within the cap; the loop ends at EOF
            data = os.read(fd, limit + 1 - got)
            if not data:
                break
            chunks.append(data)
            got += len(data)
    except OSError as exc:
        raise Unreadable(f"not a readable notebook: {exc.strerror}") from None
    finally:
        os.close(fd)
    if got > limit:
        raise Unreadable(f"not graded: the file grew past {limit} bytes while it was read")
    return b"".join(chunks)


def load_notebook(path: str | Path, root: str | Path | None = None, limit: int = MAX_BYTES
                  ) -> Any:
    """Submission ``path`` parsed as JSON (a BOM accepted); :class:`Unreadable` otherwise."""
    raw = read_capped(path, root, limit)
    try:
        return json.loads(raw.decode("utf-8-sig"))
    except RecursionError:
        raise Unreadable("not a readable notebook: nested too deeply to be a notebook") from None
    except MemoryError:
        raise Unreadable("not a readable notebook: too large to parse") from None
    except (UnicodeDecodeError, ValueError) as exc:
        raise Unreadable(f"not a readable notebook: {str(exc)[:200]}") from None

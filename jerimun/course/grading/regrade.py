"""Regrade one student (or one lab) and update the class's files in place.

``jerimun grade submissions/ --course solutions/ --out grades/grades.csv --student diego``
grades only diego's notebooks (``--lab`` narrows it to one lab), then rewrites the class's
``grades.csv``, ``totals.csv``, gradebook and review sheets with diego's rows replaced and every
other row as it was, byte for byte; only diego's feedback files are rewritten.
``jerimun grade submissions/diego --course ...`` (one student's folder) does the same.

>>> from jerimun.grading.results import Row
>>> old = [Row("ann", "l", "c", 1, 1, "passed", ""), Row("bob", "l", "c", 0, 1, "failed", "x")]
>>> [r.points for r in merge_rows(old, [Row("bob", "l", "c", 1, 1, "passed", "")],
...                               {("bob", "l")})]
[1, 1]
"""

from __future__ import annotations

import csv
import shutil
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from jerimun.course.grading.lms import fold
from jerimun.errors import InvalidInput

__all__ = ["merge_rows", "merge_reviews", "remove_stale_feedback", "select"]


def select(subs: list[Any], student: str | None, lab: str | None) -> list[Any]:
    """The submissions of ``student`` (name in any case, or LMS user id) and ``lab``."""
    chosen = subs
    if student is not None:
        chosen = [s for s in subs if fold(s.student) == fold(student) or s.user_id == student]
        if not chosen:
            names = ", ".join(sorted({s.student for s in subs})) or "none"
            raise InvalidInput(f"--student {student!r}: no such student in the submissions "
                               f"(students: {names})")
    if lab is not None:
        chosen = [s for s in chosen if s.lab == lab]
        if not chosen:
            raise InvalidInput(f"--lab {lab!r}: not a lab of the course, or no submission for "
                               f"it here (labs: {', '.join(sorted({s.lab for s in subs}))})")
    return chosen


def merge_rows(old: Sequence[Any], new: Sequence[Any], keys: set[tuple[str, str]]) -> list[Any]:
    """``old`` rows with those of ``keys`` (student, lab) replaced by ``new``, in CSV order."""
    kept = [r for r in old if (r.student, r.lab) not in keys]
    merged = kept + [r for r in new if (r.student, r.lab) in keys]
    order = {}
    for i, r in enumerate(merged):  # within a student and lab, rows keep their own order
        order.setdefault((r.student, r.lab), i)
    return sorted(merged, key=lambda r: (r.student, r.lab, order[(r.student, r.lab)]))


def merge_reviews(review: Path, fresh: Path, labs: Iterable[Any],
                  keys: set[tuple[str, str]]) -> list[Path]:
    """Put the regraded students' review rows (written to ``fresh``) into ``review``'s sheets."""
    from jerimun.course.grading.manual import REVIEW_COLUMNS, _write_review, written_cells

    written_files: list[Path] = []
    for lab in labs:
        written = written_cells(lab.nb, lab.name)
        new_sheet = fresh / f"{lab.name}.csv"
        if not written or not new_sheet.is_file():
            continue
        old_sheet = review / f"{lab.name}.csv"
        old = _read(old_sheet) if old_sheet.is_file() else []
        rows = [r for r in old if (r["student"], lab.name) not in keys] + _read(new_sheet)
        first = {}
        for i, r in enumerate(rows):
            first.setdefault(r["student"], i)
        position = {w.id: n for n, w in enumerate(written)}
        rows.sort(key=lambda r: (r["student"], position.get(r["question"], 10**6)))
        titles = {w.id: w.question for w in written}
        sheet = [{**{c: r.get(c, "") for c in REVIEW_COLUMNS}, "_title": titles.get(r["question"])}
                 for r in rows]
        written_files += _write_review(review, lab.name, written, sheet)
    return written_files


def _read(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def remove_stale_feedback(folder: Path, students: Iterable[str]) -> list[Path]:
    """Remove ``feedback/<student>/`` folders of students this run does not have (an earlier
    run's), when they hold nothing but feedback files; the folders removed."""
    from jerimun.course.grading.results import student_folder

    keep = {student_folder(s) for s in students}
    removed = []
    if not folder.is_dir():
        return removed
    for entry in sorted(folder.iterdir()):
        if not entry.is_dir() or entry.is_symlink() or entry.name in keep:
            continue
        if all(p.is_file() and p.suffix == ".md" for p in entry.iterdir()):
            shutil.rmtree(entry)
            removed.append(entry)
    return removed

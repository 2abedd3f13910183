"""Step 2, read: each submission's answer cells, found by the stable ids the release wrote,
read defensively (:mod:`~jerimun.course.grading.reading`: no link, no FIFO, a size cap; the
cells: :func:`~jerimun.course.grading.submissions.read_answers`). Nothing else of a
submission is trusted: its stored outputs, kernelspec and check cells are never read.

Whatever one file is or holds, it becomes that student's ``corrupt`` rows with the reason, never
a stopped run; a lab not handed in is its ``missing`` rows.

>>> from jerimun.course.grading.course import Check, Lab
>>> lab = Lab("lab1", {"cells": []}, [Check("c1", 2, 0, False)])
>>> unread_rows(lab, Unreadable("not a notebook"))
[('c1', 0, 'corrupt', 'not a notebook')]
"""

from __future__ import annotations

from dataclasses import dataclass, field

from jerimun.course.grading.course import Lab
from jerimun.course.grading.results import _clean
from jerimun.course.grading.steps.discover import Work
from jerimun.course.grading.submissions import Unreadable, read_answers

__all__ = ["Reading", "read_all", "unread_rows"]

#: a student and a lab
Key = tuple[str, str]
#: one check's row before the course's columns: (check id, points, status, message)
Result = tuple[str, float, str, str]


@dataclass
class Reading:
    """What was read: the answers of each readable submission (by its index in ``work.subs``),
    and the rows of those that cannot be graded."""

    answers: dict[int, tuple[dict[str, str], list[str]]] = field(default_factory=dict)
    results: dict[Key, list[Result]] = field(default_factory=dict)  # missing and corrupt rows
    notes: dict[Key, list[str]] = field(default_factory=dict)  # said in every row's message
    unread: set[Key] = field(default_factory=set)  # not read as a notebook


def unread_rows(lab: Lab, exc: Exception) -> list[Result]:
    """A submission that cannot be graded, whatever went wrong: one ``corrupt`` row per check."""
    if isinstance(exc, Unreadable):
        why = _clean(str(exc))
    else:  # a reader's bug must not stop the class
        why = _clean(f"not graded: reading it failed ({type(exc).__name__}: {exc})")
    return [(c.id, 0, "corrupt", why) for c in lab.checks]


def read_all(work: Work) -> Reading:
    """Read every submission of ``work``; a missing or unreadable one gets its rows here."""
    reading = Reading()
    lab_by_name = work.lab_by_name
    for n, sub in enumerate(work.subs):
        lab = lab_by_name[sub.lab]
        key = (sub.student, sub.lab)
        reading.notes[key] = list(sub.notes)
        if sub.path is None:
            reading.results[key] = [(c.id, 0, "missing", "no notebook handed in")
                                    for c in lab.checks]
            continue
        try:  # whatever one file does, it is that student's corrupt row, never a stopped run
            if sub.refused:
                raise Unreadable(sub.refused)
            reading.answers[n] = read_answers(sub.path, lab, root=work.sub_root)
        except Exception as exc:  # noqa: BLE001 (a reader's bug must not stop the class)
            reading.unread.add(key)
            reading.results[key] = unread_rows(lab, exc)
    return reading

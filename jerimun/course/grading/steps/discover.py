"""Step 1, discover: what is to be graded. The course's labs, its ``course.toml``, the
submissions found (an LMS's names and the roster's absent students included), the labs someone
handed in, the files the run will write, and the sandbox, before any answer is read.

The work itself lives in :mod:`~jerimun.course.grading.course` (the solution notebooks),
:mod:`~jerimun.course.grading.course_file`, :mod:`~jerimun.course.grading.submissions` (finding
the files), :mod:`~jerimun.course.grading.lms` (whose each file is) and
:mod:`~jerimun.course.grading.regrade` (one student or lab); this step puts their answers together
into one :class:`Work` the later steps read.

>>> find_work("no-such-folder", "solutions/", "grades.csv", Settings())
Traceback (most recent call last):
jerimun.errors.InvalidInput: no-such-folder: no such folder of submissions
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jerimun.course.grading import lms
from jerimun.course.grading.course import Lab, load_course
from jerimun.course.grading.course_file import CourseFile, find_course_file
from jerimun.course.grading.gradebook import write_gradebook
from jerimun.course.grading.manual import read_scores
from jerimun.course.grading.regrade import select
from jerimun.course.grading.results import student_folders
from jerimun.course.grading.sandbox import Limits, Sandbox
from jerimun.course.grading.settings import Settings
from jerimun.course.grading.submissions import Submission, discover
from jerimun.errors import InvalidInput

__all__ = ["Work", "find_work", "unpacked"]


@dataclass
class Work:
    """What one run grades, and where it writes: the later steps read only this."""

    #: the run's options, with what depends on the course filled in: ``jobs`` a number,
    #: ``seed`` the course's own when none was given, ``limits`` the sandbox's (None without
    #: one), ``student`` the one whose own folder ``submissions`` is
    settings: Settings
    sub_root: Path
    course: str | Path
    course_labs: list[Lab]
    course_file: CourseFile
    out: Path
    totals: Path
    feedback: Path
    review: Path
    box: Sandbox | None
    subs: list[Submission]
    warnings: list[str]
    labs: list[Lab]  # the labs someone handed in, in the course's order
    scope: str  # the summary's first line: what is graded, what is left out
    scores: dict[Any, Any]  # the hand-graded answers' points (``manual``)
    regrading: bool  # one student or lab, into the class's files

    @property
    def lab_by_name(self) -> dict[str, Lab]:
        return {lab.name: lab for lab in self.labs}


@contextmanager
def unpacked(archive: Path) -> Iterator[tuple[Path, dict[Path, Any]]]:
    """An LMS's download zip, extracted to a folder for the run: ``(folder, entry times)``."""
    folder = Path(tempfile.mkdtemp(prefix="jerimun-unzip-"))
    try:
        yield folder, lms.unpack(archive, folder)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def _cpu_limit(labs: list[Lab], timeout: float) -> int:
    """CPU seconds a kernel may use: every cell of the longest lab at its full timeout, + 60."""
    cells = max(sum(c["cell_type"] == "code" for c in lab.nb["cells"]) for lab in labs)
    return int((cells + 1) * timeout) + 60


def find_work(submissions: str | Path, course: str | Path, out: str | Path, settings: Settings,
              *, times: dict[Path, Any] | None = None) -> Work:
    """Everything the run grades, or the first reason it cannot start (a missing folder, a bad
    score sheet, a gradebook without a roster, no sandbox on this machine, two names that would
    share a feedback folder), raised before any answer runs."""
    sub_root = Path(submissions)
    if not sub_root.is_dir():
        raise InvalidInput(f"{sub_root}: no such folder of submissions")
    student, only_lab = settings.student, settings.lab
    course_labs = load_course(course)
    # due dates, the late rule, the roster
    course_file = find_course_file(course, settings.course_file)
    if settings.gradebook is not None and course_file.roster is None:  # before grading
        write_gradebook([], course_file, settings.gradebook, Path(os.devnull))
    if student is None and any(lms.lab_of_file(p.name, [lab.name for lab in course_labs])
                               for p in sub_root.glob("*.ipynb")):
        # one student's own folder (submissions/diego): regrade diego among the class
        student, sub_root = lms.parse_folder(sub_root.resolve().name)[0], sub_root.resolve().parent
    seed = settings.seed
    if seed is None:  # the course's own: the same course and submissions give the same files
        digest = hashlib.sha256(json.dumps([lab.nb for lab in course_labs],
                                           sort_keys=True).encode()).digest()
        seed = int.from_bytes(digest[:4], "big")
    # a bad score sheet stops the run before grading
    scores = read_scores(settings.manual, course_labs, course_file.precision)
    out = Path(out)
    totals = Path(settings.totals) if settings.totals else out.with_name("totals.csv")
    feedback = Path(settings.feedback) if settings.feedback else out.parent / "feedback"
    keep = [settings.keep] if settings.keep else []
    box = None
    lims = None
    if settings.sandbox == "bwrap":
        lims = settings.limits or Limits(cpu_seconds=_cpu_limit(course_labs, settings.timeout))
        if not settings.remote:  # before any work: a machine without it is told at once
            box = Sandbox.plan([course, sub_root, out.parent, totals.parent, feedback, *keep],
                               lims)
    names = [lab.name for lab in course_labs]
    subs, warnings = discover(sub_root, names, exclude=[out, totals, feedback, *keep],
                              times=times)
    regrading = student is not None or only_lab is not None
    if course_file.roster is not None and not regrading:  # who handed nothing in gets 0
        absent = course_file.roster.absent(subs)
        subs += [Submission(e.name, name, None, user_id=e.id) for e in absent for name in names]
        if absent:
            warnings.append(f"{len(absent)} student(s) of the roster handed nothing in here: "
                            + ", ".join(e.name for e in absent[:10])
                            + (", …" if len(absent) > 10 else "") + " (missing rows, 0 points)")
    student_folders(s.student for s in subs)  # two names sharing a folder stop the run here
    if regrading:
        subs = select(subs, student, only_lab)
        warnings = [w for w in warnings if not w.endswith("skipped")]  # others' files: not now
    labs, subs, scope = _scope(sub_root, course_labs, subs)
    return Work(settings=settings.replace(seed=seed, limits=lims, student=student),
                sub_root=sub_root, course=course, course_labs=course_labs,
                course_file=course_file, out=out, totals=totals, feedback=feedback,
                review=Path(settings.review) if settings.review else out.parent / "review",
                box=box, subs=subs, warnings=warnings, labs=labs, scope=scope, scores=scores,
                regrading=regrading)


def _scope(sub_root: Path, course_labs: list[Lab], subs: list[Submission]
           ) -> tuple[list[Lab], list[Submission], str]:
    """The labs handed in here, the submissions graded, and the summary's line saying so."""
    # only the labs handed in here: a gradebook import must not get zeros for the others
    handed = {s.lab for s in subs if s.path is not None}
    labs = [lab for lab in course_labs if lab.name in handed]
    if not labs:
        raise InvalidInput(f"{sub_root}: no notebook for any lab of the course "
                           f"({', '.join(lab.name for lab in course_labs)})")
    subs = [s for s in subs if s.lab in handed]
    counts = {lab.name: sum(s.lab == lab.name and s.path is not None for s in subs)
              for lab in labs}
    class_size = len({s.student for s in subs})
    # a lab only a few handed in (fewer than half the class): graded for them, and the others
    # get no row for it (an empty cell in totals.csv), never a column of zeros
    few = [name for name, n in counts.items() if 2 * n < class_size]
    subs = [s for s in subs if s.path is not None or s.lab not in few]
    scope = "grading " + ", ".join(f"{n} ({counts[n]} submissions)" for n in counts)
    left_out = [lab.name for lab in course_labs if lab.name not in handed]
    if left_out:
        scope += f"; no submissions for {', '.join(left_out)}: left out"
    if few:
        scope += "; " + ", ".join(few) + f" handed in by fewer than half of the {class_size} " \
                 "students: graded for them only (no row, an empty cell in totals.csv, for " \
                 "the others)"
    return labs, subs, scope

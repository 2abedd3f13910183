"""The autograder, in one package: ``jerimun grade`` is its command, :func:`grade` its one entry
(``from jerimun.course.grading import grade``; the old path ``jerimun.grade`` is this package).

The run, in order:

- :mod:`jerimun.course.grading.batch`: :func:`~jerimun.course.grading.batch.grade`, one class's
batch from
  the submissions folder to the written files.
- :mod:`jerimun.course.grading.course`: the instructor's solution notebooks, their answer and check
cells.
- :mod:`jerimun.course.grading.submissions`: finding, reading and splicing the students' notebooks;
  :mod:`jerimun.course.grading.reading` reads each file defensively (no link, no FIFO, a size cap);
  :mod:`jerimun.course.grading.lms`: whose each file is (Canvas's and Moodle's download names).
- :mod:`jerimun.course.grading.scan`: a static look at answer code for reaches into the grader or
kernel;
  :mod:`jerimun.course.grading.allow`: the allow-list of what of the kit each answer may use.
- :mod:`jerimun.course.grading.outside`: the splice for the verdict given outside the kernel (what
the
  kernel runs, what the checker runs, which checks a flag costs).
- :mod:`jerimun.course.grading.checker`: the trusted checker process that runs the check cells and
  gives the verdict, with the student's names bound to proxies;
  :mod:`jerimun.course.grading.checker_client` starts it beside each kernel;
  :mod:`jerimun.course.grading.answer_server` serves its calls in the kernel;
  :mod:`jerimun.course.grading.wire` is the channel between them (plain data only).
- :mod:`jerimun.course.grading.runner`: runs a batch of spliced notebooks with pytest + nbval.
- :mod:`jerimun.course.grading.nbval_plugin`: a pytest plugin beside nbval; records each cell's
result
  under the course's stable cell id and notices a kernel that died.
- :mod:`jerimun.course.grading.sandbox`: each kernel in a bubblewrap sandbox, with limits (a seccomp
  filter; a cgroup per kernel where the machine allows it);
  :mod:`jerimun.course.grading.cell_limits`: the grader's side of a cell's limits (an output cap,
  hard deadlines per cell and notebook).
- :mod:`jerimun.course.grading.kernel_guard`: the previous grader's (``--verdict kernel``): runs
inside
  the grading kernel, restores trusted state before every instructor cell and certifies that a
  check cell ran to its end.
- :mod:`jerimun.course.grading.distributed`: the same runs on dask.distributed workers.
- :mod:`jerimun.course.grading.journal`, :mod:`jerimun.course.grading.progress`: results kept as
they arrive
  (``--resume``), and a progress bar or log lines; :mod:`jerimun.course.grading.scratch`: the run's
  locked scratch folder, and the sweep of one a killed run left.
- :mod:`jerimun.course.grading.results`: records to rows, and rows to grades.csv, totals.csv,
feedback.

The course around it (issue 25):

- :mod:`jerimun.course.grading.lms`: Canvas's and Moodle's download names and zips, one student per
  person, which copy is graded (:mod:`jerimun.course.grading.student_notes` lists the notes it
  writes, for translation).
- :mod:`jerimun.course.grading.course_file`: ``course.toml``: due dates, extensions, the late rule
and
  its rows, hand-grading precision; :mod:`jerimun.course.grading.roster`: the LMS's own class
  export.
- :mod:`jerimun.course.grading.gradebook`: the CSV Canvas's or Moodle's grade import takes as it is.
- :mod:`jerimun.course.grading.regrade`: one student or lab regraded into the class's files in
place.
- :mod:`jerimun.course.grading.manual`: written answers graded by hand (model answer, rubric), and
  :mod:`jerimun.course.grading.similar`: answers alike across students, for a look.

- :mod:`jerimun.course.grading.checks`: the check helpers a lab's check cells call (``check``,
  ``Cases``, ``expect_close``, ...), in Jupyter and in the grading kernel alike. Released labs
  import them by their public path, ``from jerimun.checking import ...`` (a re-export).
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

# the entry and the rows it writes, imported on first use (PEP 562): a check cell's
# ``jerimun.checking`` imports this package, and must not load the whole grader
_NAMES = {
    "grade": "batch",
    **{name: "results" for name in ("COLUMNS", "STATUSES", "GradeReport", "Row", "interpret",
                                    "write_feedback", "write_grades", "write_outputs",
                                    "write_totals")},
}
__all__ = sorted(_NAMES)


def __getattr__(name: str) -> Any:
    where = _NAMES.get(name)
    if where is None:
        raise AttributeError(f"module 'jerimun.course.grading' has no attribute {name!r}")
    value = getattr(import_module(f"jerimun.course.grading.{where}"), name)
    globals()[name] = value
    return value
